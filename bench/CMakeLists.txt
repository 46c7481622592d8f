add_executable(engine_throughput engine_throughput.cpp)
target_link_libraries(engine_throughput PRIVATE shearbox_engine shearbox_flags)

# Uses the loaded-box fixture of the engine tests.
add_executable(timestep_heating timestep_heating.cpp)
target_link_libraries(timestep_heating PRIVATE shearbox_engine shearbox_flags)
target_include_directories(timestep_heating PRIVATE ${PROJECT_SOURCE_DIR})
