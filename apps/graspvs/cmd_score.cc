#include <cstdio>
#include <iostream>

#include "commands.h"
#include "graspvs/common/error.h"
#include "graspvs/data/cornell.h"
#include "graspvs/geometry/rectangle.h"

namespace graspvs::app {

void RegisterScore(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "score", "score predicted rectangles against labelled ones (Cornell rule: angle < 30 deg "
               "and Jaccard > 0.25 against at least one label)");
  static std::string gt_path, pred_path;
  static bool json = false;
  cmd->add_option("--gt", gt_path, "labelled rectangles, CGD format (4 lines 'x y' each)")
      ->required();
  cmd->add_option("--pred", pred_path, "predicted rectangles, same format")->required();
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([] {
    const RectangleFile gt = ReadRectangles(gt_path, /*allow_nan=*/true);
    const RectangleFile pred = ReadRectangles(pred_path, /*allow_nan=*/false);
    if (gt.rects.empty()) throw ParseError(gt_path, 0, "no usable labelled rectangle");
    if (pred.rects.empty()) throw ParseError(pred_path, 0, "no predicted rectangle");

    nlohmann::json preds = nlohmann::json::array();
    int successes = 0;
    for (const auto& p : pred.rects) {
      const GraspMatch m = MatchGrasp(p, gt.rects);
      successes += m.success;
      preds.push_back({{"best_jaccard", m.best_jaccard}, {"success", m.success}});
    }
    const double rate = static_cast<double>(successes) / pred.rects.size();
    if (json) {
      PrintJson({{"predictions", preds}, {"success_rate", rate}});
      return;
    }
    std::printf("%4s  %12s  %s\n", "#", "best_jaccard", "success");
    for (size_t i = 0; i < preds.size(); ++i)
      std::printf("%4zu  %12.4f  %s\n", i + 1, preds[i]["best_jaccard"].get<double>(),
                  preds[i]["success"].get<bool>() ? "yes" : "no");
    std::printf("success rate: %.4f (%d / %zu)\n", rate, successes, pred.rects.size());
  });
}

}  // namespace graspvs::app
