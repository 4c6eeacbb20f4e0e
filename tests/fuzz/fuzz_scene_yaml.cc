// scene.yaml: the manifest `vs-dataset make` writes beside a scene's views.
#include "fuzz_util.h"
#include "graspvs/common/error.h"
#include "graspvs/data/vs_dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = graspvs::fuzz::InputFile(data, size, "scene.yaml");
  try {
    graspvs::ReadSceneManifest(path);
  } catch (const graspvs::Error&) {
  }
  return 0;
}
