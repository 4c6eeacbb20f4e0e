#include <iostream>

#include "commands.h"
#include "graspvs/models/catalog.h"

namespace graspvs::app {

void RegisterInfo(CLI::App& root) {
  auto* cmd = root.add_subcommand("info", "version and trainable parameter counts of the models");
  static bool json = false;
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([] {
    // Models register here once they exist (a model not built yet is simply absent).
    nlohmann::json models = nlohmann::json::object();
    for (const auto& [name, n] : TrainableParameterCounts()) models[name] = n;
    if (json) {
      PrintJson({{"version", GRASPVS_VERSION}, {"models", models}});
      return;
    }
    std::cout << "graspvs " << GRASPVS_VERSION << "\n";
    if (models.empty()) std::cout << "models: none built yet\n";
    for (const auto& [name, n] : TrainableParameterCounts()) {
      std::cout << "  " << name << ": " << n << " trainable parameters";
      if (const int64_t paper = PaperParameterCount(name); paper > 0)
        std::cout << " (paper: " << paper << ", see docs/models.md)";
      std::cout << "\n";
    }
  });
}

}  // namespace graspvs::app
