// Pictures: grasp rectangles drawn on images, montages of crops. Shared by the dataset preview,
// evaluation overlays (prediction red, labels blue) and predict --out.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "graspvs/data/augment.h"
#include "graspvs/data/crops.h"
#include "graspvs/geometry/rectangle.h"

namespace graspvs {

// BGR colours used everywhere.
inline const cv::Scalar kLabelColor{255, 80, 0};     // blue: labelled rectangles
inline const cv::Scalar kPredColor{0, 0, 255};       // red: predictions
inline const cv::Scalar kTargetColor{0, 200, 0};     // green: the training target of a crop

// Draws the rectangle with sub-pixel accuracy; the plate edges (p1-p2, p3-p0) are drawn
// thicker than the opening edges (p0-p1, p2-p3), so the grasp direction reads at a glance.
void DrawGrasp(cv::Mat& image, const Corners& c, const cv::Scalar& color, int thickness = 1);

// White text with a dark outline at the top left: readable on any background.
void Caption(cv::Mat& image, const std::string& text, double scale = 0.4);

// Tiles of equal size in a grid of `cols` columns with a `gap` px white border.
cv::Mat Montage(const std::vector<cv::Mat>& tiles, int cols, int gap = 4);

// Up to `count` crops picked with the seed from `index`, each with every label (blue) and its
// training target (green), captioned with image id and offsets; under `augment`, as a training
// epoch draws them. Reads the images from disk.
cv::Mat CropPreview(const CornellDataset& ds, const std::vector<CropInstance>& index,
                    const CropOptions& options, int count, uint64_t seed,
                    const AugmentOptions& augment = {});

// cv::imwrite through a temp file and a rename, so a reader never sees half a PNG.
void WriteImage(const std::string& path, const cv::Mat& image);

}  // namespace graspvs
