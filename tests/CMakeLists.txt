find_package(GTest REQUIRED)
find_package(Boost REQUIRED)  # Boost.Geometry: the independent polygon reference for Jaccard
include(GoogleTest)

# Two binaries: what needs no LibTorch (fast to build) and what does; tests/ mirrors lib/graspvs/.
# The graspvs binary the LibTorch-free suite's CLI tests run: this build's, or another build's
# (scripts/sanitize.sh passes the Release one, so that the sanitized suite does not build the
# LibTorch half instrumented: its CLI tests then check the Release binary's behaviour).
set(GRASPVS_TEST_BINARY "" CACHE FILEPATH "graspvs binary for graspvs_core_tests (empty: this build's)")

add_executable(graspvs_core_tests
  test_util.cc
  common/files_test.cc
  common/partial_folder_test.cc
  common/progress_test.cc
  common/stats_test.cc
  geometry/rectangle_test.cc
  geometry/pose_test.cc
  geometry/camera_test.cc
  data/cornell_test.cc
  data/splits_test.cc
  data/crops_test.cc
  data/procedural_test.cc
  data/vs_scene_test.cc
  data/vs_dataset_test.cc
  data/vs_batches_test.cc
  data/vs_make_test.cc
  sim/servo_test.cc
  sim/onpolicy_test.cc
  apps/cli_test.cc
  apps/serve_test.cc
  apps/export_cli_test.cc
  config/config_test.cc
  config/defaults_test.cc
  data/grasp_codec_test.cc
  data/augment_test.cc
  data/image_io_test.cc
  data/png_decode_test.cc
  data/resize_area_test.cc
  data/grasp_batches_test.cc
  data/shard_test.cc
  train/data_parallel_test.cc
  train/cv_compare_test.cc
  serve/window_test.cc
  models/checkpoint_meta_test.cc
  serve/stream_test.cc
)
target_include_directories(graspvs_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(graspvs_core_tests PRIVATE graspvs_core GTest::gtest_main Boost::headers PkgConfig::HTTPLIB
  ZLIB::ZLIB spdlog::spdlog)  # zlib: data/png_decode_test.cc writes PNGs by hand; spdlog: the library's logger
target_compile_definitions(graspvs_core_tests PRIVATE
  GRASPVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRASPVS_PYTHON="/usr/bin/python3"  # Debian's, with python3-torch: the Python twin's CLI test
  GRASPVS_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/datasets/cornell-sample"
  GRASPVS_BINARY="$<IF:$<BOOL:${GRASPVS_TEST_BINARY}>,${GRASPVS_TEST_BINARY},$<TARGET_FILE:graspvs>>")
if(GRASPVS_TEST_BINARY)
  if(NOT EXISTS "${GRASPVS_TEST_BINARY}")
    message(FATAL_ERROR "GRASPVS_TEST_BINARY: no file at ${GRASPVS_TEST_BINARY}")
  endif()
else()
  add_dependencies(graspvs_core_tests graspvs)
endif()
gtest_discover_tests(graspvs_core_tests DISCOVERY_TIMEOUT 60)

add_executable(graspvs_torch_tests
  test_util.cc
  models/grasp_net_test.cc
  models/vs_nets_test.cc
  models/correlation_test.cc
  models/batch_scope_test.cc
  models/precision_test.cc
  optim/nadam_test.cc
  train/resume_test.cc
  train/vs_train_test.cc
  train/cv_test.cc
  train/ensemble_test.cc
  train/grasp_loss_test.cc
  train/hypotheses_test.cc
  eval/grasp_eval_test.cc
  train/hooks_test.cc
  serve/grasp_engine_test.cc
  serve/vs_predictor_test.cc
  serve/export_test.cc
)
target_include_directories(graspvs_torch_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# OpenCV's DNN module runs the ONNX exports in serve/export_test.cc (libopencv-dev brings it).
find_package(OpenCV REQUIRED COMPONENTS dnn)
target_link_libraries(graspvs_torch_tests PRIVATE graspvs_torch GTest::gtest_main opencv_dnn)
target_compile_definitions(graspvs_torch_tests PRIVATE
  GRASPVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRASPVS_PYTHON="/usr/bin/python3"  # Debian's, which has python3-torch
  GRASPVS_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/datasets/cornell-sample"
  GRASPVS_BINARY="$<TARGET_FILE:graspvs>"
  # What the serve tests expect of the fast paths: oneDNN primitives, not a silent fallback.
  GRASPVS_WITH_ONEDNN=$<BOOL:${GRASPVS_WITH_ONEDNN}>)
add_dependencies(graspvs_torch_tests graspvs)
# Its own LibTorch precompiled header (lib/CMakeLists.txt says why): one of the library's would be
# refused by GCC wherever the two targets' definitions differ.
target_precompile_headers(graspvs_torch_tests PRIVATE <torch/torch.h>)
gtest_discover_tests(graspvs_torch_tests DISCOVERY_TIMEOUT 120)

# graspvs as an installed library: `cmake --install` of this build into a temporary prefix,
# examples/predict configured and built against that prefix alone, its rectangle checked against
# `graspvs predict --json` (tests/package/install_and_consume.sh; compiles one file, trains 1 step).
add_test(NAME Package.InstallAndConsume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/install_and_consume.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_COMMAND})
set_tests_properties(Package.InstallAndConsume PROPERTIES TIMEOUT 300 LABELS package)

# The Python twin (python/graspvs: the networks, predict's pre/post-processing, the weights file's
# reader): python/tests/test_twin.py, its end-to-end tests (export, then the twin against `graspvs
# predict` and `graspvs servo-stream`) on the checkpoints of the fixture make_checkpoints.sh, and
# required to run (GRASPVS_REQUIRE_E2E=1: a missing piece fails, it is never skipped).
set(_graspvs_twin_runs ${CMAKE_CURRENT_BINARY_DIR}/python_twin_runs)
add_test(NAME Python.TwinCheckpoints
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/make_checkpoints.sh $<TARGET_FILE:graspvs>
          ${PROJECT_SOURCE_DIR}/datasets/cornell-sample ${_graspvs_twin_runs})
set_tests_properties(Python.TwinCheckpoints PROPERTIES FIXTURES_SETUP python_twin TIMEOUT 300 LABELS python)
add_test(NAME Python.Twin
  COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/python/tests -p "test_*.py")
set_tests_properties(Python.Twin PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python;GRASPVS_BINARY=$<TARGET_FILE:graspvs>;GRASPVS_REQUIRE_E2E=1;GRASPVS_TEST_CHECKPOINT=${_graspvs_twin_runs}/grasp;GRASPVS_TEST_HYPOTHESES_CHECKPOINT=${_graspvs_twin_runs}/grasp_h3;GRASPVS_TEST_VS_CHECKPOINT=${_graspvs_twin_runs}/vs"
  FIXTURES_REQUIRED python_twin TIMEOUT 600 LABELS python)

# The analysis scripts under scripts/ that have tests of their own (tests/scripts/test_*.py); a
# grasp run for them from the python_twin fixture.
add_test(NAME Scripts.Python
  COMMAND /usr/bin/python3 -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/scripts -p "test_*.py")
set_tests_properties(Scripts.Python PROPERTIES
  ENVIRONMENT "GRASPVS_BINARY=$<TARGET_FILE:graspvs>;GRASPVS_TEST_CHECKPOINT=${_graspvs_twin_runs}/grasp;GRASPVS_SAMPLE_DIR=${PROJECT_SOURCE_DIR}/datasets/cornell-sample"
  FIXTURES_REQUIRED python_twin TIMEOUT 300 LABELS python)

# The ROS 1 node (apps/graspvs_ros, docs/ros.md), registered when it is built (GRASPVS_ROS): a real
# roscore on a free port, the node through its launch file on the python_twin fixture's checkpoints,
# Cornell photos published as sensor_msgs/Image and every result checked against `graspvs predict`
# and `servo-stream` (x the gains), bad parameters and frames, then the end-to-end rate at 60 Hz for
# 10 s (printed; docs/ros.md). Serial, so that the rate is the node's and not the suite's.
if(TARGET graspvs_ros)
  add_test(NAME Ros.NodeMatchesPredict
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ros/node_test.py
            --graspvs $<TARGET_FILE:graspvs> --node $<TARGET_FILE:graspvs_ros> --source ${PROJECT_SOURCE_DIR}
            --sample ${PROJECT_SOURCE_DIR}/datasets/cornell-sample
            --grasp ${_graspvs_twin_runs}/grasp --vs ${_graspvs_twin_runs}/vs)
  set_tests_properties(Ros.NodeMatchesPredict PROPERTIES
    FIXTURES_REQUIRED python_twin RUN_SERIAL TRUE TIMEOUT 300 LABELS ros)
endif()
