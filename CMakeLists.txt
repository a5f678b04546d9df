cmake_minimum_required(VERSION 3.25)
project(depth_cuprl LANGUAGES C CXX)

option(DCUPRL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DCUPRL_BUILD_BENCHMARKS "Build the Google Benchmark programs in tools/bench" ON)
option(DCUPRL_SANITIZE "AddressSanitizer + UBSan build (links no tcmalloc)" OFF)
option(DCUPRL_FUZZ "libFuzzer targets in tests/fuzz (clang; with DCUPRL_SANITIZE)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra)
if(DCUPRL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DCUPRL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT DCUPRL_SANITIZE)
    message(FATAL_ERROR "DCUPRL_FUZZ needs clang (CC=clang CXX=clang++) and DCUPRL_SANITIZE=ON")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage instrumentation of the code under test
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(fcl REQUIRED)
find_package(assimp REQUIRED)
find_package(embree 3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Protobuf REQUIRED)
find_package(Torch REQUIRED)
# Debian's libraries use the C++11 ABI; a LibTorch built with the old one (some CUDA downloads) cannot link.
if(TORCH_CXX_FLAGS MATCHES "_GLIBCXX_USE_CXX11_ABI=0")
  message(FATAL_ERROR "The LibTorch at ${Torch_DIR} uses _GLIBCXX_USE_CXX11_ABI=0, but Debian's libraries "
                      "(assimp, yaml-cpp, ...) use the C++11 ABI. Use a LibTorch built with the cxx11 ABI "
                      "(the 'cxx11 ABI' download) and pass -DTorch_DIR=<it>/share/cmake/Torch.")
endif()
separate_arguments(DCUPRL_TORCH_CXX_FLAGS UNIX_COMMAND "${TORCH_CXX_FLAGS}")

# The revision every output records as created_by, refreshed at every build.
set(DCUPRL_GIT_REV_HEADER ${CMAKE_BINARY_DIR}/generated/dcuprl_git_rev.h)
add_custom_target(dcuprl_git_rev
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${DCUPRL_GIT_REV_HEADER}
          -P ${CMAKE_SOURCE_DIR}/cmake/write_git_rev.cmake
  BYPRODUCTS ${DCUPRL_GIT_REV_HEADER}
  COMMENT "Recording the git revision")

# Torch executables get tcmalloc (see DESIGN.md, performance notes); the sanitizer build must not.
set(DCUPRL_TCMALLOC /usr/lib/x86_64-linux-gnu/libtcmalloc_minimal.so.4)
function(dcuprl_link_tcmalloc target)
  if(NOT DCUPRL_SANITIZE AND EXISTS ${DCUPRL_TCMALLOC})
    target_link_libraries(${target} PRIVATE ${DCUPRL_TCMALLOC})
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(collect)
add_subdirectory(depth_train)
add_subdirectory(rl_train)
add_subdirectory(evaluate)
add_subdirectory(tools)
if(DCUPRL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DCUPRL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
