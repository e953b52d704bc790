# Tests: one folder per module, one kind per executable (unit, simd, determinism, statistical,
# golden, slow). The module label comes from each folder's directory property.
include(GoogleTest)
find_package(GTest REQUIRED)
if(AO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# ao_add_gtest(NAME KIND kind SOURCES ... LIBS ...)
# NO_LEAK_CHECK: under ASan, these tests run without LeakSanitizer (AddressSanitizer and UBSan
# stay on). For the tests that decode PNGs through the OpenImageIO module: at exit LSan's tracer
# crashes (signal 11) scanning the dlopen()ed OpenImageIO and its threads, after the tests passed.
function(ao_add_gtest name)
  cmake_parse_arguments(ARG "NO_LEAK_CHECK" "KIND" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} ao_test_support GTest::gtest GTest::gtest_main GTest::gmock)
  if(ARG_NO_LEAK_CHECK AND AO_SANITIZE)
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
      PROPERTIES LABELS ${ARG_KIND} ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  else()
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
      PROPERTIES LABELS ${ARG_KIND})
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
