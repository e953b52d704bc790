set_property(DIRECTORY PROPERTY LABELS reference)
ao_add_gtest(reference_gbuffer_test KIND unit SOURCES gbuffer_test.cpp LIBS ao_reference)
ao_add_gtest(reference_determinism_test KIND determinism SOURCES determinism_test.cpp LIBS ao_reference)
ao_add_gtest(reference_closed_form_test KIND statistical SOURCES closed_form_test.cpp LIBS ao_reference)
