set_property(DIRECTORY PROPERTY LABELS hbao)
# HBAO, GTAO and its visibility bitmask, SAO (hbao_cpu/): closed forms, open planes, brute force,
# scaling laws, `aoval hbao` in-process (tools/aoval/cli.h). The filters' weight and log helpers
# are tested against closed forms from the kernels' header (hbao_cpu/).
ao_add_gtest(hbao_unit_test KIND unit OPTIMIZED
  SLOW "SaoOpenPlane.ExactlyOneEverywhere:GtaoCrease.ClosedFormWithinDerivedBound:HbaoConvergence.HeightfieldApproachesUniformTruth"
  SOURCES hbao_test.cpp hbao_convergence_test.cpp hbao_cli_test.cpp sao_test.cpp gtao_test.cpp
  LIBS ao_hbao ao_core ao_cli_test_support)
target_include_directories(hbao_unit_test PRIVATE ${PROJECT_SOURCE_DIR}/hbao_cpu)
# Each method's SIMD targets against its scalar twin, bit for bit (Highway's per-target tests).
ao_add_gtest(hbao_simd_test KIND simd NO_UNITY SOURCES hbao_simd_test.cpp sao_simd_test.cpp gtao_simd_test.cpp
  LIBS ao_hbao hwy::hwy hwy::hwy_test)
# The same image for any thread count.
ao_add_gtest(hbao_determinism_test KIND determinism
  SOURCES hbao_determinism_test.cpp sao_determinism_test.cpp gtao_determinism_test.cpp LIBS ao_hbao)
# Against the Embree references (`hbao`, `cosine`) and closed-form integrals, with derived bounds.
ao_add_gtest(hbao_statistical_test KIND statistical OPTIMIZED
  SLOW "HbaoFalloff.QuadraticFalloffOnACreaseMatchesItsIntegral:GtaoReference.HeightfieldConvergesToCosineReference"
  SOURCES hbao_numbers_test.cpp hbao_reference_test.cpp gtao_reference_test.cpp LIBS ao_hbao ao_reference)
