# Google Benchmark binaries: run by hand, never as timed tests.
add_executable(hbao_bench hbao_bench.cpp)
target_include_directories(hbao_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/hbao)
target_link_libraries(hbao_bench PRIVATE ao_hbao benchmark::benchmark)
add_executable(reference_bench reference_bench.cpp)
target_include_directories(reference_bench PRIVATE ${PROJECT_SOURCE_DIR}/reference)
target_compile_definitions(reference_bench PRIVATE AO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(reference_bench PRIVATE ao_reference benchmark::benchmark)
