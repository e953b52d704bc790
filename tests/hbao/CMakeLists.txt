set_property(DIRECTORY PROPERTY LABELS hbao)
ao_add_gtest(hbao_test KIND unit SOURCES hbao_test.cpp LIBS ao_hbao)
# The filters' weight and log helpers are tested against closed forms from the kernels' header.
target_include_directories(hbao_test PRIVATE ${PROJECT_SOURCE_DIR}/hbao_cpu)
ao_add_gtest(hbao_simd_test KIND simd SOURCES hbao_simd_test.cpp LIBS ao_hbao hwy::hwy hwy::hwy_test)
ao_add_gtest(hbao_determinism_test KIND determinism SOURCES hbao_determinism_test.cpp LIBS ao_hbao)
ao_add_gtest(hbao_numbers_test KIND statistical SOURCES hbao_numbers_test.cpp LIBS ao_hbao ao_reference)
ao_add_gtest(hbao_convergence_test KIND unit SOURCES hbao_convergence_test.cpp LIBS ao_hbao)
# aoval hbao in-process (tools/aoval/cli.h).
ao_add_gtest(hbao_cli_test KIND unit SOURCES hbao_cli_test.cpp LIBS ao_core ao_cli_test_support)
ao_add_gtest(hbao_reference_test KIND statistical SOURCES hbao_reference_test.cpp LIBS ao_hbao ao_reference)
# SAO-family estimator (SsaoMethod::kSao): unit (open plane, brute force, scaling laws), per-target
# SIMD == twin (sao_simd_test), thread counts (sao_determinism_test).
ao_add_gtest(sao_test KIND unit SOURCES sao_test.cpp LIBS ao_hbao)
ao_add_gtest(sao_simd_test KIND simd SOURCES sao_simd_test.cpp LIBS ao_hbao hwy::hwy hwy::hwy_test)
ao_add_gtest(sao_determinism_test KIND determinism SOURCES sao_determinism_test.cpp LIBS ao_hbao)
# GTAO and its visibility bitmask (hbao_cpu/gtao_*.cpp): closed forms, per-target bit identity,
# thread determinism and convergence to the Embree `cosine` reference.
ao_add_gtest(gtao_test KIND unit SOURCES gtao_test.cpp LIBS ao_hbao)
ao_add_gtest(gtao_simd_test KIND simd SOURCES gtao_simd_test.cpp LIBS ao_hbao hwy::hwy hwy::hwy_test)
ao_add_gtest(gtao_determinism_test KIND determinism SOURCES gtao_determinism_test.cpp LIBS ao_hbao)
ao_add_gtest(gtao_reference_test KIND statistical SOURCES gtao_reference_test.cpp LIBS ao_hbao ao_reference)
