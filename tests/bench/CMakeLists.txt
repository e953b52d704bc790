# Google Benchmark binaries: run by hand, never as timed tests.
add_executable(hbao_bench hbao_bench.cpp)
target_include_directories(hbao_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/hbao)
target_link_libraries(hbao_bench PRIVATE ao_hbao benchmark::benchmark)
