#include <iostream>

#include "commands.h"

namespace graspvs::app {

void RegisterInfo(CLI::App& root) {
  auto* cmd = root.add_subcommand("info", "version and trainable parameter counts of the models");
  static bool json = false;
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([] {
    // Models register here once they exist (a model not built yet is simply absent).
    nlohmann::json models = nlohmann::json::object();
    if (json) {
      PrintJson({{"version", GRASPVS_VERSION}, {"models", models}});
      return;
    }
    std::cout << "graspvs " << GRASPVS_VERSION << "\n";
    if (models.empty()) std::cout << "models: none built yet\n";
    for (auto& [name, n] : models.items()) std::cout << "  " << name << ": " << n << " parameters\n";
  });
}

}  // namespace graspvs::app
