// graspvs as a library: load a checkpoint and predict a grasp on one image.
//   predict_example CHECKPOINT_OR_RUN IMAGE [THREADS]  -> the rectangle as `graspvs predict --json`'s "rect"
#include <algorithm>
#include <exception>
#include <iostream>
#include <string>
#include <thread>

#include "graspvs/common/error.h"
#include "graspvs/data/image_io.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/serve/runtime.h"

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::cerr << "usage: " << argv[0] << " CHECKPOINT_OR_RUN IMAGE [THREADS]\n";
    return 2;
  }
  try {
    // As `graspvs --threads N` does, once, before any work (default: one per hardware thread).
    graspvs::InitThreads(argc == 4 ? std::stoi(argv[3]) : std::max(1, int(std::thread::hardware_concurrency())));
    graspvs::GraspPredictor predictor = graspvs::GraspPredictor::FromCheckpoint(argv[1]);
    const cv::Mat image = graspvs::ReadImage(argv[2]);         // 8-bit BGR, any size
    const graspvs::GraspRect rect = predictor.Predict(image);  // in the image's pixels
    std::cout << graspvs::GraspRectJson(rect).dump() << std::endl;
  } catch (const graspvs::Error& e) {  // a missing file, a bad checkpoint, an unreadable image
    std::cerr << "predict_example: error: " << e.what() << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "predict_example: internal error: " << e.what() << std::endl;
    return 3;
  }
  return 0;
}
