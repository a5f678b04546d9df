find_package(benchmark REQUIRED)

# Every Google Benchmark binary's main(): the revision and the machine in the run's context.
add_library(dcuprl_bench_main STATIC bench_main.cc)
target_link_libraries(dcuprl_bench_main PUBLIC dcuprl_core benchmark::benchmark)
# What the LibTorch benchmarks share (bench_inputs.h): one training step's inputs, model files, a replay.
add_library(dcuprl_bench_inputs STATIC bench_inputs.cc)
target_link_libraries(dcuprl_bench_inputs PUBLIC dcuprl_agent)

#   dcuprl_bench(NAME LIBS lib... [TORCH]): NAME.cc into bin/; TORCH: tcmalloc (DESIGN.md)
function(dcuprl_bench name)
  cmake_parse_arguments(B "TORCH" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${B_LIBS})
  if(B_TORCH)
    dcuprl_link_tcmalloc(${name})
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endfunction()

dcuprl_bench(bench_world LIBS dcuprl_world dcuprl_bench_main)
dcuprl_bench(bench_depth LIBS dcuprl_bench_inputs dcuprl_bench_main TORCH)
dcuprl_bench(bench_agent LIBS dcuprl_bench_inputs dcuprl_bench_main TORCH)
dcuprl_bench(bench_evaluate LIBS dcuprl_eval dcuprl_bench_inputs dcuprl_bench_main TORCH)
# Not Google Benchmark: a table of each hot path against this CPU's measured limits.
dcuprl_bench(bench_roofline LIBS dcuprl_bench_inputs TORCH)
