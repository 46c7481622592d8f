# Plots as SVG from a job's result documents (plots/README.md says why this is its own library).
add_library(shearbox_plots STATIC svg.cpp axes.cpp colour_scale.cpp chart.cpp field_plot.cpp
            columns_plot.cpp rose_plot.cpp job_plots.cpp envelope_plot.cpp)
target_include_directories(shearbox_plots PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shearbox_plots PUBLIC nlohmann_json::nlohmann_json PRIVATE shearbox_flags)
