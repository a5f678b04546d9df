# libFuzzer targets (issue 12), built by tools/test.sh --sanitize in build-fuzz/ with clang and run for a
# bounded time over their corpus in tests/fuzz/corpus/<target>/.
foreach(target fuzz_world_yaml fuzz_sequences_reader)
  add_executable(${target} ${target}.cc)
  target_link_libraries(${target} PRIVATE dcuprl_world)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
