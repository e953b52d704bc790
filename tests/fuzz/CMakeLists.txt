# libFuzzer harnesses (clang only: the fuzz preset). tools/fuzz.sh builds and runs them.
foreach(name manifest gltf obj gbuffer)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ao_core)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
