set_property(DIRECTORY PROPERTY LABELS hard)
# The hard-case suite (DESIGN.md §6) through both renderers and the region metrics.
ao_add_gtest(hard_cases_test KIND statistical SLOW "HardCases.EveryManifestStaysFiniteAndInRangeOnBothSides" SOURCES hard_cases_test.cpp
  LIBS aoval_settings ao_reference ao_hbao ao_report)
