# doctest's main() is compiled once and linked into every test binary (it is ~12 s of compiling
# per copy, and CI builds the suite three times).
add_library(shearbox_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(shearbox_doctest_main PUBLIC shearbox_flags doctest::doctest)

# One doctest binary per area; ctest runs each test case on its own so failures are named.
function(shearbox_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE shearbox_api shearbox_flags shearbox_doctest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  doctest_discover_tests(${name})
endfunction()

include(${doctest_DIR}/doctest.cmake OPTIONAL RESULT_VARIABLE _doctest_cmake)
if(NOT _doctest_cmake)
  message(FATAL_ERROR "doctest.cmake not found next to doctestConfig.cmake")
endif()

shearbox_test(engine_tests
  engine/test_contact_impact.cpp
  engine/test_friction_rolling.cpp
  engine/test_walls.cpp
  engine/test_neighbor_search.cpp
  engine/test_stability.cpp
  engine/test_run_control.cpp
  engine/test_energy.cpp
  engine/test_packing_order.cpp)
# Compiled like the engine in sanitizer builds (-O2, not -O0; CMakeLists.txt): these cases run the
# engine's inline code (vec2, contact_law, pair_block) in their own loops, and the all-pairs
# reference search of test_neighbor_search is test code. At -O0 under ASan+UBSan, "Verlet lists
# equal the all-pairs search" took 48 s against 15 s, run side by side on the two cores.
set_target_properties(engine_tests PROPERTIES SHEARBOX_HOT ON)

shearbox_test(api_tests api/test_job_spec.cpp api/test_analysis_switches.cpp
             api/test_critical_state.cpp api/test_preparation.cpp api/test_series_spec.cpp
             api/test_ags4.cpp api/test_parameter_list.cpp)
shearbox_test(analysis_tests
  analysis/test_window_stress.cpp
  analysis/test_strain.cpp
  analysis/test_dilatancy.cpp
  analysis/test_fabric.cpp
  analysis/test_bands.cpp
  analysis/test_boundary.cpp
  analysis/test_envelope.cpp)
# The scene cases share one simulated test run, so ctest runs this binary whole (one process)
# instead of one process per case, which would repeat the run for each.
add_executable(scene_tests scene/test_direct_shear.cpp)
target_link_libraries(scene_tests PRIVATE shearbox_api shearbox_flags shearbox_doctest_main)
target_include_directories(scene_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME scene_tests COMMAND scene_tests)
# The SVG plots without a browser: well-formed XML, axes covering the data, known points placed.
shearbox_test(plots_tests plots/test_plots.cpp)
target_link_libraries(plots_tests PRIVATE shearbox_plots)

# The longest test (22 s in Release, 172-199 s under ASan+UBSan) starts first. A clean clone has no
# ctest cost data, so ctest ran in declaration order and began scene_tests near the end: CI's ASan
# suite ended with it running alone, one slot idle for 28 s (twice the 524 s wall less the
# 1021 s of test times). COST orders only that first run; later runs use the measured times.
# With it, the next CI's tail was server_crash_rounds instead (36 idle slot-s: no gain yet).
set_tests_properties(scene_tests PROPERTIES COST 1000)
shearbox_test(cache_tests scene/test_specimen_cache.cpp)

# The quick part of the numerical stability suite; includes bench/spec_fuzz.hpp.
shearbox_test(stability_tests stability/test_extreme_specs.cpp)
target_include_directories(stability_tests PRIVATE ${PROJECT_SOURCE_DIR})

# The service: routes, queue, storage against a real server on a loopback port and a real
# SQLite file. server_tests uses a scripted engine (one process per case); server_engine_tests
# runs the real engine on a small scene, its cases share runs, so ctest runs it whole.
shearbox_test(server_tests server/test_api.cpp server/test_storage.cpp server/test_hostile.cpp
             server/test_run_eta.cpp server/test_series.cpp server/test_pages.cpp)
target_link_libraries(server_tests PRIVATE shearbox_server)
shearbox_unity(server_tests)  # its three files each include httplib, json, spdlog and doctest
# The storage suite (server/test_store.cpp), one suite on both back ends: its "store: ..." cases on
# SQLite files, and every case on a throw-away PostgreSQL cluster (scripts/pg-test-cluster,
# started and stopped by the fixture `postgresql` below), each case in a database of its own.
add_executable(store_tests server/test_store.cpp)
target_link_libraries(store_tests PRIVATE shearbox_server shearbox_api shearbox_flags
                                          shearbox_doctest_main)
target_include_directories(store_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
doctest_discover_tests(store_tests TEST_PREFIX "sqlite/" TEST_SPEC "store: *")
set(_pg_state ${CMAKE_CURRENT_BINARY_DIR}/pg-test)
doctest_discover_tests(store_tests TEST_PREFIX "postgresql/"
  PROPERTIES FIXTURES_REQUIRED postgresql TIMEOUT 120
             ENVIRONMENT SHEARBOX_TEST_PG_URL_FILE=${_pg_state}/url)
add_test(NAME postgresql_cluster_start
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/pg-test-cluster start ${_pg_state})
add_test(NAME postgresql_cluster_stop
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/pg-test-cluster stop ${_pg_state})
set_tests_properties(postgresql_cluster_start PROPERTIES FIXTURES_SETUP postgresql TIMEOUT 120)
set_tests_properties(postgresql_cluster_stop PROPERTIES FIXTURES_CLEANUP postgresql TIMEOUT 60)
add_executable(server_engine_tests server/test_engine_jobs.cpp)
target_link_libraries(server_engine_tests PRIVATE shearbox_server shearbox_api shearbox_flags
                                                  shearbox_doctest_main)
target_include_directories(server_engine_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME server_engine_tests COMMAND server_engine_tests)
set_tests_properties(server_engine_tests PROPERTIES TIMEOUT 900)
# The built executable as a process: SIGKILL while a job runs, restart, nothing lost.
add_test(NAME server_kill_restart
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server/kill_restart.sh $<TARGET_FILE:shearbox>)
set_tests_properties(server_kill_restart PROPERTIES TIMEOUT 900)
# The same on PostgreSQL (a database of its own on the fixture's cluster; server_lib.sh).
add_test(NAME postgresql/server_kill_restart
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server/kill_restart.sh $<TARGET_FILE:shearbox>)
set_tests_properties(postgresql/server_kill_restart PROPERTIES TIMEOUT 900
  FIXTURES_REQUIRED postgresql ENVIRONMENT SHEARBOX_TEST_PG_URL_FILE=${_pg_state}/url)
# Twenty SIGKILLs at random points (queued, running, writing results): nothing lost or partial.
add_test(NAME server_crash_rounds
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server/crash_rounds.sh $<TARGET_FILE:shearbox> 20)
set_tests_properties(server_crash_rounds PROPERTIES TIMEOUT 1200)
# Ten of them on PostgreSQL.
add_test(NAME postgresql/server_crash_rounds
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server/crash_rounds.sh $<TARGET_FILE:shearbox> 10)
set_tests_properties(postgresql/server_crash_rounds PROPERTIES TIMEOUT 1200
  FIXTURES_REQUIRED postgresql ENVIRONMENT SHEARBOX_TEST_PG_URL_FILE=${_pg_state}/url)
# Three nodes on one PostgreSQL database, SIGKILL one while it runs jobs, 20 rounds of 30 jobs:
# every job succeeds exactly once, none is lost (issue 28).
add_test(NAME postgresql/multi_node_crash_rounds
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server/multi_node.sh $<TARGET_FILE:shearbox> 20)
set_tests_properties(postgresql/multi_node_crash_rounds PROPERTIES TIMEOUT 1500
  FIXTURES_REQUIRED postgresql ENVIRONMENT SHEARBOX_TEST_PG_URL_FILE=${_pg_state}/url)
# A series by `shearbox series` and by the server: the same envelope to the last digit.
add_test(NAME series_cli_and_server
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server/series_cli.sh $<TARGET_FILE:shearbox>)
set_tests_properties(series_cli_and_server PROPERTIES TIMEOUT 900)
add_test(NAME series_help COMMAND shearbox series --help)
set_tests_properties(series_help PROPERTIES PASS_REGULAR_EXPRESSION "--normal-stresses.*envelope")
# Two stresses are refused before anything runs (exit status 2).
add_test(NAME series_two_stresses COMMAND shearbox series --preset D --normal-stresses 100,300
                                          --out series-refused)
set_tests_properties(series_two_stresses PROPERTIES WILL_FAIL TRUE)
add_test(NAME export_no_results COMMAND shearbox export ${CMAKE_CURRENT_BINARY_DIR}/no-such-dir)
set_tests_properties(export_no_results PROPERTIES WILL_FAIL TRUE)
add_test(NAME server_help COMMAND shearbox serve --help)
set_tests_properties(server_help PROPERTIES PASS_REGULAR_EXPRESSION "SHEARBOX_PORT.*SHEARBOX_DB")
add_test(NAME server_bad_flag COMMAND shearbox serve --workers zero)
set_tests_properties(server_bad_flag PROPERTIES WILL_FAIL TRUE)

# The pages in headless Chromium against the real server (tests/pages/browser_test.py); skipped
# (77) where Chromium, chromedriver or python3-selenium are missing (the "test" role of
# scripts/debian-packages.txt). Its screenshots land in the build folder, for a person to look at.
# Debian's python3-selenium is installed for Debian's python3, which an interpreter earlier on
# PATH (pyenv, a venv) would not see.
find_program(SHEARBOX_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SHEARBOX_DEBIAN_PYTHON)
  add_test(NAME pages_browser
           COMMAND ${SHEARBOX_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/pages/browser_test.py
                   $<TARGET_FILE:shearbox> ${CMAKE_BINARY_DIR}/pages-screenshots)
  set_tests_properties(pages_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
