# The aoval command-line tool: one file per subcommand.
# Manifest-to-settings resolution, shared by the commands and the cross-module tests.
add_library(aoval_settings STATIC settings.cpp budget_run.cpp)
target_include_directories(aoval_settings PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aoval_settings PUBLIC ao_core ao_reference ao_hbao)
target_compile_options(aoval_settings PRIVATE ${AO_GLUE_OPTIONS})

# Every command, callable in-process (cli.h): the executable and the CLI tests link it.
add_library(aoval_cli STATIC
  cli.cpp
  cmd_gbuffer.cpp
  cmd_reference.cpp
  cmd_scenes.cpp
  cmd_compare.cpp
  cmd_report.cpp
  cmd_check.cpp
  cmd_sweep.cpp
  cmd_hbao.cpp
  cmd_run.cpp
  overlay.cpp
  pipeline.cpp
)
# One translation unit for the commands: each includes CLI11, a header-only library whose
# templates every file would otherwise compile again (~14 s a file at -O3, ~20 s under ASan).
set_target_properties(aoval_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
target_include_directories(aoval_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(aoval_cli PRIVATE ${AO_GLUE_OPTIONS})
target_link_libraries(aoval_cli PUBLIC aoval_settings ao_core ao_reference ao_hbao ao_report CLI11::CLI11 TBB::tbb)
add_executable(aoval main.cpp)
target_link_libraries(aoval PRIVATE aoval_cli)
# The executable names its commit in --version and every record's "version" (0.1.0+<commit>): only
# main.cpp includes the generated header, so a new commit recompiles one file and relinks aoval.
set(AO_BUILD_ID_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/build_id.h)
add_custom_target(aoval_build_id
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${AO_BUILD_ID_HEADER} -P ${PROJECT_SOURCE_DIR}/cmake/build_id.cmake
  BYPRODUCTS ${AO_BUILD_ID_HEADER}
  COMMENT "" VERBATIM)
add_dependencies(aoval aoval_build_id)
target_include_directories(aoval PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
