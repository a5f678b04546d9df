add_library(dcuprl_world
  asset_loader.cc camera.cc collector.cc collision.cc env.cc fcl_bvh.cc mesh_distance.cc mesh_primitives.cc observation.cc obj_writer.cc procedural_world.cc
  random_flight.cc renderer.cc texture.cc texture_synth.cc vector_env.cc vehicle.cc world.cc world_spec.cc)
target_link_libraries(dcuprl_world PUBLIC dcuprl_core Eigen3::Eigen
  PRIVATE fcl assimp::assimp embree opencv_core opencv_imgproc opencv_imgcodecs)

add_executable(collect main_collect.cc)
target_link_libraries(collect PRIVATE dcuprl_world opencv_core)
set_target_properties(collect PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
