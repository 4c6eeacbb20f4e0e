#include "graspvs/common/progress.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace graspvs {

std::string FormatDuration(double s) {
  char b[32];
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%ldh%02ldm", t / 3600, t / 60 % 60);
  else
    std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  return b;
}

Progress::Progress(std::string what, int64_t total, bool tty)
    : what_(std::move(what)), total_(std::max<int64_t>(total, 1)), tty_(tty), next_log_((total_ + 9) / 10) {}

Progress::~Progress() {
  if (tty_) std::fprintf(stderr, "\n");
}

void Progress::Update(int64_t done) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  const std::string eta = done > 0 ? FormatDuration(elapsed / done * (total_ - done)) : "?";
  if (tty_) {
    std::fprintf(stderr, "\r  %s %lld/%lld, ETA %s\033[K", what_.c_str(), static_cast<long long>(done),
                 static_cast<long long>(total_), eta.c_str());
    std::fflush(stderr);
  } else if (done >= next_log_ || done == total_) {
    spdlog::info("{} {}/{}, ETA {}", what_, done, total_, eta);
    while (next_log_ <= done) next_log_ += (total_ + 9) / 10;
  }
}

}  // namespace graspvs
