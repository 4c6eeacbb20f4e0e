// A checkpoint's metadata record (the JSON text in its "meta" entry), and its round trip: what
// parses must write back to a text that parses to the same record.
#include <cstdlib>
#include <string>

#include "graspvs/common/error.h"
#include "graspvs/models/checkpoint_meta.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const graspvs::CheckpointMeta m = graspvs::ParseCheckpointMeta(text, "fuzz.pt");
    const std::string again = graspvs::CheckpointMetaJson(m);
    if (graspvs::CheckpointMetaJson(graspvs::ParseCheckpointMeta(again, "fuzz.pt")) != again) std::abort();
  } catch (const graspvs::Error&) {
  }
  return 0;
}
