// Reader for the Cornell Grasping Dataset (CGD) layout: pcdXXXXr.png, pcdXXXXcpos.txt,
// pcdXXXXcneg.txt and z.txt, in one flat folder or in the original 01..10 subfolders.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "graspvs/geometry/rectangle.h"

namespace graspvs {

// One rectangle file (cpos or cneg): 4 lines `x y` per rectangle.
struct RectangleFile {
  std::vector<Corners> rects;
  // 1-based index of each rectangle that had a NaN corner and was dropped.
  std::vector<int> nan_skipped;
};

// Corner coordinates beyond this are refused (a typo or garbage; the polygon arithmetic would
// overflow): images are at most a few thousand pixels.
inline constexpr double kMaxCoordinatePx = 1e6;
// Parses a CGD rectangle file. CRLF, trailing spaces and blank lines are tolerated. A line that
// is not two numbers, or a count of corner lines that is not a multiple of 4, throws ParseError
// naming the file and line. A rectangle with a NaN corner is dropped and listed in nan_skipped
// when allow_nan is true, and is a ParseError otherwise (predictions must not be NaN).
RectangleFile ReadRectangles(const std::string& path, bool allow_nan = true);
// Writes rectangles in the same format (used by tools and tests).
void WriteRectangles(const std::string& path, const std::vector<Corners>& rects);

struct CornellImage {
  int id = 0;                  // 100 for pcd0100
  std::string image_path;      // pcdXXXXr.png
  std::string pos_path;        // pcdXXXXcpos.txt
  int width = 0, height = 0;
  std::vector<Corners> positives;
  std::vector<Corners> negatives;
  int nan_skipped = 0;         // rectangles dropped from this image's files for NaN corners
  int object_id = -1;          // from z.txt; -1 when there is no mapping
  std::string category;
};

struct CornellDataset {
  std::string root;
  std::string object_map_path;  // the z.txt used, empty if none was found
  std::vector<CornellImage> images;  // sorted by id

  int NumPositives() const;
  int NumNegatives() const;
  int NumNanSkipped() const;
  int NumObjects() const;       // distinct object ids (0 without z.txt)
  bool HasObjects() const { return !object_map_path.empty(); }
  int IndexOf(int image_id) const;  // -1 if absent
};

struct CornellLoadOptions {
  // Decode every image once to check it and read its size (about 8 ms per 640x480 PNG).
  bool decode_images = true;
};

// Loads a CGD folder. Throws DataError (no images, missing cpos, duplicate ids, an image
// missing from z.txt) or ParseError (bad line, undecodable image, cpos with no usable rectangle).
// NaN rectangles are skipped and reported in one warning on stderr.
CornellDataset LoadCornell(const std::string& root, const CornellLoadOptions& options = {});

// z.txt: one line `image_id object_id category` per image; repeated lines are allowed as long
// as they agree. Returns image id -> (object id, category).
std::map<int, std::pair<int, std::string>> ReadObjectMap(const std::string& path);

}  // namespace graspvs
