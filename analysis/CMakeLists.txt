add_library(shearbox_analysis STATIC boundary.cpp)
target_include_directories(shearbox_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(shearbox_analysis PUBLIC shearbox_engine PRIVATE shearbox_flags)
