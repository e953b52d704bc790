add_library(ao_test_support STATIC support.cpp)
target_include_directories(ao_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(ao_test_support PUBLIC
  AO_SHARED_SCENES="${AO_SHARED_SCENES}"
  AO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  AO_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(ao_test_support PUBLIC ao_core GTest::gtest)
