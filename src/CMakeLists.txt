# ao_core: math and camera conventions, images, G-buffer, scene model and loaders, sampling,
# parallel helpers, errors, JSON settings. OpenEXR, TBB, tinygltf and tinyobjloader are PRIVATE;
# OpenImageIO is not linked at all: it lives in the module aoval_oiio, opened on first use.

# libaoval_oiio.so: every use of OpenImageIO behind the C interface of oiio_module.h. Built beside
# the aoval executable, where an installed aoval looks for it; ao_core also bakes this path in,
# for test executables elsewhere in the build tree (image_codec.h).
add_library(aoval_oiio MODULE oiio_module.cpp)
target_link_libraries(aoval_oiio PRIVATE OpenImageIO::OpenImageIO ao_flags)
set_target_properties(aoval_oiio PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools/aoval)

add_library(ao_core STATIC
  ao_image_input.cpp
  ao_definition.cpp
  builtin.cpp
  camera.cpp
  error.cpp
  exr_io.cpp
  gbuffer.cpp
  gltf_loader.cpp
  image_codec.cpp
  loader_util.cpp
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
# Unity batches of eight files: fmt's and nlohmann::json's templates compile once a batch.
set_target_properties(ao_core PROPERTIES UNITY_BUILD ON)
target_include_directories(ao_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(ao_core PUBLIC GLM_FORCE_XYZW_ONLY
  PRIVATE AO_VERSION="${PROJECT_VERSION}" AO_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
    AO_OIIO_MODULE_NAME="$<TARGET_FILE_NAME:aoval_oiio>" AO_OIIO_MODULE_BUILD_PATH="$<TARGET_FILE:aoval_oiio>")
target_link_libraries(ao_core
  PUBLIC glm::glm nlohmann_json::nlohmann_json fmt::fmt ao_flags
  PRIVATE OpenEXR::OpenEXR TBB::tbb TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader ${CMAKE_DL_LIBS})
# Whatever links the core may decode a PNG: build the module with it.
add_dependencies(ao_core aoval_oiio)
