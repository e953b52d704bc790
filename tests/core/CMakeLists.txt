set_property(DIRECTORY PROPERTY LABELS core)
ao_add_gtest(core_unit_test KIND unit
  SOURCES camera_test.cpp builtin_test.cpp manifest_test.cpp exr_io_test.cpp parallel_test.cpp
  LIBS ao_core)
