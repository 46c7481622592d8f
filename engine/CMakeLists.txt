add_library(shearbox_engine STATIC
  contact_samples.cpp
  direct_shear.cpp
  errors.cpp
  run_control.cpp
  material.cpp
  neighbor_list.cpp
  packing.cpp
  particles.cpp
  thread_team.cpp
  walls.cpp
  world.cpp)
target_include_directories(shearbox_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(shearbox_engine PUBLIC Threads::Threads PRIVATE shearbox_flags)
