# ao_hbao: screen-space HBAO (Bavoil, Sainz, Dimitrov 2008), blur and upsampling. Highway is PRIVATE.
add_library(ao_hbao STATIC
  hbao.cpp
)
target_include_directories(ao_hbao PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ao_hbao PUBLIC ao_core PRIVATE hwy::hwy)
