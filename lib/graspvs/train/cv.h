// Cross-validation of the grasp recipe: the honest whole-image number on objects (or images) a
// model never saw. K folds of the Cornell folder's objects (z.txt) or images; for each fold a
// model trains on the others (the config's validation carve-out taken from them) and every image
// of the fold is scored whole, through predict's window rule, by the Cornell rule. Every image is
// scored exactly once, by a model that never saw its object (OW) or itself (IW).
// Torch-free header.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graspvs/config/config.h"

namespace graspvs {

struct CvOptions {
  int folds = 5;
  std::string split = "ow";  // ow: folds of objects | iw: folds of images
  std::string folds_file;    // reuse a folds.json (then folds and split come from it)

  std::string Validate() const;
};

// Folder: config.yaml (resolved, as a run's), cv.yaml (the cv options), folds.json,
// fold_<k>/ (a run folder per fold, plus score.json once the fold is scored), cv.json,
// per_object.csv, montage.png (every image's predict window: labels blue, prediction red). A folder that already
// holds a cv run is refused (resume it).
nlohmann::json CrossValidate(const Config& cfg, const CvOptions& options, const std::string& out_dir);
// Continues a killed cv: scored folds are kept, a fold with a checkpoint resumes from it, the
// rest train from scratch. The result is the one an uninterrupted run gives.
nlohmann::json ResumeCrossValidation(const std::string& out_dir);
// Scores the fold models of the finished cv in `from_dirs` again, into a new cv folder `out_dir`,
// under `overrides` of the keys that change only how a trained model is scored (predict.*, the
// test-time views, and eval.max_angle_deg / eval.min_jaccard); nothing is trained. Same folds,
// same models: the difference is the setting's alone. Several folders (cv runs on the same folds,
// say of other seeds) score each fold as the ensemble of their fold models
// (GraspPredictor::FromCheckpoints); the config is the first folder's.
nlohmann::json RescoreCrossValidation(const std::vector<std::string>& from_dirs,
                                      const std::vector<std::string>& overrides, const std::string& out_dir);

}  // namespace graspvs
