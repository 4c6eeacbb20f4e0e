// graspvs: one binary, many subcommands (contract in ../shared/DESIGN.md).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <thread>

#include "commands.h"
#include "graspvs/common/error.h"
#include "graspvs/data/image_io.h"
#include "graspvs/serve/runtime.h"

namespace graspvs::app {
void PrintJson(const nlohmann::json& j) { std::cout << j.dump() << std::endl; }

namespace {
// "info, score, ...": the subcommands, in the order --help lists them.
std::string SubcommandNames(CLI::App& app) {
  std::string names;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App* s) { return !s->get_name().empty(); }))
    names += (names.empty() ? "" : ", ") + sub->get_name();
  return names;
}
}  // namespace
}  // namespace graspvs::app

int main(int argc, char** argv) {
  graspvs::KeepFreedMemory();  // before the first large allocation
  // Logs go to stderr so that stdout carries only the command's result.
  spdlog::set_default_logger(spdlog::stderr_color_mt("graspvs"));
  spdlog::set_pattern("[%H:%M:%S] %^%l%$: %v");

  CLI::App app{"graspvs: real-time grasp detection and learned visual servoing on CPU"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "graspvs " GRASPVS_VERSION);
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  app.add_option("--threads", threads, "LibTorch threads, set once at start-up (at least 1)");
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "warnings and errors only on stderr");
  int64_t max_pixels = graspvs::MaxImagePixels();
  app.add_option("--max-image-pixels", max_pixels, "largest image decoded (width x height), checked before decoding")
      ->capture_default_str();
  app.parse_complete_callback([&] {
    if (threads < 1) throw graspvs::OptionError("--threads must be at least 1, got " + std::to_string(threads));
    graspvs::SetMaxImagePixels(max_pixels);
    // Thread counts are set once, here, before any work starts.
    graspvs::InitThreads(threads);
    spdlog::set_level(quiet ? spdlog::level::warn : spdlog::level::info);
  });

  graspvs::app::RegisterInfo(app);
  graspvs::app::RegisterScore(app);
  graspvs::app::RegisterDataset(app);
  graspvs::app::RegisterTrain(app);
  graspvs::app::RegisterEval(app);
  graspvs::app::RegisterPredict(app);
  graspvs::app::RegisterBench(app);
  graspvs::app::RegisterVsLabel(app);
  graspvs::app::RegisterVsDataset(app);
  graspvs::app::RegisterServo(app);
  graspvs::app::RegisterGraspBench(app);
  graspvs::app::RegisterCv(app);
  graspvs::app::RegisterServe(app);
  graspvs::app::RegisterServoStream(app);
  graspvs::app::RegisterExport(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // No subcommand, or one that is not there: say which, and name those there are.
    if (e.get_exit_code() != 0 && app.get_subcommands().empty()) {
      const std::vector<std::string> rest = app.remaining();  // what parsing left unused
      if (!rest.empty() && (rest[0].empty() || rest[0][0] != '-')) {
        std::cerr << "graspvs: error: unknown subcommand '" << rest[0] << "'; the subcommands are: "
                  << graspvs::app::SubcommandNames(app) << std::endl;
        return 2;
      }
      if (rest.empty() && dynamic_cast<const CLI::RequiredError*>(&e)) {
        std::cerr << "graspvs: error: give a subcommand: " << graspvs::app::SubcommandNames(app)
                  << " (graspvs --help for more)" << std::endl;
        return 2;
      }
    }
    // CLI11 prints the message (or the help, or the version: exit 0); every command line that
    // does not parse exits 2, as an unknown subcommand does (docs/reliability.md).
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const graspvs::Error& e) {
    std::cerr << "graspvs: error: " << e.what() << std::endl;
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // A folder that cannot be created, a disk that is full: the user's to fix, not a bug.
    std::cerr << "graspvs: error: " << e.code().message() << ": " << e.path1().string()
              << (e.path2().empty() ? "" : " -> " + e.path2().string()) << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "graspvs: internal error: " << e.what() << std::endl;
    return 3;
  }
  return 0;
}
