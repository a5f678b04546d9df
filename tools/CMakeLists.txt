# Dataset and world tools (thin CLIs over the libraries); benchmarks in bench/.
function(dcuprl_tool name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE dcuprl_world opencv_core opencv_imgproc opencv_imgcodecs)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endfunction()

dcuprl_tool(make_world_assets)
dcuprl_tool(world_check)
dcuprl_tool(dataset_inspect)
dcuprl_tool(dataset_export)
dcuprl_tool(dataset_merge)

add_executable(registry registry.cc)  # needs the core library only
target_link_libraries(registry PRIVATE dcuprl_core)
set_target_properties(registry PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(DCUPRL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
