set_property(DIRECTORY PROPERTY LABELS cli)
# End-to-end tests of the `aoval` executable: they run the built binary (ao::test::AovalExe()),
# so each depends on the aoval target.
add_library(ao_cli_test_support STATIC cli_support.cpp)
target_link_libraries(ao_cli_test_support PUBLIC ao_test_support aoval_cli)
target_include_directories(ao_cli_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
foreach(t cli_usage_test cli_bad_input_test cli_pipeline_test)
  ao_add_gtest(${t} KIND unit SOURCES ${t}.cpp LIBS ao_cli_test_support ao_core)
  add_dependencies(${t} aoval)
endforeach()
# The real executable, for what only a process shows (exit status, streams, environment, a kill).
ao_add_gtest(cli_process_test KIND e2e SOURCES cli_process_test.cpp LIBS ao_cli_test_support ao_core)
add_dependencies(cli_process_test aoval)
ao_add_gtest(cli_determinism_test KIND determinism SOURCES cli_determinism_test.cpp LIBS ao_cli_test_support ao_core)
add_dependencies(cli_determinism_test aoval)
# Manifest -> settings resolution (tools/aoval/settings.h), linked directly: no process started.
ao_add_gtest(settings_test KIND unit SOURCES settings_test.cpp LIBS aoval_settings ao_core)
# The error budget (tools/aoval/budget_run.h + ao/report/budget.h), linked directly.
ao_add_gtest(budget_test KIND statistical SOURCES budget_test.cpp LIBS aoval_settings ao_report ao_test_support)
# The screen-space methods in the tools: one run of all four, aoval hbao --method, manifest sections,
# the sweep's method axis (in-process, through RunCli and the settings/report libraries).
ao_add_gtest(methods_test KIND unit SOURCES methods_test.cpp LIBS ao_cli_test_support aoval_settings ao_report ao_core)
# aoval compare on other tools' AO images: multilayer EXR channels, PNGs with a stated transfer.
ao_add_gtest(compare_inputs_test KIND unit SOURCES compare_inputs_test.cpp LIBS ao_cli_test_support ao_core)
