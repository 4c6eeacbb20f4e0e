// Two cross-validations of the grasp recipe compared image by image: on 85 images a recipe's
// accuracy moves by several images from one seed to the next, so a difference between two rows
// means something only when it is larger than chance would give. Paired, because both scored
// the same images: the images where they disagree carry the comparison (McNemar's test).
// Torch-free.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace graspvs {

// Reads two finished cv folders (cv.json and every fold_<k>/score.json, as `graspvs cv` writes
// them) that scored the same images. Returns {"a": {"dir", "correct", "images"}, "b": {...},
// "images", "both", "only_a", "only_b", "neither", "p_exact" (McNemarExactP), "same_folds"
// (their folds.json equal: then only the recipe differs, not the training images), "discordant":
// [{"id", "object", "category", "a", "b"}] (the images they disagree on, by id)}. Error naming
// the file for a folder that is not a finished cv or images that are not the same.
nlohmann::json CompareCrossValidations(const std::string& a_dir, const std::string& b_dir);

}  // namespace graspvs
