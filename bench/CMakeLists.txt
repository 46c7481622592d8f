# Uses the engine tests' grains and world (tests/engine/support.hpp).
add_executable(engine_throughput engine_throughput.cpp)
target_link_libraries(engine_throughput PRIVATE shearbox_engine shearbox_flags)
target_include_directories(engine_throughput PRIVATE ${PROJECT_SOURCE_DIR})

# Uses the loaded-box fixture of the engine tests.
add_executable(timestep_heating timestep_heating.cpp)
target_link_libraries(timestep_heating PRIVATE shearbox_engine shearbox_flags)
target_include_directories(timestep_heating PRIVATE ${PROJECT_SOURCE_DIR})

# Window peak stress ratio against window height (paper Fig. 6b) and the issue-4 acceptance run.
add_executable(window_height window_height.cpp)
target_link_libraries(window_height PRIVATE shearbox_api shearbox_flags)

# The numerical stability suite's long sweeps (docs/STABILITY.md).
add_executable(stability stability.cpp)
target_link_libraries(stability PRIVATE shearbox_api shearbox_flags)
target_include_directories(stability PRIVATE ${PROJECT_SOURCE_DIR})  # the small preset-D fixture

# The job store as the queue of many nodes under load: job lives and status reads per second.
add_executable(queue_throughput queue_throughput.cpp)
target_link_libraries(queue_throughput PRIVATE shearbox_server shearbox_flags)
