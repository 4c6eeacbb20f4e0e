// On-policy data for a learned controller (DAgger): run it in the simulator over the training
// scenes from the experiments' start distribution, keep the views it visits, and write each
// episode as a scene folder of the VS dataset whose labels are the exact velocity to its desired
// pose (the dataset's label function, from the poses in Labels.txt). Training on these states,
// the ones the controller itself reaches, is what a fixed set of pairs around a reference does
// not teach. No LibTorch: the controller is a function.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "graspvs/config/config.h"
#include "graspvs/data/vs_dataset.h"
#include "graspvs/sim/servo.h"
#include "graspvs/sim/sim_config.h"

namespace graspvs {

struct OnPolicyOptions {
  int episodes = 192;
  int max_iterations = 300;     // per episode: 10 s at 30 Hz
  int keep_every = 3;           // keep every k-th visited view (neighbours are near copies)
  int desired_views = 4;        // renders of the desired pose (the Low set; among them the label is 0)
  Pose6 desired_sd{0.02, 0.02, 0.02, 1.5, 1.5, 1.5};  // desired = the scene's reference + N(0, sd)
  Pose6 start_sd{0.06, 0.06, 0.04, 3, 3, 3};  // start = desired + N(0, sd) per axis, m and deg
  double min_visible = 0.6;     // a visited view is kept when it shows this much of the object
  std::string Validate() const;  // "" or "onpolicy.<key> ..."
};
OnPolicyOptions ReadOnPolicyOptions(const Config& c);

// The scene of episode e of `episodes` over `scenes` scenes: e mod scenes when the episodes are
// as many as the scenes or more, else spread evenly, floor(e * scenes / episodes) (a dataset of
// many copies per photo lists each photo's copies together: every photo gets its episodes).
size_t EpisodeScene(int e, int episodes, size_t scenes);

// Episodes over the scenes of `base` (each with a manifest), episode e on EpisodeScene's; the
// controller runs under sim.robot and sim.servo (its stop rule ends an episode early), frames with
// sim.photo's variation. Writes out_dir/<name>_e<k>/ (texture.png, Labels.txt, scene.yaml: the
// desired renders are the Low set, the visited views the High set) through out_dir.partial,
// renamed at the end; an existing non-empty out_dir is refused. Deterministic in (sim.seed, the
// controller). Returns {"episodes", "views", "pairs", "converged", "lost", "median_final_mm",
// "median_final_deg", "seconds"} (also summary.json).
nlohmann::json CollectOnPolicy(const VsDataset& base, const OnPolicyOptions& o, const SimConfig& sim,
                               const VsController& controller, const std::string& out_dir,
                               const std::function<void(int, int)>& progress = {});

// About what the episodes write: each its scene's texture and as many views as it may keep
// (desired_views + ceil(max_iterations / keep_every)) at the mean size of the base dataset's views
// (the same cameras and PNG level). An episode that stops early writes less.
std::uintmax_t OnPolicyBytes(const VsDataset& base, const OnPolicyOptions& o);

// The same episodes run in parts, by several processes (`vs-dataset onpolicy --nproc N`, as
// vs_make.h's parts): part p of n runs episodes p, p + n, ...; the assembled folder holds the
// same files as CollectOnPolicy's when every part's controller gives the same commands (the same
// model at the same thread count). Begin validates and makes <out_dir>.partial; Finish writes
// the summary and renames (an episode no part ran is an Error); Abandon removes the rest.
// Also refuses a disk with less free than OnPolicyBytes (PartialFolder::RequireFreeSpace).
void BeginOnPolicy(const VsDataset& base, const OnPolicyOptions& o, const std::string& out_dir);
void RunOnPolicyPart(const VsDataset& base, const OnPolicyOptions& o, const SimConfig& sim,
                     const VsController& controller, const std::string& out_dir, int part, int parts,
                     const std::function<void(int, int)>& progress = {});
nlohmann::json FinishOnPolicy(const VsDataset& base, const OnPolicyOptions& o, const std::string& out_dir,
                              double seconds);
void AbandonOnPolicy(const std::string& out_dir);

}  // namespace graspvs
