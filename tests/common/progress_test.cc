#include "graspvs/common/progress.h"

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <sstream>

namespace graspvs {
namespace {

TEST(Progress, FormatsDurations) {
  EXPECT_EQ(FormatDuration(0), "0m00s");
  EXPECT_EQ(FormatDuration(65.4), "1m05s");
  EXPECT_EQ(FormatDuration(3599), "59m59s");
  EXPECT_EQ(FormatDuration(3725), "1h02m");
  EXPECT_EQ(FormatDuration(-1), "?");
  EXPECT_EQ(FormatDuration(std::nan("")), "?");
}

// Off a terminal, a line at each tenth of the work (and at the end), not one per update.
TEST(Progress, LogsEveryTenthInAPipeline) {
  std::ostringstream log;
  auto previous = spdlog::default_logger();
  auto logger = std::make_shared<spdlog::logger>("progress_test", std::make_shared<spdlog::sinks::ostream_sink_mt>(log));
  logger->set_pattern("%v");
  logger->set_level(spdlog::level::info);  // (the test binary keeps the default logger quiet)
  spdlog::set_default_logger(logger);
  {
    Progress p("episode", 25, /*tty=*/false);
    for (int done = 1; done <= 25; ++done) p.Update(done);
  }
  spdlog::set_default_logger(previous);
  const std::string text = log.str();
  int lines = 0;
  for (char c : text) lines += c == '\n';
  EXPECT_EQ(lines, 9) << text;  // 3, 6, ..., 24 (every 3 of 25), then 25
  EXPECT_NE(text.find("episode 3/25, ETA "), std::string::npos) << text;
  EXPECT_NE(text.find("episode 25/25, ETA 0m00s"), std::string::npos) << text;
  EXPECT_EQ(text.find("episode 4/25"), std::string::npos) << text;
}

}  // namespace
}  // namespace graspvs
