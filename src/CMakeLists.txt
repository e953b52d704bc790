# ao_core: math and camera conventions, images, G-buffer, scene model and loaders, sampling,
# parallel helpers, errors, JSON settings. OpenImageIO, TBB, tinygltf and tinyobjloader are PRIVATE.
add_library(ao_core STATIC
  ao_definition.cpp
  builtin.cpp
  camera.cpp
  error.cpp
  exr_io.cpp
  gbuffer.cpp
  gltf_loader.cpp
  manifest.cpp
  memory.cpp
  obj_loader.cpp
  parallel.cpp
  progress.cpp
  run_record.cpp
  sampling.cpp
  statistics.cpp
  scene.cpp
  texture_loader.cpp
)
target_include_directories(ao_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(ao_core PUBLIC GLM_FORCE_XYZW_ONLY
  PRIVATE AO_VERSION="${PROJECT_VERSION}" AO_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
target_link_libraries(ao_core
  PUBLIC glm::glm nlohmann_json::nlohmann_json fmt::fmt ao_flags
  PRIVATE OpenImageIO::OpenImageIO TBB::tbb TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader)
