add_library(shearbox_api STATIC job_spec.cpp job_runner.cpp parameter_list.cpp problem.cpp
            result_json.cpp specimen_store.cpp series_spec.cpp series_envelope.cpp ags4.cpp)
target_include_directories(shearbox_api PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(shearbox_api PUBLIC shearbox_engine shearbox_analysis nlohmann_json::nlohmann_json
                      PRIVATE shearbox_flags)
