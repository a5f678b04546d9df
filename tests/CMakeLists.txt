find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests of the libraries.
add_executable(core_tests
  core/config_test.cc core/motion_test.cc core/registry_test.cc core/rng_test.cc core/sequences_io_test.cc core/sha256_test.cc
  core/step_csv_test.cc core/tensorboard_events_test.cc core/threads_test.cc core/blocks_test.cc)
target_link_libraries(core_tests PRIVATE dcuprl_core GTest::gtest_main)
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60)

add_executable(collect_tests
  collect/collision_test.cc collect/env_test.cc collect/render_test.cc collect/world_test.cc)
target_link_libraries(collect_tests PRIVATE dcuprl_world GTest::gtest_main assimp::assimp opencv_core opencv_imgcodecs)
target_compile_definitions(collect_tests PRIVATE DCUPRL_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp")
gtest_discover_tests(collect_tests DISCOVERY_TIMEOUT 60)

# Integration tests: the executables, run as a user runs them.
add_executable(collect_cli_tests collect/collect_cli_test.cc tools/dataset_tools_test.cc cli_runner.cc kill_resume.cc)
target_link_libraries(collect_cli_tests PRIVATE dcuprl_world GTest::gtest_main opencv_core opencv_imgcodecs)
target_compile_definitions(collect_cli_tests PRIVATE DCUPRL_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  DCUPRL_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp" DCUPRL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(collect_cli_tests collect dataset_inspect dataset_export dataset_merge world_check)
gtest_discover_tests(collect_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The depth network: warping, losses, networks, learning checks.
add_executable(depth_tests depth_train/inverse_warp_test.cc depth_train/losses_test.cc depth_train/overfit_test.cc
  depth_train/metrics_test.cc depth_train/frame_store_test.cc depth_train/snippet_dataset_test.cc depth_train/model_file_test.cc
  depth_train/depth_model_test.cc depth_train/depth_networks_test.cc depth_train/snippet_objective_test.cc
  depth_train/depth_train_cli_test.cc
  depth_train/self_supervised_test.cc cli_runner.cc kill_resume.cc)
target_link_libraries(depth_tests PRIVATE dcuprl_depth GTest::gtest_main)
target_compile_definitions(depth_tests PRIVATE DCUPRL_BIN_DIR="${CMAKE_BINARY_DIR}/bin" DCUPRL_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp"
  DCUPRL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(depth_tests collect dataset_export depth_train)
dcuprl_link_tcmalloc(depth_tests)
# The learning checks take 40-50 s alone in Release and up to 250 s side by side under ctest -j; the
# sanitizer build (no tcmalloc, instrumented loops) is ~10x slower. The LibTorch tests hold one lock, so two
# 2-thread torch processes never share the 2 cores (side by side the RL check took 532 s instead of 50).
if(DCUPRL_SANITIZE)
  set(DCUPRL_LEARNING_TEST_TIMEOUT 3600)
else()
  set(DCUPRL_LEARNING_TEST_TIMEOUT 600)
endif()
gtest_discover_tests(depth_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT ${DCUPRL_LEARNING_TEST_TIMEOUT} RESOURCE_LOCK torch_cores)

# The agent: sum tree, replay, losses, crops, updates; rl_train end to end (resume, learning check).
add_executable(rl_tests rl_train/agent_checkpoint_test.cc rl_train/agent_test.cc rl_train/crops_test.cc rl_train/episode_runner_test.cc rl_train/sum_tree_test.cc rl_train/replay_test.cc rl_train/sac_losses_test.cc
  rl_train/rl_train_cli_test.cc cli_runner.cc kill_resume.cc)
target_link_libraries(rl_tests PRIVATE dcuprl_agent GTest::gtest_main)
target_compile_definitions(rl_tests PRIVATE DCUPRL_BIN_DIR="${CMAKE_BINARY_DIR}/bin" DCUPRL_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp")
add_dependencies(rl_tests rl_train)
dcuprl_link_tcmalloc(rl_tests)
gtest_discover_tests(rl_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT ${DCUPRL_LEARNING_TEST_TIMEOUT} RESOURCE_LOCK torch_cores)

# evaluate: statistics, the episodes format; evaluate and the whole pipeline end to end (smoke profile).
add_executable(eval_unit_tests evaluate/statistics_test.cc evaluate/episodes_file_test.cc evaluate/episode_video_test.cc
  evaluate/report_model_test.cc cli_runner.cc)
target_link_libraries(eval_unit_tests PRIVATE dcuprl_eval GTest::gtest_main opencv_core opencv_imgcodecs opencv_videoio)
target_compile_definitions(eval_unit_tests PRIVATE DCUPRL_BIN_DIR="${CMAKE_BINARY_DIR}/bin" DCUPRL_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp")
gtest_discover_tests(eval_unit_tests DISCOVERY_TIMEOUT 120)

add_executable(evaluate_tests evaluate/evaluate_cli_test.cc cli_runner.cc kill_resume.cc)
target_link_libraries(evaluate_tests PRIVATE dcuprl_eval GTest::gtest_main opencv_core opencv_imgcodecs opencv_videoio)
target_compile_definitions(evaluate_tests PRIVATE DCUPRL_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  DCUPRL_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp" DCUPRL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(evaluate_tests collect dataset_inspect depth_train rl_train evaluate)
dcuprl_link_tcmalloc(evaluate_tests)
# One process runs the smoke pipeline for all its tests (gtest_discover_tests would run it per test).
add_test(NAME evaluate_tests COMMAND evaluate_tests)
# The smoke pipeline took 157 s on one machine and about 2.5 times that on a slower one (2026-12-15).
math(EXPR DCUPRL_PIPELINE_TEST_TIMEOUT "${DCUPRL_LEARNING_TEST_TIMEOUT} * 2")
set_tests_properties(evaluate_tests PROPERTIES TIMEOUT ${DCUPRL_PIPELINE_TEST_TIMEOUT} RESOURCE_LOCK torch_cores)

# The workflow engine: bad configuration; parallel vs serial with a killed job, and (as root) a local Slurm cluster.
foreach(workflow_case bad-config parallel-resume)
  add_test(NAME workflow_${workflow_case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/workflow/workflow_test.sh ${CMAKE_BINARY_DIR}/bin ${workflow_case})
  set_tests_properties(workflow_${workflow_case} PROPERTIES TIMEOUT ${DCUPRL_PIPELINE_TEST_TIMEOUT}
                       RESOURCE_LOCK torch_cores ENVIRONMENT "TMPDIR=${CMAKE_BINARY_DIR}/test_tmp")
endforeach()
