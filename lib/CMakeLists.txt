# graspvs_core: everything that needs no LibTorch (geometry, data parsing, crops, splits).
# Kept apart so that its users compile in seconds, not in LibTorch's ~20 s per file.
add_library(graspvs_core
  graspvs/common/error.cc
  graspvs/common/rng.cc
  graspvs/geometry/rectangle.cc
  graspvs/data/cornell.cc
  graspvs/data/splits.cc
  graspvs/data/crops.cc
  graspvs/data/summary.cc
  graspvs/eval/overlay.cc
)
target_include_directories(graspvs_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(graspvs_core
  PUBLIC ${OpenCV_LIBS} Eigen3::Eigen
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog)
target_compile_definitions(graspvs_core PUBLIC GRASPVS_VERSION="${PROJECT_VERSION}")
