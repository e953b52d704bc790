# aoval: measures how far screen-space HBAO is from a ray-traced ambient-occlusion ground truth.
cmake_minimum_required(VERSION 3.25)
project(aoval VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AO_WERROR "Treat warnings as errors (the ci preset turns it on)" OFF)
option(AO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AO_BUILD_TESTS "Build tests" ON)
option(AO_BUILD_BENCHMARKS "Build the Google Benchmark binaries in tests/bench" ON)
option(AO_FUZZ "Build only the core and the libFuzzer harnesses (clang; the fuzz preset)" OFF)
set(AO_SHARED_SCENES "${CMAKE_CURRENT_SOURCE_DIR}/../shared/scenes" CACHE PATH
    "Folder of the real models (../shared/scenes beside the checkout)")

find_package(embree 3.13 REQUIRED)
find_package(OpenEXR 3 REQUIRED)
find_package(OpenImageIO REQUIRED)  # only the module src/oiio_module.cpp links it
find_package(TBB REQUIRED)
find_package(hwy REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)

# Flags live on interface targets, never in CMAKE_CXX_FLAGS (STYLE.md).
add_library(ao_warnings INTERFACE)
target_compile_options(ao_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>
                       -Wno-missing-field-initializers $<$<BOOL:${AO_WERROR}>:-Werror>)
# Exact kernels must be bit-identical to their scalar twins: no fused multiply-add contraction.
add_library(ao_fp INTERFACE)
target_compile_options(ao_fp INTERFACE -ffp-contract=off -fno-fast-math)
add_library(ao_sanitize INTERFACE)
if(AO_SANITIZE)
  target_compile_options(ao_sanitize INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(ao_sanitize INTERFACE -fsanitize=address,undefined)
  # Under the sanitizers, Highway compiles three of its five targets here, for the whole build:
  # AVX3 (16 lanes), SSE4 (4 lanes) and SCALAR, so every kernel's tails and remainders still run
  # at two vector widths besides the scalar one, in half the compile time. AVX2 and SSSE3 share
  # those code paths at another width; the other presets test all five against the twins.
  target_compile_definitions(ao_sanitize INTERFACE "HWY_DISABLED_TARGETS=(HWY_AVX2|HWY_SSSE3)")
endif()
if(AO_FUZZ)
  target_compile_options(ao_sanitize INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  target_link_options(ao_sanitize INTERFACE -fsanitize=address,undefined)
endif()
add_library(ao_flags INTERFACE)
target_link_libraries(ao_flags INTERFACE ao_warnings ao_fp ao_sanitize)
# Glue: code that parses options and writes JSON, SVG and HTML, with no per-pixel loop. In Release it
# builds at -O1, not -O3: its run time is that of the calls it makes into the libraries, while -O3
# spends 1.5x the compile time on its templates (CLI11, nlohmann::json, fmt). Other build types keep
# their level (ASan's -Og is faster still to compile). Used on targets and single sources.
set(AO_GLUE_OPTIONS $<$<CONFIG:Release>:-O1>)

add_subdirectory(src)
if(AO_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(reference)
add_subdirectory(hbao_cpu)
add_subdirectory(tools)

if(AO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
