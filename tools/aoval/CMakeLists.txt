# The aoval command-line tool: one file per subcommand.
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
  settings.cpp
)
target_link_libraries(aoval PRIVATE ao_core ao_reference ao_hbao ao_report CLI11::CLI11 TBB::tbb)
