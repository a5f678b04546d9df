add_library(dcuprl_depth adam_file.cc depth_metrics.cc depth_model.cc depth_sample_image.cc depth_networks.cc frame_store.cc interchange.cc inverse_warp.cc losses.cc
  eval_table.cc evaluation.cc frozen_disp_net.cc model_file.cc network_input.cc padded_decoder.cc pose_evaluation.cc precision.cc precision_config.cc resnet.cc snippet_dataset.cc snippet_objective.cc state_dict_file.cc torch_device.cc trainer.cc
  weight_transfer.cc work_counter.cc)
target_link_libraries(dcuprl_depth PUBLIC dcuprl_world ${TORCH_LIBRARIES} PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_options(dcuprl_depth PUBLIC ${DCUPRL_TORCH_CXX_FLAGS})

add_executable(depth_train main_depth_train.cc)
target_link_libraries(depth_train PRIVATE dcuprl_depth opencv_core)
dcuprl_link_tcmalloc(depth_train)
set_target_properties(depth_train PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
