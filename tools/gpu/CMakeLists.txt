# The LibTorch parts alone, for a machine that has a LibTorch (a GPU's PyTorch) and a compiler but none of
# Debian's libraries: the depth network, the agent, the work counter and bench_roofline, with the
# header-only libraries tools/gpu/prepare.sh carries (Eigen, nlohmann/json, CLI11, spdlog, fmt). No world,
# no HDF5, no registry: what the hot paths need and nothing else. tools/gpu/run.sh configures and runs it.
cmake_minimum_required(VERSION 3.18)
project(dcuprl_device LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(DCUPRL_HEADERS "" CACHE PATH "the header-only libraries prepare.sh carried (holds eigen3/, nlohmann/, CLI/, spdlog/, fmt/)")
set(DCUPRL_REVISION "unknown" CACHE STRING "the git revision the tree was copied at")
if(NOT EXISTS "${DCUPRL_HEADERS}/eigen3/Eigen/Core")
  message(FATAL_ERROR "DCUPRL_HEADERS='${DCUPRL_HEADERS}' holds no eigen3/Eigen/Core: run tools/gpu/prepare.sh first")
endif()
find_package(Torch REQUIRED)

set(root ${CMAKE_CURRENT_SOURCE_DIR}/../..)
file(WRITE ${CMAKE_BINARY_DIR}/generated/dcuprl_git_rev.h "#define DCUPRL_GIT_REV \"${DCUPRL_REVISION}\"\n")
set(sources
  core/atomic_file.cc core/build_info.cc core/machine_info.cc core/fault_injection.cc core/rng.cc core/sha256.cc core/signals.cc core/threads.cc
  depth_train/adam_file.cc depth_train/depth_model.cc depth_train/depth_networks.cc depth_train/inverse_warp.cc
  depth_train/losses.cc depth_train/model_file.cc depth_train/network_input.cc depth_train/precision.cc
  depth_train/resnet.cc depth_train/snippet_objective.cc depth_train/torch_device.cc depth_train/work_counter.cc
  rl_train/agent.cc rl_train/crops.cc rl_train/networks.cc rl_train/sac_losses.cc
  tools/bench/bench_inputs.cc)
list(TRANSFORM sources PREPEND ${root}/)
add_library(dcuprl_device_torch STATIC ${sources})
target_include_directories(dcuprl_device_torch PUBLIC ${root} ${DCUPRL_HEADERS} ${DCUPRL_HEADERS}/eigen3
  PRIVATE ${CMAKE_BINARY_DIR}/generated)
# spdlog (header-only without SPDLOG_COMPILED_LIB) and fmt compiled into each user: no libspdlog or libfmt there.
target_compile_definitions(dcuprl_device_torch PUBLIC SPDLOG_FMT_EXTERNAL FMT_HEADER_ONLY
  PRIVATE DCUPRL_SOURCE_ASSETS_DIR="${root}/assets")
target_compile_options(dcuprl_device_torch PUBLIC -Wall -Wextra)
target_link_libraries(dcuprl_device_torch PUBLIC ${TORCH_LIBRARIES})

add_executable(bench_roofline ${root}/tools/bench/bench_roofline.cc)
target_link_libraries(bench_roofline PRIVATE dcuprl_device_torch)
