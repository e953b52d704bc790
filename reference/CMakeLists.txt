# ao_reference: the Embree ground truth (primary visibility and AO rays). Embree is PRIVATE.
add_library(ao_reference STATIC
  ray_scene.cpp
  gbuffer_render.cpp
  reference.cpp
  raw_rays.h
)
target_include_directories(ao_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ao_reference PUBLIC ao_core PRIVATE embree TBB::tbb)
