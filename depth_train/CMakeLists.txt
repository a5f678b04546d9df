add_library(dcuprl_depth depth_networks.cc inverse_warp.cc losses.cc resnet.cc)
target_link_libraries(dcuprl_depth PUBLIC dcuprl_world ${TORCH_LIBRARIES})
target_compile_options(dcuprl_depth PUBLIC ${DCUPRL_TORCH_CXX_FLAGS})
