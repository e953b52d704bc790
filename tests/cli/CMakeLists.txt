set_property(DIRECTORY PROPERTY LABELS cli)
# The `aoval` commands, in-process through ao::cli::RunCli (tools/aoval/cli.h); a few run the built
# executable (ao::test::AovalExe()) for what only a process shows, so they depend on the target.
add_library(ao_cli_test_support STATIC cli_support.cpp)
target_link_libraries(ao_cli_test_support PUBLIC ao_test_support aoval_cli)
target_include_directories(ao_cli_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The pipeline (`aoval run`), manifest -> settings resolution (tools/aoval/settings.h), the
# screen-space methods in the tools (one run of all four, aoval hbao --method, manifest sections,
# the sweep's method axis), aoval compare on other tools' AO images (multilayer EXR channels, PNGs
# with a stated transfer).
ao_add_gtest(cli_unit_test KIND unit SLOW "Methods.OneRunComparesEveryMethod"
  SOURCES cli_pipeline_test.cpp settings_test.cpp methods_test.cpp compare_inputs_test.cpp
  LIBS ao_cli_test_support aoval_settings ao_report ao_core)
add_dependencies(cli_unit_test aoval)
# Bad input and usage, one in-process run per case. Under ASan without LeakSanitizer: some cases
# decode PNGs through the OpenImageIO module (see NO_LEAK_CHECK in tests/CMakeLists.txt).
ao_add_gtest(cli_input_test KIND unit NO_LEAK_CHECK
  SOURCES cli_bad_input_test.cpp cli_usage_test.cpp LIBS ao_cli_test_support ao_core)
add_dependencies(cli_input_test aoval)
# The real executable, for what only a process shows (exit status, streams, environment, a kill).
ao_add_gtest(cli_process_test KIND e2e SLOW "CliProcess.KilledRunLeavesNoResultsAndTheNextRunCleansUp"
  SOURCES cli_process_test.cpp LIBS ao_cli_test_support ao_core)
add_dependencies(cli_process_test aoval)
ao_add_gtest(cli_determinism_test KIND determinism SOURCES cli_determinism_test.cpp LIBS ao_cli_test_support ao_core)
add_dependencies(cli_determinism_test aoval)
# The error budget (tools/aoval/budget_run.h + ao/report/budget.h), linked directly.
ao_add_gtest(budget_test KIND statistical OPTIMIZED
  SLOW "Budget.ComponentsSumToTheTotalOnEveryShippedScene:Budget.HeightfieldHasNoThicknessAndHbaoIntegratesItsLayer"
  SOURCES budget_test.cpp LIBS aoval_settings ao_report ao_test_support)
