// splits.json and folds.json, against a small dataset of 12 images of 4 objects.
#include "fuzz_util.h"
#include "graspvs/common/error.h"
#include "graspvs/data/splits.h"

namespace {
const graspvs::CornellDataset& Dataset() {
  static const graspvs::CornellDataset ds = [] {
    graspvs::CornellDataset d;
    d.root = "fuzz";
    d.object_map_path = "z.txt";
    for (int i = 0; i < 12; ++i) {
      graspvs::CornellImage im;
      im.id = 100 + i;
      im.object_id = i / 3;
      d.images.push_back(im);
    }
    return d;
  }();
  return ds;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = graspvs::fuzz::InputFile(data, size, "split.json");
  try {
    graspvs::ReadSplits(path, Dataset());
  } catch (const graspvs::Error&) {
  }
  try {
    graspvs::ReadFolds(path, Dataset());
  } catch (const graspvs::Error&) {
  }
  return 0;
}
