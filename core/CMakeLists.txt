add_library(dcuprl_core
  atomic_file.cc blocks.cc build_info.cc machine_info.cc cli.cc config.cc disk_space.cc fault_injection.cc file_system_kind.cc h5.cc motion.cc
  phase_clock.cc progress.cc registry.cc registry_fold.cc registry_records.cc rng.cc sequences_io.cc
  sha256.cc signals.cc step_csv.cc tensorboard_events.cc threads.cc)
target_include_directories(dcuprl_core PUBLIC ${CMAKE_SOURCE_DIR} ${HDF5_INCLUDE_DIRS}
  PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(dcuprl_core PRIVATE DCUPRL_SOURCE_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")
add_dependencies(dcuprl_core dcuprl_git_rev)
target_link_libraries(dcuprl_core PUBLIC yaml-cpp nlohmann_json::nlohmann_json CLI11::CLI11 spdlog::spdlog
  SQLite::SQLite3 ${HDF5_C_LIBRARIES} Threads::Threads PRIVATE protobuf::libprotobuf)
# TensorBoard's Event and Summary messages (the fields the project writes), compiled by Debian's protoc.
protobuf_generate(TARGET dcuprl_core LANGUAGE cpp PROTOS tensorboard_event.proto PROTOC_OUT_DIR ${CMAKE_BINARY_DIR}/generated)
