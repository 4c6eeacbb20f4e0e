# The layering check (cmake/check_layers.cmake): a build whose includes point up the order fails
# before anything compiles.
add_custom_target(check_layers
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  COMMENT "Checking that includes follow the layer order"
  VERBATIM)

# graspvs_core: everything that needs no LibTorch (geometry, data, configs, pictures).
# Kept apart so that its users compile in seconds, not in LibTorch's ~20 s per file.
add_library(graspvs_core
  graspvs/common/error.cc
  graspvs/common/rng.cc
  graspvs/common/files.cc
  graspvs/common/yaml_keys.cc
  graspvs/geometry/rectangle.cc
  graspvs/geometry/pose.cc
  graspvs/geometry/camera.cc
  graspvs/data/cornell.cc
  graspvs/data/splits.cc
  graspvs/data/crops.cc
  graspvs/data/summary.cc
  graspvs/data/grasp_batches.cc
  graspvs/data/augment.cc
  graspvs/data/image_io.cc
  graspvs/data/vs_scene.cc
  graspvs/data/vs_dataset.cc
  graspvs/data/vs_make.cc
  graspvs/data/vs_batches.cc
  graspvs/models/options.cc
  graspvs/models/checkpoint_meta.cc
  graspvs/data/grasp_codec.cc
  graspvs/config/config.cc
  graspvs/config/defaults.cc
  graspvs/config/train_options.cc
  graspvs/config/grasp_config.cc
  graspvs/config/vs_config.cc
  graspvs/viz/overlay.cc
  graspvs/viz/plot.cc
  graspvs/eval/stats.cc
  graspvs/sim/servo.cc
  graspvs/sim/servo_report.cc
  graspvs/sim/sim_config.cc
  graspvs/sim/grasp_bench.cc
  graspvs/sim/onpolicy.cc
  graspvs/serve/window.cc
  graspvs/serve/stream.cc
)
target_include_directories(graspvs_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(graspvs_core
  PUBLIC ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json yaml-cpp Threads::Threads
  PRIVATE spdlog::spdlog)
target_compile_definitions(graspvs_core PUBLIC GRASPVS_VERSION="${PROJECT_VERSION}")
add_dependencies(graspvs_core check_layers)

if(GRASPVS_FUZZ)
  return()  # the fuzz build: the torch-free library alone
endif()

# graspvs_torch: what links LibTorch (models, optimiser, trainer, evaluation, inference).
add_library(graspvs_torch
  graspvs/models/trunk.cc
  graspvs/models/grasp_net.cc
  graspvs/models/vs_nets.cc
  graspvs/models/correlation.cc
  graspvs/models/checkpoint.cc
  graspvs/models/tensor_io.cc
  graspvs/optim/nadam.cc
  graspvs/train/trainer.cc
  graspvs/train/checkpoint.cc
  graspvs/train/hooks.cc
  graspvs/train/run.cc
  graspvs/train/grasp_train.cc
  graspvs/train/vs_loss.cc
  graspvs/train/grasp_loss.cc
  graspvs/train/vs_train.cc
  graspvs/train/cv.cc
  graspvs/eval/grasp_eval.cc
  graspvs/eval/vs_eval.cc
  graspvs/serve/grasp_predictor.cc
  graspvs/serve/grasp_engine.cc
  graspvs/serve/conv_chain.cc
  graspvs/serve/vs_engine.cc
  graspvs/serve/vs_predictor.cc
  graspvs/serve/vs_predictor_checkpoint.cc
  graspvs/serve/runtime.cc
)
target_link_libraries(graspvs_torch PUBLIC graspvs_core ${TORCH_LIBRARIES} PRIVATE spdlog::spdlog ZLIB::ZLIB)
# The fast paths' oneDNN binding (CMakeLists.txt found oneDNN), or its stand-in without oneDNN.
# Only serve/onednn.cc includes oneDNN's headers; the link carries over to what links graspvs_torch.
if(GRASPVS_WITH_ONEDNN)
  target_sources(graspvs_torch PRIVATE graspvs/serve/onednn.cc)
  target_link_libraries(graspvs_torch PRIVATE DNNL::dnnl)
else()
  target_sources(graspvs_torch PRIVATE graspvs/serve/onednn_none.cc)
endif()
target_compile_options(graspvs_torch PRIVATE ${TORCH_CXX_FLAGS})
target_sources(graspvs_torch PRIVATE graspvs/serve/http_service.cc)
target_link_libraries(graspvs_torch PRIVATE PkgConfig::HTTPLIB)
