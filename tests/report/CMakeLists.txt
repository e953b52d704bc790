set_property(DIRECTORY PROPERTY LABELS report)
ao_add_gtest(report_unit_test KIND unit
  SOURCES metrics_test.cpp regions_test.cpp check_test.cpp report_test.cpp sweep_test.cpp svg_plot_test.cpp
  LIBS ao_report ao_cli_test_support)
ao_add_gtest(report_statistical_test KIND statistical SOURCES noise_aware_test.cpp LIBS ao_report)
# The gate on the default scene against reports/baselines/demo.json (AOVAL_UPDATE_BASELINES=1 rewrites it).
ao_add_gtest(report_gate_test KIND golden SLOW "*" SOURCES gate_test.cpp LIBS ao_core ao_cli_test_support)
# report.html in a real browser: headless Chromium (Debian's `chromium`, installed by tools/setup.sh;
# the test fails, not skips, without it) renders an `aoval run` folder's report offline.
# Not under the sanitizers: the browser is not instrumented, and the report it renders is the one
# the other tests check in every build.
if(NOT AO_SANITIZE)
  ao_add_gtest(report_chromium_test KIND e2e SLOW "*" SOURCES report_chromium_test.cpp LIBS ao_cli_test_support ao_core)
  add_dependencies(report_chromium_test aoval)
endif()
