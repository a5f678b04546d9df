find_package(GTest REQUIRED)
include(GoogleTest)

# The LibTorch tests hold one lock, so two 2-thread torch processes never share the 2 cores (side by side
# the RL check took 532 s instead of 50). The learning checks take 40-50 s alone in Release and up to 250 s
# side by side under ctest -j; the sanitizer build (no tcmalloc, instrumented loops) is ~10x slower.
if(DCUPRL_SANITIZE)
  set(DCUPRL_LEARNING_TEST_TIMEOUT 3600)
else()
  set(DCUPRL_LEARNING_TEST_TIMEOUT 600)
endif()
# The smoke pipeline took 157 s on one machine and about 2.5 times that on a slower one (2026-12-15).
math(EXPR DCUPRL_PIPELINE_TEST_TIMEOUT "${DCUPRL_LEARNING_TEST_TIMEOUT} * 2")

# One test executable per folder of tests/, its sources found by name: <folder>/<module>_test.cc tests a
# library module, <folder>/<module>_cli_test.cc runs the executables as a user does (with the CLI runner and
# the kill/resume checks). A new test file is picked up at the next configure; nothing is listed by hand.
#   dcuprl_add_tests(NAME DIRS dir... [UNIT | CLI] LIBS lib... [TOOLS target...] [TORCH] [ONE_PROCESS]
#                    [TIMEOUT s])
# UNIT takes only the *_test.cc that are not *_cli_test.cc, CLI only the latter, neither both. TOOLS: the
# executables the tests run (built first). TORCH: tcmalloc and the torch_cores lock. ONE_PROCESS: one ctest
# entry for the whole executable (the tests share one expensive fixture) instead of one per test.
function(dcuprl_add_tests name)
  cmake_parse_arguments(T "UNIT;CLI;TORCH;ONE_PROCESS" "TIMEOUT" "DIRS;LIBS;TOOLS" ${ARGN})
  set(sources)
  foreach(dir IN LISTS T_DIRS)
    file(GLOB found CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cc)
    if(T_UNIT)
      list(FILTER found EXCLUDE REGEX "_cli_test\\.cc$")
    elseif(T_CLI)
      list(FILTER found INCLUDE REGEX "_cli_test\\.cc$")
    endif()
    list(APPEND sources ${found})
  endforeach()
  if(NOT sources)
    message(FATAL_ERROR "dcuprl_add_tests(${name}): no test sources in ${T_DIRS}")
  endif()
  add_executable(${name} ${sources} cli_runner.cc kill_resume.cc)
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE DCUPRL_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    DCUPRL_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp" DCUPRL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(T_TOOLS)
    add_dependencies(${name} ${T_TOOLS})
  endif()
  set(properties)
  if(T_TIMEOUT)
    list(APPEND properties TIMEOUT ${T_TIMEOUT})
  endif()
  if(T_TORCH)
    dcuprl_link_tcmalloc(${name})
    list(APPEND properties RESOURCE_LOCK torch_cores)
  endif()
  if(T_ONE_PROCESS)
    add_test(NAME ${name} COMMAND ${name})
    if(properties)
      set_tests_properties(${name} PROPERTIES ${properties})
    endif()
  else()
    if(properties)
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES ${properties})
    else()
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120)
    endif()
  endif()
endfunction()

# Unit tests of the libraries.
dcuprl_add_tests(core_tests DIRS core UNIT LIBS dcuprl_core)
dcuprl_add_tests(collect_tests DIRS collect UNIT LIBS dcuprl_world assimp::assimp opencv_core opencv_imgcodecs)
# collect and the dataset tools, run as a user runs them.
dcuprl_add_tests(collect_cli_tests DIRS collect tools CLI LIBS dcuprl_world opencv_core opencv_imgcodecs
  TOOLS collect dataset_inspect dataset_export dataset_merge world_check TIMEOUT 300)
# The depth network: warping, losses, networks, data, learning checks, depth_train end to end.
dcuprl_add_tests(depth_tests DIRS depth_train LIBS dcuprl_depth TOOLS collect dataset_export depth_train TORCH
  TIMEOUT ${DCUPRL_LEARNING_TEST_TIMEOUT})
# The agent: checkpoint, sum tree, replay, losses, crops, updates, episodes; rl_train end to end (resume,
# learning check).
dcuprl_add_tests(rl_tests DIRS rl_train LIBS dcuprl_agent TOOLS rl_train TORCH TIMEOUT ${DCUPRL_LEARNING_TEST_TIMEOUT})
# evaluate's modules: statistics, the episodes format, videos, the report's sections.
dcuprl_add_tests(eval_unit_tests DIRS evaluate UNIT LIBS dcuprl_eval opencv_core opencv_imgcodecs opencv_videoio)
# evaluate and the whole pipeline end to end (smoke profile): one process runs the pipeline for all tests.
dcuprl_add_tests(evaluate_tests DIRS evaluate CLI LIBS dcuprl_eval opencv_core opencv_imgcodecs opencv_videoio
  TOOLS collect dataset_inspect depth_train rl_train evaluate TORCH ONE_PROCESS TIMEOUT ${DCUPRL_PIPELINE_TEST_TIMEOUT})

# The workflow engine: bad configuration; parallel vs serial in parts with a killed job, and (as root) a local
# Slurm cluster with runs/ on sshfs.
# The bad-config case runs no job, so it takes no lock and runs beside the LibTorch tests.
foreach(workflow_case bad-config parallel-resume)
  add_test(NAME workflow_${workflow_case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/workflow/workflow_test.sh ${CMAKE_BINARY_DIR}/bin ${workflow_case})
  set_tests_properties(workflow_${workflow_case} PROPERTIES TIMEOUT ${DCUPRL_PIPELINE_TEST_TIMEOUT}
                       ENVIRONMENT "TMPDIR=${CMAKE_BINARY_DIR}/test_tmp")
endforeach()
set_tests_properties(workflow_parallel-resume PROPERTIES RESOURCE_LOCK torch_cores)

# The run registry on a network file system the test mounts itself (sshfs, twice: two nodes), eight jobs of
# every stage at once through both; skipped where FUSE is missing.
add_test(NAME registry_shared_fs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/workflow/shared_fs_test.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(registry_shared_fs PROPERTIES TIMEOUT ${DCUPRL_PIPELINE_TEST_TIMEOUT} SKIP_RETURN_CODE 77
                     RESOURCE_LOCK torch_cores ENVIRONMENT "TMPDIR=${CMAKE_BINARY_DIR}/test_tmp")

# The documentation against the tree: every relative link and image resolves, every command in a code block
# names a script or executable that exists, and every --flag it gives one of ours is in that one's --help.
# The benchmarks are among the executables the docs show, so it needs the build that has them.
if(DCUPRL_BUILD_BENCHMARKS)
  # tools/bench/keep_bench.py keeps a real benchmark run: its table names the revision, machine and command.
  add_test(NAME keep_bench COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/keep_bench_check.py ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
  add_test(NAME docs_check COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/docs_check.py ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
endif()
