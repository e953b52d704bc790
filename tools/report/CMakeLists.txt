# ao_report: metrics, error maps, time-versus-quality curves, HTML/Markdown/JUnit writers.
add_library(ao_report STATIC
  metrics.cpp
  regions.cpp
  error_maps.cpp
  compare.cpp
  check.cpp
  svg_plot.cpp
  report_writers.cpp
  xml_util.cpp
  sweep.cpp
  budget.cpp
)
target_include_directories(ao_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ao_report PUBLIC ao_core)
