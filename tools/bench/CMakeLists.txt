find_package(benchmark REQUIRED)
add_executable(bench_world bench_world.cc)
target_link_libraries(bench_world PRIVATE dcuprl_world benchmark::benchmark)
set_target_properties(bench_world PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_executable(bench_depth bench_depth.cc)
target_link_libraries(bench_depth PRIVATE dcuprl_depth benchmark::benchmark)
dcuprl_link_tcmalloc(bench_depth)
set_target_properties(bench_depth PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_executable(bench_agent bench_agent.cc)
target_link_libraries(bench_agent PRIVATE dcuprl_agent benchmark::benchmark)
dcuprl_link_tcmalloc(bench_agent)
set_target_properties(bench_agent PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_executable(bench_evaluate bench_evaluate.cc)
target_link_libraries(bench_evaluate PRIVATE dcuprl_eval benchmark::benchmark)
dcuprl_link_tcmalloc(bench_evaluate)
set_target_properties(bench_evaluate PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
