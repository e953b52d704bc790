set_property(DIRECTORY PROPERTY LABELS reference)
ao_add_gtest(reference_unit_test KIND unit SLOW "GBuffer.SponzaLeavesChangeWhatPrimaryRaysSee"
  SOURCES gbuffer_test.cpp sampling_test.cpp LIBS ao_reference)
ao_add_gtest(reference_determinism_test KIND determinism SOURCES determinism_test.cpp LIBS ao_reference)
ao_add_gtest(reference_statistical_test KIND statistical
  SOURCES closed_form_test.cpp convergence_test.cpp adaptive_test.cpp invariance_test.cpp definitions_test.cpp
    sides_budget_test.cpp big_triangle_test.cpp depth_layer_test.cpp
  LIBS ao_reference)
