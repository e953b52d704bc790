set_property(DIRECTORY PROPERTY LABELS core)
ao_add_gtest(core_unit_test KIND unit
  SOURCES camera_test.cpp builtin_test.cpp manifest_test.cpp exr_io_test.cpp parallel_test.cpp
    fuzz_regressions_test.cpp statistics_test.cpp run_record_test.cpp
  LIBS ao_core OpenEXR::OpenEXR)
ao_add_gtest(loader_gltf_test KIND unit NO_LEAK_CHECK SOURCES loader_gltf_test.cpp LIBS ao_core)
ao_add_gtest(loader_obj_test KIND unit NO_LEAK_CHECK SOURCES loader_obj_test.cpp LIBS ao_core)
ao_add_gtest(gltf_invalid_test KIND unit SOURCES gltf_invalid_test.cpp LIBS ao_core)
