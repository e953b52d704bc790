# ao_hbao: screen-space HBAO (Bavoil, Sainz, Dimitrov 2008), GTAO (with its visibility bitmask) and
# the SAO-family estimator on one shared preparation, blur and upsampling. Highway is PRIVATE.
# No -march flags and no per-target Highway macros: Debian's 1.0.3 defaults compile AVX3, AVX2,
# SSE4, SSSE3 and SCALAR and pick the best at run time (STYLE.md); the sanitizer builds drop AVX2
# and SSSE3 for the whole build (CMakeLists.txt, ao_sanitize).
add_library(ao_hbao STATIC
  hbao.cpp
  hbao_scalar.cpp
  hbao_simd.cpp
  gtao_scalar.cpp
  gtao_simd.cpp
  sao_scalar.cpp
  sao_simd.cpp
)
target_include_directories(ao_hbao PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ao_hbao PUBLIC ao_core PRIVATE hwy::hwy)
