# The HTTP service: routes, job queue and workers, SQLite and PostgreSQL storage with embedded
# migrations (migrations/*.sql, and migrations/postgresql/*.sql where the dialects differ).
set(_migrations_dir ${PROJECT_SOURCE_DIR}/migrations)
file(GLOB _migration_files CONFIGURE_DEPENDS ${_migrations_dir}/[0-9][0-9][0-9]_*.sql
     ${_migrations_dir}/postgresql/[0-9][0-9][0-9]_*.sql)
set(_embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_migrations.cpp)
add_custom_command(
  OUTPUT ${_embedded}
  COMMAND ${CMAKE_COMMAND} -DDIR=${_migrations_dir} -DOUT=${_embedded}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  DEPENDS ${_migration_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  COMMENT "Embedding migrations/*.sql"
  VERBATIM)

# The pages (server/pages/*.html, *.js, *.css), embedded the same way.
set(_pages_dir ${CMAKE_CURRENT_SOURCE_DIR}/pages)
file(GLOB _page_files CONFIGURE_DEPENDS ${_pages_dir}/*.html ${_pages_dir}/*.js ${_pages_dir}/*.css)
set(_embedded_pages ${CMAKE_CURRENT_BINARY_DIR}/embedded_pages.cpp)
add_custom_command(
  OUTPUT ${_embedded_pages}
  COMMAND ${CMAKE_COMMAND} -DDIR=${_pages_dir} -DOUT=${_embedded_pages}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_pages.cmake
  DEPENDS ${_page_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_pages.cmake
  COMMENT "Embedding server/pages/"
  VERBATIM)

add_library(shearbox_server STATIC
  sqlite.cpp migrations.cpp store.cpp sqlite_store.cpp sqlite_queue_store.cpp sqlite_series_store.cpp postgres.cpp
  pg_migrations.cpp pg_store.cpp pg_queue_store.cpp pg_series_store.cpp timestamps.cpp job_id.cpp history_cursor.cpp
  content_hash.cpp metrics.cpp job_manager.cpp job_worker.cpp run_eta.cpp documents.cpp series_document.cpp
  service.cpp request_guards.cpp http_errors.cpp route_dispatch.cpp route_table.cpp
  route_helpers.cpp job_routes.cpp result_routes.cpp service_routes.cpp series_routes.cpp
  export_routes.cpp plot_routes.cpp page_routes.cpp openapi.cpp ${_embedded} ${_embedded_pages})
target_include_directories(shearbox_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shearbox_server
  PUBLIC shearbox_api shearbox_plots PkgConfig::HTTPLIB SQLite::SQLite3 PkgConfig::LIBPQ spdlog::spdlog Threads::Threads
  PRIVATE shearbox_flags)
target_compile_definitions(shearbox_server PRIVATE SHEARBOX_VERSION="${PROJECT_VERSION}")
shearbox_unity(shearbox_server)  # CMakeLists.txt says why
