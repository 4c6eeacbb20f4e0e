add_executable(graspvs
  graspvs/main.cc
  graspvs/cmd_info.cc
  graspvs/cmd_score.cc
  graspvs/cmd_dataset.cc
  graspvs/cmd_train.cc
  graspvs/cmd_eval.cc
  graspvs/cmd_predict.cc
  graspvs/cmd_bench.cc
  graspvs/cmd_vs_label.cc
  graspvs/cmd_vs_dataset.cc
  graspvs/cmd_servo.cc
  graspvs/cmd_grasp_bench.cc
  graspvs/cmd_cv.cc
  graspvs/cmd_serve.cc
  graspvs/cmd_servo_stream.cc
  graspvs/cmd_export.cc
  graspvs/controller.cc
)
target_link_libraries(graspvs PRIVATE graspvs_torch graspvs_core CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
# The binary sits at build/graspvs so that README commands stay short.
set_target_properties(graspvs PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
install(TARGETS graspvs RUNTIME DESTINATION bin)  # with the library (lib/CMakeLists.txt)

# The load-test client of scripts/bench/serve.sh (no LibTorch).
add_executable(serve_load serve_load/main.cc)
target_link_libraries(serve_load PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)
set_target_properties(serve_load PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The ROS 1 node (docs/ros.md): built when GRASPVS_ROS (AUTO, ON, OFF) asks and Debian's ROS 1
# packages are there.
add_subdirectory(graspvs_ros)
