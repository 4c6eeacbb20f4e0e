#include "graspvs/data/cornell.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "graspvs/common/error.h"
#include "graspvs/data/image_io.h"

namespace fs = std::filesystem;

namespace graspvs {

namespace {

std::string Trim(const std::string& s) {
  const char* ws = " \t\r\n\f\v";
  const size_t b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(ws) - b + 1);
}

// Parses exactly two whitespace-separated numbers (NaN allowed) or returns false.
bool ParseTwo(const std::string& line, double* x, double* y) {
  const char* s = line.c_str();
  char* end = nullptr;
  errno = 0;
  *x = std::strtod(s, &end);
  if (end == s || errno == ERANGE) return false;
  s = end;
  *y = std::strtod(s, &end);
  if (end == s || errno == ERANGE) return false;
  for (; *end; ++end)
    if (!std::isspace(static_cast<unsigned char>(*end))) return false;
  return !std::isinf(*x) && !std::isinf(*y);
}

std::ifstream OpenOrThrow(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, "cannot open file");
  return in;
}

}  // namespace

RectangleFile ReadRectangles(const std::string& path, bool allow_nan) {
  std::ifstream in = OpenOrThrow(path);
  RectangleFile out;
  Corners corners;
  int corner = 0, line_no = 0, block = 0;
  bool block_has_nan = false;
  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = Trim(line);
    if (t.empty()) continue;
    double x, y;
    if (!ParseTwo(t, &x, &y))
      throw ParseError(path, line_no, "expected two numbers 'x y', got '" + t + "'");
    if (std::isnan(x) || std::isnan(y)) {
      if (!allow_nan) throw ParseError(path, line_no, "NaN corner in rectangle");
      block_has_nan = true;
    } else if (std::abs(x) > kMaxCoordinatePx || std::abs(y) > kMaxCoordinatePx) {
      // Past this, areas overflow and the Jaccard of a rectangle with itself is 0.
      throw ParseError(path, line_no, "corner '" + t + "' lies outside +-1e6 px");
    }
    corners[corner++] = {x, y};
    if (corner == 4) {
      ++block;
      if (block_has_nan)
        out.nan_skipped.push_back(block);
      else
        out.rects.push_back(corners);
      corner = 0;
      block_has_nan = false;
    }
  }
  if (corner != 0)
    throw ParseError(path, line_no,
                     "incomplete rectangle: " + std::to_string(corner) +
                         " corner line(s) after the last full rectangle (4 lines per rectangle)");
  return out;
}

void WriteRectangles(const std::string& path, const std::vector<Corners>& rects) {
  std::ofstream out(path);
  if (!out) throw Error("cannot write " + path);
  out.precision(10);
  for (const auto& c : rects)
    for (const auto& p : c) out << p.x << ' ' << p.y << '\n';
  if (!out) throw Error("cannot write " + path);
}

std::map<int, std::pair<int, std::string>> ReadObjectMap(const std::string& path) {
  std::ifstream in = OpenOrThrow(path);
  std::map<int, std::pair<int, std::string>> map;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = Trim(line);
    if (t.empty()) continue;
    std::istringstream ss(t);
    int image_id, object_id;
    std::string category, extra;
    if (!(ss >> image_id >> object_id >> category) || (ss >> extra))
      throw ParseError(path, line_no,
                       "expected 'image_id object_id category', got '" + t + "'");
    auto [it, inserted] = map.emplace(image_id, std::make_pair(object_id, category));
    if (!inserted && it->second.first != object_id)
      throw ParseError(path, line_no,
                       "image " + std::to_string(image_id) + " mapped to object " +
                           std::to_string(object_id) + " here but to " +
                           std::to_string(it->second.first) + " earlier");
  }
  return map;
}

int CornellDataset::NumPositives() const {
  int n = 0;
  for (const auto& im : images) n += static_cast<int>(im.positives.size());
  return n;
}
int CornellDataset::NumNegatives() const {
  int n = 0;
  for (const auto& im : images) n += static_cast<int>(im.negatives.size());
  return n;
}
int CornellDataset::NumNanSkipped() const {
  int n = 0;
  for (const auto& im : images) n += im.nan_skipped;
  return n;
}
int CornellDataset::NumObjects() const {
  std::set<int> ids;
  for (const auto& im : images)
    if (im.object_id >= 0) ids.insert(im.object_id);
  return static_cast<int>(ids.size());
}
int CornellDataset::IndexOf(int image_id) const {
  auto it = std::lower_bound(images.begin(), images.end(), image_id,
                             [](const CornellImage& im, int id) { return im.id < id; });
  return it != images.end() && it->id == image_id ? static_cast<int>(it - images.begin()) : -1;
}

CornellDataset LoadCornell(const std::string& root, const CornellLoadOptions& options) {
  if (!fs::is_directory(root)) throw DataError(root + ": not a directory");
  CornellDataset ds;
  ds.root = root;

  // Images in the root and one level below (the original 01..10 folders).
  const std::regex image_name(R"(pcd(\d{4})r\.png)");
  std::vector<fs::path> dirs{fs::path(root)};
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_directory()) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  for (const auto& dir : dirs) {
    for (const auto& e : fs::directory_iterator(dir)) {
      std::smatch m;
      const std::string name = e.path().filename().string();
      if (!e.is_regular_file() || !std::regex_match(name, m, image_name)) continue;
      CornellImage im;
      im.id = std::stoi(m[1]);
      im.image_path = e.path().string();
      im.pos_path = (dir / ("pcd" + m[1].str() + "cpos.txt")).string();
      ds.images.push_back(std::move(im));
    }
  }
  if (ds.images.empty())
    throw DataError(root + ": no Cornell images (pcdXXXXr.png) here or in its subfolders");
  std::sort(ds.images.begin(), ds.images.end(),
            [](const CornellImage& a, const CornellImage& b) { return a.id < b.id; });
  for (size_t i = 1; i < ds.images.size(); ++i)
    if (ds.images[i].id == ds.images[i - 1].id)
      throw DataError("image id " + std::to_string(ds.images[i].id) + " appears twice: " +
                      ds.images[i - 1].image_path + " and " + ds.images[i].image_path);

  std::vector<std::string> nan_where;
  for (auto& im : ds.images) {
    if (!fs::exists(im.pos_path))
      throw DataError(im.image_path + ": its label file " + im.pos_path + " is missing");
    RectangleFile pos = ReadRectangles(im.pos_path);
    if (pos.rects.empty())
      throw ParseError(im.pos_path, 0, "no usable rectangle (every rectangle has a NaN corner "
                                       "or the file is empty)");
    im.positives = std::move(pos.rects);
    im.nan_skipped = static_cast<int>(pos.nan_skipped.size());
    for (int b : pos.nan_skipped)
      nan_where.push_back(fs::path(im.pos_path).filename().string() + " #" + std::to_string(b));
    const std::string neg_path = im.pos_path.substr(0, im.pos_path.size() - 8) + "cneg.txt";
    if (fs::exists(neg_path)) {
      RectangleFile neg = ReadRectangles(neg_path);
      im.negatives = std::move(neg.rects);
      im.nan_skipped += static_cast<int>(neg.nan_skipped.size());
      for (int b : neg.nan_skipped)
        nan_where.push_back(fs::path(neg_path).filename().string() + " #" + std::to_string(b));
    }
    if (options.decode_images) {
      const cv::Mat img = ReadImage(im.image_path);
      im.width = img.cols;
      im.height = img.rows;
    }
  }
  if (!nan_where.empty()) {
    std::string list;
    for (size_t i = 0; i < nan_where.size() && i < 5; ++i) list += (i ? ", " : "") + nan_where[i];
    if (nan_where.size() > 5) list += ", ...";
    spdlog::warn("{}: skipped {} rectangle(s) with NaN corners ({})", root, nan_where.size(), list);
  }

  for (const fs::path& p : {fs::path(root) / "z.txt", fs::path(root) / "processedData" / "z.txt"}) {
    if (!fs::exists(p)) continue;
    ds.object_map_path = p.string();
    const auto map = ReadObjectMap(ds.object_map_path);
    for (auto& im : ds.images) {
      auto it = map.find(im.id);
      if (it == map.end())
        throw DataError(ds.object_map_path + ": no line for image " + std::to_string(im.id) +
                        " (" + im.image_path + ")");
      im.object_id = it->second.first;
      im.category = it->second.second;
    }
    break;
  }
  return ds;
}

}  // namespace graspvs
