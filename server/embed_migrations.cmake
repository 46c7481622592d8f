# Build-time step: writes OUT, a C++ source holding every migrations/NNN_*.sql file as a raw
# string, in number order, so the server carries its schema (no run-time path dependency). Two
# lists, one per dialect: SQLite takes migrations/NNN_*.sql; PostgreSQL takes the file of the
# same name in migrations/postgresql/ where there is one (the dialects differ there), else the
# same shared file. A PostgreSQL file without its numbered twin is an error.
# Usage: cmake -DDIR=<migrations dir> -DOUT=<file.cpp> -P embed_migrations.cmake
cmake_policy(SET CMP0057 NEW)  # if(... IN_LIST ...) in script mode
file(GLOB files RELATIVE "${DIR}" "${DIR}/[0-9][0-9][0-9]_*.sql")
file(GLOB pg_files RELATIVE "${DIR}/postgresql" "${DIR}/postgresql/[0-9][0-9][0-9]_*.sql")
list(SORT files)
foreach(f IN LISTS pg_files)
  if(NOT f IN_LIST files)
    message(FATAL_ERROR "migrations: postgresql/${f} has no migration of that name in ${DIR}")
  endif()
endforeach()

# Appends to VAR the list entry of file PATH (shown as NAME) with version N.
function(embed_entry var n name path)
  file(READ "${path}" sql)
  string(FIND "${sql}" ")shearbox_sql\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "migrations: ${name} contains the raw-string delimiter")
  endif()
  set(${var} "${${var}}    {${n}, \"${name}\", R\"shearbox_sql(${sql})shearbox_sql\"},\n" PARENT_SCOPE)
endfunction()

set(sqlite_body "")
set(pg_body "")
set(expected 1)
foreach(f IN LISTS files)
  string(SUBSTRING "${f}" 0 3 num)
  math(EXPR n "${num}")
  if(NOT n EQUAL expected)
    message(FATAL_ERROR "migrations: expected number ${expected}, found ${f}")
  endif()
  math(EXPR expected "${expected} + 1")
  embed_entry(sqlite_body ${n} "${f}" "${DIR}/${f}")
  if(f IN_LIST pg_files)
    embed_entry(pg_body ${n} "postgresql/${f}" "${DIR}/postgresql/${f}")
  else()
    embed_entry(pg_body ${n} "${f}" "${DIR}/${f}")
  endif()
endforeach()
set(content "// Generated from migrations/*.sql by server/embed_migrations.cmake. Do not edit.
#include \"server/migrations.hpp\"

namespace shearbox::server {

const std::vector<Migration>& migrations(Dialect dialect) {
  static const std::vector<Migration> sqlite = {
${sqlite_body}  };
  static const std::vector<Migration> postgresql = {
${pg_body}  };
  return dialect == Dialect::postgresql ? postgresql : sqlite;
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
