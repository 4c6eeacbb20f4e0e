// A result folder that readers never see half-made, written in parts by one process or several:
// everything goes into <out>.partial, each finished item (a scene, an episode) is marked by
// <out>.partial/.parts/<i>.json (its summary entry, renamed into place last), and the folder is
// renamed to <out> once every item is there. Items are independent, so any process may make any
// item: `vs-dataset make --nproc N` and `vs-dataset onpolicy --nproc N` split them i mod N.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace graspvs {

class PartialFolder {
 public:
  explicit PartialFolder(const std::string& out_dir);
  const std::string& out() const { return out_; }
  const std::string& tmp() const { return tmp_; }  // where the items' files go

  // Error when out exists and is not empty (Begin's first check, for callers that check early).
  void RefuseNonEmptyOut() const;
  // Error when the disk that will hold out (its nearest existing folder) has less than `bytes`
  // free: "<out>: <what> needs about X GB, Y GB free", said before hours of work, not after them.
  void RequireFreeSpace(std::uintmax_t bytes, const std::string& what) const;
  // Refuses an existing non-empty out (Error), then a disk with less than `bytes` free
  // (RequireFreeSpace, when bytes > 0), then makes a fresh, empty tmp.
  void Begin(std::uintmax_t bytes = 0, const std::string& what = "") const;
  // Error unless Begin made tmp (a part started before its folder, or after it was removed).
  void RequireBegun() const;
  // Item i is finished; its entry is what Collect returns for it.
  void MarkDone(int i, const nlohmann::json& entry) const;
  int CountDone() const;
  // Items 0..n-1's entries in order; an Error naming the first item no part finished (`what i`).
  std::vector<nlohmann::json> Collect(int n, const std::string& what) const;
  // Drops the marks and renames tmp to out (an empty out folder is replaced).
  void Commit() const;
  void Abandon() const;  // removes tmp

 private:
  std::string out_, tmp_, parts_;
};

}  // namespace graspvs
