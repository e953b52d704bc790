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
# The writers are glue (AO_GLUE_OPTIONS); metrics, regions, error maps, compare and the budget keep
# the build's level: they loop over pixels.
set_source_files_properties(check.cpp svg_plot.cpp report_writers.cpp sweep.cpp xml_util.cpp
  PROPERTIES COMPILE_OPTIONS "${AO_GLUE_OPTIONS}")
