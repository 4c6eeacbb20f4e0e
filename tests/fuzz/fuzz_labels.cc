// A VS scene's Labels.txt (view number and camera pose per line).
#include <cmath>
#include <cstdlib>

#include "fuzz_util.h"
#include "graspvs/common/error.h"
#include "graspvs/data/vs_dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = graspvs::fuzz::InputFile(data, size, "Labels.txt");
  try {
    for (const graspvs::VsView& v : graspvs::ReadVsLabels(path))
      if (!graspvs::PoseRangeError(v.pose).empty()) std::abort();  // the reader lets none past
  } catch (const graspvs::Error&) {
  }
  return 0;
}
