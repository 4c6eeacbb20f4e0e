// Textures made from a seed, for VS scenes beyond the photos at hand: a network that learns the
// camera's motion from views of a few dozen photos may learn those photos, and drawn textures of
// every scale were meant to make it learn the motion instead. Measured, they do not help the
// recipe's model on unseen photos (docs/vs.md, "on unseen scenes"). No LibTorch.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

namespace graspvs {

// A dead-leaves image (Matheron; Lee, Mumford and Huang): discs, rectangles and ellipses of random
// colour, turn and size laid one over another until the canvas is covered, their sizes drawn with
// density ~ 1 / r^3 between 1/200 and 1/4 of the width (the scale-free statistics of natural
// images), each shape shaded by a gentle gradient and the whole with fine grain, so that every
// scale from a pixel to the canvas carries detail. 8-bit BGR, `size`; a function of `seed` alone.
cv::Mat DeadLeavesTexture(uint64_t seed, cv::Size size);

// The seed of a `leaves:<seed>` scene (the part after the colon): a whole number, else OptionError.
uint64_t LeavesSeed(const std::string& text);

}  // namespace graspvs
