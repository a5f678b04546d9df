add_library(dcuprl_agent agent.cc agent_checkpoint.cc crops.cc episode_runner.cc networks.cc observation_source.cc replay_buffer.cc
  rl_trainer.cc sac_losses.cc sum_tree.cc training_log.cc)
target_link_libraries(dcuprl_agent PUBLIC dcuprl_depth ${TORCH_LIBRARIES})
target_compile_options(dcuprl_agent PUBLIC ${DCUPRL_TORCH_CXX_FLAGS})

add_executable(rl_train main_rl_train.cc)
target_link_libraries(rl_train PRIVATE dcuprl_agent opencv_core)
dcuprl_link_tcmalloc(rl_train)
set_target_properties(rl_train PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
