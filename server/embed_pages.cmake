# Build-time step: writes OUT, a C++ source holding every file of the pages folder (DIR: *.html,
# *.js, *.css) as a raw string with its content type, so the binary serves its pages without a
# run-time path (like embed_migrations.cmake for the schema).
# Usage: cmake -DDIR=<pages dir> -DOUT=<file.cpp> -P embed_pages.cmake
file(GLOB files RELATIVE "${DIR}" "${DIR}/*.html" "${DIR}/*.js" "${DIR}/*.css")
list(SORT files)
set(body "")
foreach(f IN LISTS files)
  file(READ "${DIR}/${f}" text)
  string(FIND "${text}" ")shearbox_page\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "pages: ${f} contains the raw-string delimiter")
  endif()
  if(f MATCHES "\\.html$")
    set(type "text/html; charset=utf-8")
  elseif(f MATCHES "\\.js$")
    set(type "text/javascript; charset=utf-8")
  else()
    set(type "text/css; charset=utf-8")
  endif()
  string(APPEND body "    {\"${f}\", \"${type}\", R\"shearbox_page(${text})shearbox_page\"},\n")
endforeach()
set(content "// Generated from server/pages/ by server/embed_pages.cmake. Do not edit.
#include \"server/pages.hpp\"

namespace shearbox::server {

const std::vector<PageAsset>& page_assets() {
  static const std::vector<PageAsset> list = {
${body}  };
  return list;
}

}  // namespace shearbox::server
")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
  if(old STREQUAL content)
    return()
  endif()
endif()
file(WRITE "${OUT}" "${content}")
