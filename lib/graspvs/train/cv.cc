#include "graspvs/train/cv.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/error.h"
#include "graspvs/common/files.h"
#include "graspvs/data/cornell.h"
#include "graspvs/data/grasp_batches.h"
#include "graspvs/data/splits.h"
#include "graspvs/data/summary.h"
#include "graspvs/eval/grasp_eval.h"
#include "graspvs/viz/overlay.h"
#include "graspvs/common/stats.h"
#include "graspvs/models/checkpoint_meta.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/config/grasp_config.h"
#include "graspvs/train/cv_layout.h"
#include "graspvs/train/grasp_train.h"
#include "graspvs/train/launch.h"
#include "graspvs/train/run.h"
#include "graspvs/config/vs_config.h"

namespace fs = std::filesystem;

namespace graspvs {

std::string CvOptions::Validate() const {
  if (folds_file.empty() && folds < 2) return "--folds must be >= 2";
  if (split != "ow" && split != "iw") return "--split must be ow or iw";
  return "";
}

namespace {

// Scores fold k's images with the model in model_dirs (their ensemble when several); `training` (train_seconds, steps, ...)
// goes into score.json as it is.
nlohmann::json ScoreFold(const GraspTrainConfig& g, const CornellDataset& ds, const ImageCache& cache,
                         const Folds& folds, int k, const std::vector<std::string>& model_dirs,
                         const std::string& score_path, const nlohmann::json& training);

// Trains fold k (or resumes it) and scores its images; the score is written last, so a fold
// with a score.json is done. With `models_from` (finished cv folders on the same folds), nothing
// is trained: their fold k models are scored, as an ensemble when there are several, under this
// config's predict.* and rule.
nlohmann::json RunFold(const Config& cfg, const GraspTrainConfig& g, const CornellDataset& ds,
                       const ImageCache& cache, const Folds& folds, int k, const std::string& out,
                       const std::vector<std::string>& models_from) {
  const std::string dir = CvFoldDir(out, k), score_path = CvFoldScorePath(out, k);
  if (fs::exists(score_path)) return ReadJsonFile(score_path);
  if (!models_from.empty()) {
    std::vector<std::string> model_dirs;
    double train_seconds = 0;
    int steps = 0;
    for (const std::string& from : models_from) {
      const std::string model_dir = CvFoldDir(from, k);
      if (!fs::exists(CvFoldScorePath(from, k)))
        throw Error(model_dir + ": fold " + std::to_string(k) + " is not finished: resume that cv first");
      const nlohmann::json before = ReadJsonFile(CvFoldScorePath(from, k));
      train_seconds += before["train_seconds"].get<double>();
      steps += before.value("steps", 0);
      if (g.train.select == "last") {  // the fold's last epoch, whatever its run's validation chose
        const std::vector<std::string> members = EnsembleMembers(model_dir);
        for (const std::string& m : members.empty() ? std::vector<std::string>{model_dir} : members)
          model_dirs.push_back(m + "/checkpoints/last.pt");
      } else {
        model_dirs.push_back(model_dir);
      }
    }
    fs::create_directories(dir);
    return ScoreFold(g, ds, cache, folds, k, model_dirs, score_path,
                     {{"train_seconds", train_seconds}, {"resumed", false}, {"steps", steps},
                      {"model", model_dirs.size() == 1 ? nlohmann::json(model_dirs[0]) : nlohmann::json(model_dirs)}});
  }
  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::json trained;
  bool resumed = false;
  if (fs::exists(dir + "/checkpoints/last.pt") || !EnsembleMembers(dir).empty()) {
    spdlog::info("cv: fold {}/{}: resuming {}", k + 1, folds.size(), dir);
    trained = ResumeGrasp(dir, {});
    resumed = true;
  } else {
    std::error_code ec;
    fs::remove_all(dir, ec);  // a fold killed before its first checkpoint starts over
    const std::string splits_path = CvFoldSplitsPath(out, k);
    WriteSplits(FoldSplits(ds, folds, k, g.split.val), splits_path);
    const Config fold_cfg =
        cfg.With({"data.split_file=" + splits_path, "data.split=" + ToString(folds.mode)});
    spdlog::info("cv: fold {}/{}: training on the other folds ({} test images)", k + 1, folds.size(),
                 folds.images[k].size());
    trained = TrainGrasp(fold_cfg, dir);
  }
  const double train_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ScoreFold(g, ds, cache, folds, k, {dir}, score_path,
                   {{"train_seconds", train_seconds}, {"resumed", resumed}, {"steps", trained.value("steps", 0)},
                    {"model", dir}});
}

nlohmann::json ScoreFold(const GraspTrainConfig& g, const CornellDataset& ds, const ImageCache& cache,
                         const Folds& folds, int k, const std::vector<std::string>& model_dirs,
                         const std::string& score_path, const nlohmann::json& training) {
  GraspPredictor predictor = GraspPredictor::FromCheckpoints(model_dirs);
  predictor.SetTestTime(g.predict);  // the cv config's, which a rescore may change
  const std::vector<int> indices = ImageIndices(ds, folds.images[k]);
  const std::vector<ImageScore> scores = ScoreImages(predictor, ds, cache, indices, g.eval.rule);
  nlohmann::json images = nlohmann::json::array();
  int correct = 0;
  for (const ImageScore& s : scores) {
    const CornellImage& im = ds.images[s.image];
    correct += s.match.success;
    images.push_back({{"id", im.id}, {"object", im.object_id}, {"category", im.category},
                      {"success", s.match.success}, {"best_jaccard", s.match.best_jaccard},
                      {"centre_px", s.match.centre_px}, {"angle_deg", s.match.angle_deg},
                      {"rect", {{"x", s.pred.x}, {"y", s.pred.y}, {"w", s.pred.w}, {"h", s.pred.h},
                                {"theta_deg", s.pred.theta * 180.0 / M_PI}}}});
  }
  nlohmann::json score = {{"fold", k},
                          {"images", scores.size()},
                          {"correct", correct},
                          {"accuracy", scores.empty() ? 0.0 : double(correct) / scores.size()},
                          {"test_time_views", g.predict.Views()},
                          {"members", predictor.members()},
                          {"per_image", images}};
  score.update(training);
  WriteJsonFile(score_path, score);
  spdlog::info("cv: fold {}/{}: {}/{} images correct ({:.0f} s of training)", k + 1, folds.size(),
               correct, scores.size(), training["train_seconds"].get<double>());
  return score;
}

nlohmann::json Run(const Config& cfg, const CvOptions& o, const std::string& out, bool resume,
                   const std::vector<std::string>& models_from = {}) {
  const GraspTrainConfig g = ReadGraspConfig(cfg);
  // A device the folds' training cannot use fails before the cv folder is written (rescoring trains nothing).
  if (models_from.empty()) TrainingDevice(cfg, g.train, WorldEnv::FromEnvironment().distributed());
  const CornellDataset ds = LoadCornell(g.data_root);
  const std::string folds_path = out + "/folds.json";
  Folds folds;
  if (resume)
    folds = ReadFolds(folds_path, ds);
  else if (!o.folds_file.empty())
    folds = ReadFolds(o.folds_file, ds);
  else
    folds = MakeFolds(ds, SplitModeFromString(o.split), o.folds, g.seed);
  // An ensemble's members must have tested the same images in each fold.
  for (const std::string& from : models_from)
    if (ReadFolds(from + "/folds.json", ds).images != folds.images)
      throw OptionError(from + "/folds.json: not the folds of " + models_from[0] +
                        " (an ensemble's cv folders must share their folds: train them with --folds-file)");
  // Every fold's split is checked before any training (a carve-out that leaves nothing to train).
  for (int k = 0; k < folds.size(); ++k) FoldSplits(ds, folds, k, g.split.val);
  if (!resume) {
    fs::create_directories(out);
    cfg.Write(out + "/config.yaml");
    std::ofstream(out + "/cv.yaml") << "folds: " << folds.size() << "\nsplit: " << ToString(folds.mode) << "\n";
    WriteFolds(folds, folds_path);
  }
  const ImageCache cache(ds);
  double run_seconds = 0;  // of the folds trained in this process: the ETA's rate
  int run_folds = 0;
  std::vector<nlohmann::json> fold_scores;
  for (int k = 0; k < folds.size(); ++k) {
    const bool done_before = fs::exists(CvFoldScorePath(out, k));
    const auto t0 = std::chrono::steady_clock::now();
    fold_scores.push_back(RunFold(cfg, g, ds, cache, folds, k, out, models_from));
    if (!done_before) {
      run_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ++run_folds;
    }
    const int left = folds.size() - k - 1;
    if (left > 0 && run_folds > 0)
      spdlog::info("cv: {} of {} folds done; about {:.0f} min left", k + 1, folds.size(),
                   run_seconds / run_folds * left / 60.0);
  }

  // Aggregate: per object, per fold, the interval, and the montage of every image.
  int images = 0, correct = 0;
  double train_seconds = 0;
  std::map<int, std::pair<int, int>> per_object;  // object -> (images, correct)
  std::map<int, std::string> category;
  std::map<int, ImageScore> by_index;  // image index -> score, for the montage in id order
  nlohmann::json per_fold = nlohmann::json::array();
  for (const auto& f : fold_scores) {
    images += f["images"].get<int>();
    correct += f["correct"].get<int>();
    train_seconds += f["train_seconds"].get<double>();
    per_fold.push_back({{"fold", f["fold"]}, {"images", f["images"]}, {"correct", f["correct"]},
                        {"accuracy", f["accuracy"]}, {"train_seconds", f["train_seconds"]}});
    for (const auto& im : f["per_image"]) {
      auto& [n, c] = per_object[im["object"].get<int>()];
      ++n;
      c += im["success"].get<bool>();
      category[im["object"].get<int>()] = im["category"].get<std::string>();
      ImageScore s;
      s.image = ds.IndexOf(im["id"].get<int>());
      const auto& r = im["rect"];
      s.pred = {r["x"].get<double>(), r["y"].get<double>(), r["w"].get<double>(), r["h"].get<double>(),
                r["theta_deg"].get<double>() * M_PI / 180.0};
      s.match.success = im["success"].get<bool>();
      s.match.best_jaccard = im["best_jaccard"].get<double>();
      by_index[s.image] = s;
    }
  }
  if (images != static_cast<int>(ds.images.size()))
    throw Error(out + ": the folds scored " + std::to_string(images) + " images of " +
                std::to_string(ds.images.size()));
  const auto [lo, hi] = WilsonInterval(correct, images);
  nlohmann::json objects = nlohmann::json::array();
  std::ofstream csv(out + "/per_object.csv");
  csv << "object,category,images,correct\n";
  for (const auto& [obj, nc] : per_object) {
    objects.push_back({{"object", obj}, {"category", category[obj]}, {"images", nc.first}, {"correct", nc.second}});
    csv << obj << ',' << category[obj] << ',' << nc.first << ',' << nc.second << '\n';
  }
  // Each tile is the network's view (predict's centred window), where a miss can be seen.
  std::vector<cv::Mat> tiles;
  for (const auto& [index, s] : by_index) {
    const InputWindow w = CentredWindow(ds.images[index].width, ds.images[index].height, g.crop);
    tiles.push_back(ImageOverlay(ds, cache, s, &w, 240));
  }
  WriteImage(out + "/montage.png", Montage(tiles, 10));
  const nlohmann::json result = {{"split", ToString(folds.mode)},
                                 {"folds", folds.size()},
                                 {"images", images},
                                 {"correct", correct},
                                 {"accuracy", double(correct) / images},
                                 {"ci95", {lo, hi}},
                                 {"per_object", objects},
                                 {"per_fold", per_fold},
                                 {"train_seconds", train_seconds},
                                 {"test_time_views", g.predict.Views()},
                                 {"out", out}};
  WriteJsonFile(out + "/cv.json", result);
  return result;
}

}  // namespace

nlohmann::json CrossValidate(const Config& cfg, const CvOptions& o, const std::string& out) {
  cfg.Check(o.Validate());
  if (IsVsConfig(cfg)) throw OptionError("cv cross-validates the grasp CNN; model.name is a VS model");
  if (fs::exists(out) && !fs::is_empty(out))
    throw Error(out + " is not empty: resume a cv run there with --resume " + out + " or choose another --out");
  return Run(cfg, o, out, false);
}

nlohmann::json ResumeCrossValidation(const std::string& out) {
  if (!fs::exists(out + "/folds.json") || !fs::exists(out + "/config.yaml"))
    throw Error(out + ": not a cv folder (no folds.json and config.yaml)");
  return Run(Config::Load(out + "/config.yaml"), CvOptions{}, out, true);
}

nlohmann::json RescoreCrossValidation(const std::vector<std::string>& from, const std::vector<std::string>& overrides,
                                      const std::string& out) {
  if (from.empty()) throw OptionError("--rescore needs a finished cv folder");
  for (const std::string& f : from)
    if (!fs::exists(f + "/folds.json") || !fs::exists(f + "/config.yaml"))
      throw Error(f + ": not a cv folder (no folds.json and config.yaml)");
  for (const std::string& o : overrides) {
    const std::string key = o.substr(0, o.find('='));
    if (key.rfind("predict.", 0) != 0 && key != "eval.max_angle_deg" && key != "eval.min_jaccard" &&
        key != "train.select")
      throw OptionError("--set " + o + ": a rescore changes only how the trained models are scored "
                        "(predict.*, eval.max_angle_deg, eval.min_jaccard, train.select); train again for " + key);
  }
  if (fs::exists(out) && !fs::is_empty(out))
    throw Error(out + " is not empty: choose another --out");
  const Config cfg = Config::Load(from[0] + "/config.yaml", overrides);
  CvOptions o;
  o.folds_file = from[0] + "/folds.json";
  return Run(cfg, o, out, false, from);
}

}  // namespace graspvs
