# The aoval command-line tool: one file per subcommand.
# Manifest-to-settings resolution, shared by the commands and the cross-module tests.
add_library(aoval_settings STATIC settings.cpp budget_run.cpp)
target_include_directories(aoval_settings PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aoval_settings PUBLIC ao_core ao_reference ao_hbao)

add_executable(aoval
  main.cpp
  cmd_gbuffer.cpp
  cmd_reference.cpp
  cmd_scenes.cpp
  cmd_compare.cpp
  cmd_report.cpp
  cmd_check.cpp
  cmd_sweep.cpp
  cmd_hbao.cpp
  cmd_run.cpp
)
target_link_libraries(aoval PRIVATE aoval_settings ao_core ao_reference ao_hbao ao_report CLI11::CLI11 TBB::tbb)
