// A visual-servoing scene: a real photo laid flat on the table (the plane z = 0 of the robot base
// frame) and photographed by a pinhole eye-in-hand camera. Rendering is the exact plane-induced
// homography (texture -> image) with bilinear sampling, then the capture's photometric variation.
// With relief, the photo's object box stands on the table as a box: its top shows the box's part
// of the photo at the box's height, its sides the top's edges drawn down, so that a sideways
// move and a turn about the viewed point no longer look alike (parallax). No LibTorch.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "graspvs/geometry/camera.h"
#include "graspvs/geometry/pose.h"

namespace graspvs {

class Rng;

// What kind of photo the texture is: it decides the object box and the glossy highlight.
enum class SceneKind { kSingle, kMultiple, kBook, kGlossy, kLeaves };  // kLeaves: drawn, not a photo
inline constexpr const char* kSceneKinds = "single, multiple, book, glossy or leaves";  // for messages
SceneKind SceneKindFromString(const std::string& s);  // throws OptionError
std::string ToString(SceneKind k);

struct PhotometricOptions {
  double brightness_sd = 0.08;     // global gain ~ N(1, sd), clipped to [0.6, 1.4]
  double offset_sd = 6;            // global offset ~ N(0, sd) grey levels
  double shadow_probability = 0.4;  // a soft-edged cast shadow in the view
  double shadow_darkness = 0.35;   // at most this fraction of the light is removed
  double noise_sd = 2.0;           // sensor noise, grey levels per channel
  double specular = 140;           // peak of the glossy highlight (glossy scenes), grey levels
  std::string Validate() const;    // "" or "photometric.<key> ..."
  // The same options without the capture's variation (the glossy highlight stays: it is the
  // scene's, not the capture's).
  PhotometricOptions WithoutVariation() const;
};

// A texture on the table. The plane frame: origin at `centre` (base x, y on z = 0), texture
// column direction `u_axis`, row direction `v_axis` (unit vectors in the table plane).
// How a photo lies on the table: its width (the height keeps the aspect) and the table's grey.
struct TableOptions {
  double width_m = 1.0;
  int background = 96;
  double relief_m = 0;           // the object box stands this high as a box (0: flat)
  std::string Validate() const;  // "" or "scenes.<key> ..."
};

struct PlanarScene {
  std::string texture_path;
  SceneKind kind = SceneKind::kSingle;
  cv::Mat texture;            // 8-bit BGR
  double width_m = 1.0;       // texture width on the table; height keeps the aspect
  Eigen::Vector2d centre{0, 0};
  Eigen::Vector2d u_axis{1, 0}, v_axis{0, 1};
  cv::Rect2d object_box;      // texture pixels: what a view must show (else it is dropped)
  int background = 96;        // grey level of the table outside the texture
  double relief_m = 0;        // the object box is a box this tall on the table (0: flat)

  double metres_per_px() const { return width_m / texture.cols; }
  // Texture pixel (u, v) -> base-frame point on the table.
  Eigen::Vector3d TableAt(double u, double v) const;
  // The same raised to the object's top: where the object's pixel (u, v) is (relief_m up).
  Eigen::Vector3d ObjectAt(double u, double v) const;
};

// How light each side of a relief box is against its top (lit from above): sides in order
// v = box top edge, u = box right edge, v = box bottom edge, u = box left edge (texture pixels).
// Each side has its own shade so that the edges between them show.
double ReliefSideShade(int side);

// Lays `texture` on the table centred under the reference camera's optical axis, its columns
// along the reference image's x axis (so the reference view shows it upright). Its object box
// is ObjectBox's.
PlanarScene MakePlanarScene(const std::string& texture_path, SceneKind kind, double width_m,
                            const Pose6& reference, int background);
// The same for a texture in memory, with its object box given; the photo is then turned on the
// table by `turn_deg` about the point under the reference camera.
PlanarScene PlaceTexture(const cv::Mat& texture, const cv::Rect2d& object_box, SceneKind kind, double width_m,
                         const Pose6& reference, int background, double turn_deg = 0);

// How the VS dataset makes several scenes of one photo (scenes.copies, scenes.vary_*), so that
// a model sees the desired views the experiments use: other heights, tilts, texture scales and
// turns, and photos cropped, mirrored, colour-cast and with another object beside the target,
// off the centre of the reference view or partly out of it (Table 8's desired view: the object
// near the image's edge). The defaults vary nothing.
struct SceneVariation {
  int copies = 1;                        // scenes per photo
  double height_min = 0, height_max = 0;  // reference camera height U(min, max), m (0, 0: poses.reference's)
  double width_min = 0, width_max = 0;   // photo width on the table U(min, max), m (0, 0: scenes.width_m)
  double turn_deg = 0;                   // photo turned on the table by U(-turn, turn)
  double tilt_sd_deg = 0;                // reference alpha and beta + N(0, sd)
  double crop = 1;                       // each side of the photo keeps U(crop, 1), the object box inside
  double mirror = 0;                     // probability of a left-right mirror
  double colour_sd = 0;                  // per-channel gain N(1, sd), clipped to [0.7, 1.3]
  double extra_object = 0;               // probability of pasting another photo's object beside
  double shift_m = 0;                    // photo moved on the table by U(-s, s) along each of its axes, m
  double reference_visible = 1;          // a reference view must show this much of the object box
  double relief_min = 0, relief_max = 0;  // the object box's height U(min, max), m (0, 0: scenes.relief_m)
  bool Varies() const;
  std::string Validate() const;          // "" or "scenes.<key> ..."
};

// One varied copy of a scene: the photo changed and laid anew, and its reference pose.
struct VariedScene {
  PlanarScene scene;
  Pose6 reference{};
  double turn_deg = 0;  // how the photo was turned on the table (PlaceTexture)
};
// `base` is the photo as MakePlanarScene lays it; `others` are photos whose object boxes may be
// pasted beside its own (extra_object). Draws from `rng`; the object box keeps the target.
VariedScene VaryScene(const PlanarScene& base, const Pose6& reference, double width_m, const SceneVariation& v,
                      const std::vector<const PlanarScene*>& others, Rng& rng);

// The photo's object box: a Cornell image's labelled grasps (their bounding box, from the
// cpos file beside it), else the central half of the photo.
cv::Rect2d ObjectBox(const std::string& texture_path, SceneKind kind, const cv::Size& size);

// 3x3 homography taking texture pixels to image pixels for a camera at 0Hc = pose.
Eigen::Matrix3d TextureToImage(const PlanarScene& scene, const CameraIntrinsics& k, const Pose6& pose);

// The same for a plane through `origin` spanned by `a` and `b` (base frame, metres per source
// pixel): source pixel (s, t) is origin + s a + t b.
Eigen::Matrix3d PlaneToImage(const CameraIntrinsics& k, const Pose6& pose, const Eigen::Vector3d& origin,
                             const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// Fraction of the object box (a 5x5 grid of its points, on its top) in view; 0 if its centre is not.
double VisibleObjectFraction(const PlanarScene& scene, const CameraIntrinsics& k, const Pose6& pose);

// The geometric render: the texture seen by the camera, background elsewhere; with relief, the
// box's sides that face the camera and then its top drawn over the table (a convex box seen from
// above needs no other order).
cv::Mat RenderGeometry(const PlanarScene& scene, const CameraIntrinsics& k, const Pose6& pose);

// The capture: geometry plus brightness, shadow, glossy highlight and noise drawn from `seed`.
cv::Mat RenderView(const PlanarScene& scene, const CameraIntrinsics& k, const Pose6& pose,
                   const PhotometricOptions& photo, uint64_t seed);
// The same with the lighting (brightness, offset, shadow) drawn from `lighting_seed` and the
// sensor noise from `noise_seed`: a video stream, whose light holds while its noise does not.
cv::Mat RenderView(const PlanarScene& scene, const CameraIntrinsics& k, const Pose6& pose,
                   const PhotometricOptions& photo, uint64_t lighting_seed, uint64_t noise_seed);

}  // namespace graspvs
