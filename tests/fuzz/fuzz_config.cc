// Config YAML and --set overrides, through every typed reader. The input's first line is a
// --set override (key=value), the rest the YAML file.
#include <string>

#include "graspvs/common/error.h"
#include "graspvs/config/config.h"
#include "graspvs/config/grasp_config.h"
#include "graspvs/config/vs_config.h"
#include "graspvs/sim/grasp_bench.h"
#include "graspvs/sim/sim_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const size_t nl = text.find('\n');
  const std::string set = text.substr(0, nl), yaml = nl == std::string::npos ? "" : text.substr(nl + 1);
  using namespace graspvs;
  try {
    Config c = Config::FromYaml(yaml, "fuzz.yaml");
    if (!set.empty()) c = c.With({set});
    c.Dump();
    try { ReadGraspConfig(c); } catch (const Error&) {}
    try { ReadVsTrainConfig(c); } catch (const Error&) {}
    try { ReadVsMakeOptions(c); } catch (const Error&) {}
    try { ReadSimConfig(c); } catch (const Error&) {}
    try { ReadGraspBenchOptions(c); } catch (const Error&) {}
  } catch (const Error&) {
  }
  return 0;
}
