find_package(benchmark REQUIRED)
add_executable(bench_world bench_world.cc)
target_link_libraries(bench_world PRIVATE dcuprl_world benchmark::benchmark)
set_target_properties(bench_world PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
