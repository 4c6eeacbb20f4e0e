// Progress of a long loop, on stderr: one line redrawn in place on a terminal; elsewhere (a
// script's log, CI) a log line at every tenth of the work, so a pipeline shows it too.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace graspvs {

// "12m05s", "1h02m"; "?" for a negative or non-finite time.
std::string FormatDuration(double seconds);

class Progress {
 public:
  // `what`: the unit counted ("episode"); `total` > 0.
  Progress(std::string what, int64_t total, bool tty);
  ~Progress();  // ends the terminal's line
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  // `done` of total finished: "episode 40/192, ETA 6m10s" (the mean rate so far).
  void Update(int64_t done);

 private:
  std::string what_;
  int64_t total_;
  bool tty_;
  int64_t next_log_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

}  // namespace graspvs
