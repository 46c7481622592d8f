add_library(shearbox_analysis STATIC
  bands.cpp
  boundary.cpp
  dilatancy.cpp
  energy_curves.cpp
  envelope.cpp
  evaluation.cpp
  fabric.cpp
  marked_columns.cpp
  relative_density.cpp
  strain_grid.cpp
  window_peak.cpp
  window_series.cpp
  window_stress.cpp)
target_include_directories(shearbox_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(shearbox_analysis PUBLIC shearbox_engine Eigen3::Eigen PRIVATE shearbox_flags)
set_target_properties(shearbox_analysis PROPERTIES SHEARBOX_HOT ON)  # see CMakeLists.txt, sanitizers
