# ao_reference: the Embree ground truth (primary visibility and AO rays). Embree is PRIVATE.
add_library(ao_reference STATIC
  ray_scene.cpp
  gbuffer_render.cpp
  reference.cpp
  depth_layer.cpp
  raw_rays.h
)
target_include_directories(ao_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ao_reference PUBLIC ao_core PRIVATE embree TBB::tbb)
# sqrt without errno (values unchanged) so that the per-sample direction loops vectorise; a source
# property, so that it comes after ao_fp's -fno-fast-math, which would turn errno back on.
set_source_files_properties(reference.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
