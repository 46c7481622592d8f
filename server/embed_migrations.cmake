# Build-time step: writes OUT, a C++ source holding every migrations/NNN_*.sql file as a raw
# string, in number order, so the server carries its schema (no run-time path dependency).
# Usage: cmake -DDIR=<migrations dir> -DOUT=<file.cpp> -P embed_migrations.cmake
file(GLOB files RELATIVE "${DIR}" "${DIR}/[0-9][0-9][0-9]_*.sql")
list(SORT files)
set(body "")
set(expected 1)
foreach(f IN LISTS files)
  string(SUBSTRING "${f}" 0 3 num)
  math(EXPR n "${num}")
  if(NOT n EQUAL expected)
    message(FATAL_ERROR "migrations: expected number ${expected}, found ${f}")
  endif()
  math(EXPR expected "${expected} + 1")
  file(READ "${DIR}/${f}" sql)
  string(FIND "${sql}" ")shearbox_sql\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "migrations: ${f} contains the raw-string delimiter")
  endif()
  string(APPEND body "    {${n}, \"${f}\", R\"shearbox_sql(${sql})shearbox_sql\"},\n")
endforeach()
set(content "// Generated from migrations/*.sql by server/embed_migrations.cmake. Do not edit.
#include \"server/migrations.hpp\"

namespace shearbox::server {

const std::vector<Migration>& migrations() {
  static const std::vector<Migration> list = {
${body}  };
  return list;
}

}  // namespace shearbox::server
")
# Only rewrite when the content changes, so an unchanged schema does not trigger a rebuild.
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
  if(old STREQUAL content)
    return()
  endif()
endif()
file(WRITE "${OUT}" "${content}")
