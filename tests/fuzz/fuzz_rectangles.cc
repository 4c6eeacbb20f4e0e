// Cornell rectangle files (pcd*cpos.txt, score's --gt / --pred), then the metric on what parsed.
#include <cmath>
#include <cstdlib>

#include "fuzz_util.h"
#include "graspvs/common/error.h"
#include "graspvs/data/cornell.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = graspvs::fuzz::InputFile(data, size, "cpos.txt");
  for (bool allow_nan : {true, false}) {
    try {
      const graspvs::RectangleFile f = graspvs::ReadRectangles(path, allow_nan);
      for (const auto& r : f.rects) {
        const graspvs::GraspMatch m = graspvs::MatchGrasp(r, f.rects);
        // Within the coordinate bound the metric is defined: a rectangle against itself and others.
        if (!std::isfinite(m.best_jaccard) || m.best_jaccard < 0 || m.best_jaccard > 1 + 1e-9) std::abort();
      }
    } catch (const graspvs::Error&) {
    }
  }
  return 0;
}
