set_property(DIRECTORY PROPERTY LABELS core)
ao_add_gtest(core_unit_test KIND unit
  SOURCES camera_test.cpp builtin_test.cpp manifest_test.cpp exr_io_test.cpp parallel_test.cpp
    fuzz_regressions_test.cpp statistics_test.cpp run_record_test.cpp gltf_invalid_test.cpp
  LIBS ao_core OpenEXR::OpenEXR)
# The loaders on real models, some with PNG textures decoded through the OpenImageIO module.
ao_add_gtest(core_loader_test KIND unit SLOW "LoaderObj.RealSponza" NO_LEAK_CHECK
  SOURCES loader_gltf_test.cpp loader_obj_test.cpp LIBS ao_core)
