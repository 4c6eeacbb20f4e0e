// Each subcommand lives in its own file and registers itself on the root CLI11 app.
// Subcommands stay thin: parse flags, call lib/, print (one JSON object with --json).
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace graspvs::app {

void RegisterInfo(CLI::App& root);
void RegisterScore(CLI::App& root);
void RegisterDataset(CLI::App& root);
void RegisterTrain(CLI::App& root);
void RegisterEval(CLI::App& root);
void RegisterPredict(CLI::App& root);
void RegisterBench(CLI::App& root);
void RegisterVsLabel(CLI::App& root);
void RegisterVsDataset(CLI::App& root);
void RegisterServo(CLI::App& root);
void RegisterGraspBench(CLI::App& root);
void RegisterCv(CLI::App& root);
void RegisterServe(CLI::App& root);
void RegisterServoStream(CLI::App& root);
void RegisterExport(CLI::App& root);

// Prints exactly one JSON object on stdout (the CLI contract) followed by a newline.
void PrintJson(const nlohmann::json& j);

}  // namespace graspvs::app
