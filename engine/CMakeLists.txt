set(SHEARBOX_ENGINE_SOURCES
  checkpoint.cpp
  contact_samples.cpp
  direct_shear.cpp
  errors.cpp
  run_control.cpp
  material.cpp
  neighbor_list.cpp
  packing.cpp
  particles.cpp
  thread_team.cpp
  simd_level.cpp
  walls.cpp
  world.cpp
  world_contacts.cpp
  world_energy.cpp
  world_integrate.cpp
  world_lists.cpp)
file(GLOB SHEARBOX_ENGINE_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
list(TRANSFORM SHEARBOX_ENGINE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE fingerprint_inputs)
list(APPEND fingerprint_inputs ${SHEARBOX_ENGINE_HEADERS})
list(SORT fingerprint_inputs)
set(fingerprint_header ${CMAKE_CURRENT_BINARY_DIR}/generated/engine_fingerprint.hpp)
string(REPLACE ";" "\\;" fingerprint_list "${fingerprint_inputs}")
add_custom_command(
  OUTPUT ${fingerprint_header}
  COMMAND ${CMAKE_COMMAND} "-DFILES=${fingerprint_list}" -DOUT=${fingerprint_header}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/fingerprint.cmake
  DEPENDS ${fingerprint_inputs} ${CMAKE_CURRENT_SOURCE_DIR}/fingerprint.cmake
  COMMENT "engine fingerprint for specimen checkpoints")
# Its own target too, so that a tree configured only for source checks (scripts/check-house) can
# make the one generated header without building the engine.
add_custom_target(shearbox_engine_fingerprint DEPENDS ${fingerprint_header})

add_library(shearbox_engine STATIC ${SHEARBOX_ENGINE_SOURCES} ${fingerprint_header})
target_include_directories(shearbox_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(shearbox_engine PUBLIC Threads::Threads PRIVATE shearbox_flags)
set_target_properties(shearbox_engine PROPERTIES SHEARBOX_HOT ON)  # see CMakeLists.txt, sanitizers
# The `omp simd` loops' reductions (the integration pass): the SIMD directives only, no OpenMP
# runtime is linked. No contraction into fused multiply-adds: the AVX-512 builds of the SIMD loops
# have FMA instructions, and contracting there would round differently from the other builds
# (docs/NUMERICS.md §9: every build gives the same results).
target_compile_options(shearbox_engine PRIVATE -fopenmp-simd -fno-trapping-math -ffp-contract=off)
