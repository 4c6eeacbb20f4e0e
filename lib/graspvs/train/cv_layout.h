// The folder a `graspvs cv` writes (cv.h): one place for its layout, which the cv itself and
// `cv --compare` (cv_compare.h) both read. Torch-free.
#pragma once

#include <string>

namespace graspvs {

// Fold k's run folder inside the cv folder `cv_dir`.
inline std::string CvFoldDir(const std::string& cv_dir, int k) { return cv_dir + "/fold_" + std::to_string(k); }
// Fold k's score, written last: a fold with one is done.
inline std::string CvFoldScorePath(const std::string& cv_dir, int k) { return CvFoldDir(cv_dir, k) + "/score.json"; }
// The training / validation split fold k's run used (beside the fold folders).
inline std::string CvFoldSplitsPath(const std::string& cv_dir, int k) { return CvFoldDir(cv_dir, k) + ".splits.json"; }

}  // namespace graspvs
