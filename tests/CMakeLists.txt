# One doctest binary per area; ctest runs each test case on its own so failures are named.
function(shearbox_test name)
  add_executable(${name} ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/doctest_main.cpp)
  target_link_libraries(${name} PRIVATE shearbox_api shearbox_flags doctest::doctest)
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
  engine/test_energy.cpp)

shearbox_test(api_tests api/test_job_spec.cpp api/test_analysis_switches.cpp)
shearbox_test(analysis_tests
  analysis/test_window_stress.cpp
  analysis/test_strain.cpp
  analysis/test_dilatancy.cpp
  analysis/test_fabric.cpp
  analysis/test_bands.cpp)
# The scene cases share one simulated test run, so ctest runs this binary whole (one process)
# instead of one process per case, which would repeat the run for each.
add_executable(scene_tests scene/test_direct_shear.cpp ${CMAKE_CURRENT_SOURCE_DIR}/doctest_main.cpp)
target_link_libraries(scene_tests PRIVATE shearbox_api shearbox_flags doctest::doctest)
add_test(NAME scene_tests COMMAND scene_tests)

# The quick part of the numerical stability suite; includes bench/spec_fuzz.hpp.
shearbox_test(stability_tests stability/test_extreme_specs.cpp)
target_include_directories(stability_tests PRIVATE ${PROJECT_SOURCE_DIR})
