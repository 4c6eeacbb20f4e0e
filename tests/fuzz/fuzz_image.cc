// The image entry point: the header check and the pixel bound before OpenCV decodes anything.
#include <cstdint>
#include <cstdlib>

#include "fuzz_util.h"
#include "graspvs/common/error.h"
#include "graspvs/data/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool once = [] {
    graspvs::SetMaxImagePixels(1 << 16);  // 256 x 256: what the fuzzer's memory can afford
    return true;
  }();
  (void)once;
  int w = 0, h = 0;
  graspvs::ImageHeaderSize(std::string(reinterpret_cast<const char*>(data), size), &w, &h);
  const std::string path = graspvs::fuzz::InputFile(data, size, "image.png");
  try {
    const cv::Mat img = graspvs::ReadImage(path);
    if (static_cast<int64_t>(img.cols) * img.rows > graspvs::MaxImagePixels()) std::abort();
  } catch (const graspvs::Error&) {
  }
  return 0;
}
