# Tests: one folder per module, one kind per executable (unit, simd, determinism, statistical,
# golden, slow). The module label comes from each folder's directory property.
include(GoogleTest)
find_package(GTest REQUIRED)
if(AO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# ao_add_gtest(NAME KIND kind [SLOW filter] [NO_LEAK_CHECK] [NO_UNITY] [OPTIMIZED] SOURCES ... LIBS ...)
# One executable per module and kind, its sources compiled as one translation unit (a unity
# build): GoogleTest's and nlohmann::json's templates then compile once per executable, not once
# per file, which is most of a test file's build time. NO_UNITY: for Highway's foreach_target
# sources, which include themselves once per SIMD target. KIND: the label of every case (unit, simd, determinism, statistical, golden, e2e: starts
# processes). SLOW: the cases matching this gtest filter ("Suite.Case:Other.*") also get the label
# `slow`: a second or more each on the release build, so `ctest -LE slow` is the quick loop.
# NO_LEAK_CHECK: under ASan, these tests run without LeakSanitizer (AddressSanitizer and UBSan
# stay on). For the tests that decode PNGs through the OpenImageIO module: at exit LSan's tracer
# crashes (signal 11) scanning the dlopen()ed OpenImageIO and its threads, after the tests passed.
function(ao_add_gtest name)
  cmake_parse_arguments(ARG "NO_LEAK_CHECK;NO_UNITY;OPTIMIZED" "KIND;SLOW" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  if(NOT ARG_NO_UNITY)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
  # The test code itself builds at -O0; the libraries it tests keep the preset's level (-O3, -Og).
  # Test code checks and calls, so it loses nothing, and compiles GoogleTest's templates in 0.8x the
  # time of -O1 (0.5x of -O3; under ASan 0.8x of -Og, while the libraries, with fewer templates and
  # more loops, compile fastest at -Og). No result changes: without fast math and with
  # -ffp-contract=off every level computes the same floats. OPTIMIZED: test code that computes
  # itself (brute-force sums, quadrature) keeps the preset's level.
  if(NOT ARG_OPTIMIZED)
    target_compile_options(${name} PRIVATE -O0)
  endif()
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} ao_test_support GTest::gtest GTest::gtest_main GTest::gmock)
  set(env "")
  if(ARG_NO_LEAK_CHECK AND AO_SANITIZE)
    set(env ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
  if(ARG_SLOW)
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 TEST_FILTER "-${ARG_SLOW}"
      PROPERTIES LABELS ${ARG_KIND} ${env})
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 TEST_FILTER "${ARG_SLOW}"
      TEST_LIST ${name}_slow PROPERTIES LABELS ${ARG_KIND} ${env})
    # A list of labels cannot pass through gtest_discover_tests' PROPERTIES, so a script that ctest
    # reads after the discovery's own sets both on the cases it listed, and a cost that makes
    # `ctest -j` start them first (a clean build has no timings yet): the long ones then run beside
    # the many short ones instead of alone at the end.
    set(labels "${CMAKE_CURRENT_BINARY_DIR}/${name}_slow_labels.cmake")
    file(WRITE "${labels}" "if(${name}_slow)\n  set_tests_properties(\${${name}_slow} PROPERTIES LABELS \"${ARG_KIND};slow\" COST 1000)\nendif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels}")
  else()
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
      PROPERTIES LABELS ${ARG_KIND} ${env})
  endif()
endfunction()

add_subdirectory(support)
add_subdirectory(core)
add_subdirectory(reference)
add_subdirectory(hbao)
add_subdirectory(report)
add_subdirectory(cli)
add_subdirectory(hard)
# The Slurm end-to-end test runs once, in the optimised build: under ASan+UBSan it would only
# re-test the merge, which tests/report covers, at several times the cost.
if(NOT AO_SANITIZE)
  add_subdirectory(cluster)
endif()
if(AO_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
