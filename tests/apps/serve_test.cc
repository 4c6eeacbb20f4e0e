// graspvs serve end to end: the binary on a free port, driven by cpp-httplib's client. The
// answers agree with `graspvs predict`, bad requests get JSON errors, and SIGTERM stops it.
#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "test_util.h"

namespace graspvs {
namespace {

using test::RunGraspvs;
using test::TempDir;

std::string Bytes(const std::string& path) { return test::Slurp(path); }

// The server as a child process; its first stdout line is the port (with --json, an object
// holding it).
class Server {
 public:
  explicit Server(const std::string& args) {
    int out[2];
    EXPECT_EQ(pipe(out), 0);
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], 1);
      close(out[0]);
      execl("/bin/sh", "sh", "-c", (std::string("exec ") + GRASPVS_BINARY + " --threads 1 serve " + args).c_str(),
            static_cast<char*>(nullptr));
      _exit(127);
    }
    close(out[1]);
    FILE* f = fdopen(out[0], "r");
    char line[4096];
    if (std::fgets(line, sizeof line, f)) first_line_ = line;
    std::fclose(f);
    if (!first_line_.empty() && first_line_[0] == '{') {
      const auto j = nlohmann::json::parse(first_line_, nullptr, false);
      if (j.is_object() && j.contains("port")) port_ = j["port"].get<int>();
    } else if (std::sscanf(first_line_.c_str(), "%d", &port_) != 1) {
      port_ = -1;
    }
  }
  ~Server() {
    if (pid_ > 0 && !stopped_) kill(pid_, SIGKILL), waitpid(pid_, nullptr, 0);
  }
  int port() const { return port_; }
  const std::string& first_line() const { return first_line_; }
  int Threads() const {  // the server process's threads now
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator("/proc/" + std::to_string(pid_) + "/task")) n += !e.path().empty();
    return n;
  }
  int Stop() {  // SIGTERM; the exit status
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    stopped_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
  int port_ = -1;
  std::string first_line_;
  bool stopped_ = false;
};

class Serve : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const auto g = RunGraspvs("--threads 1 -q train --config " + std::string(GRASPVS_SOURCE_DIR) +
                              "/configs/grasp_sample_cnn.yaml --set data.root=" + test::SampleDir() +
                              " --set crop.out_size=64 --set crop.stride=200 --set train.max_steps=1 --out " +
                              (*dir_ / "grasp") + " --json");
    ASSERT_EQ(g.exit_code, 0) << g.err;
    const auto d = RunGraspvs("-q vs-dataset make --set 'scenes.textures=[single:" + test::SampleDir() +
                              "/pcd0100r.png]' --set poses.high=3 --set poses.mid=3 --set poses.low=3 --out " +
                              (*dir_ / "vsdata") + " --json");
    ASSERT_EQ(d.exit_code, 0) << d.err;
    const auto v = RunGraspvs("--threads 1 -q train --set model.name=vs1 --set model.width=160 --set model.height=128 "
                              "--set data.root=" + (*dir_ / "vsdata") + " --set train.max_steps=1 --set train.batch_size=4 "
                              "--out " + (*dir_ / "vs") + " --json");
    ASSERT_EQ(v.exit_code, 0) << v.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static TempDir* dir_;
};
TempDir* Serve::dir_ = nullptr;

// train.ensemble's run folder is one model to every reader: served and predicted as the members'
// mean, refused by export (one network) with the member to give instead.
TEST_F(Serve, AnEnsembleFolderIsServedAsPredictReadsIt) {
  const std::string ens = *dir_ / "ensemble";
  const auto t = RunGraspvs("--threads 1 -q train --config " + std::string(GRASPVS_SOURCE_DIR) +
                            "/configs/grasp_sample_cnn.yaml --set data.root=" + test::SampleDir() +
                            " --set crop.out_size=64 --set crop.stride=200 --set train.max_steps=1 "
                            "--set train.ensemble=2 --out " + ens + " --json");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  Server server("--grasp-checkpoint " + ens + " --port 0 --workers 1");
  ASSERT_GT(server.port(), 0);
  httplib::Client cli("127.0.0.1", server.port());
  cli.set_read_timeout(30, 0);
  EXPECT_EQ(nlohmann::json::parse(cli.Get("/v1/models")->body)["grasp"]["members"], 2);
  const std::string image = test::SampleDir() + "/pcd0100r.png";
  auto res = cli.Post("/v1/grasp", Bytes(image), "image/png");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  const auto got = nlohmann::json::parse(res->body)["rect"];
  const auto both = RunGraspvs("--threads 1 -q predict --checkpoint " + ens + " --image " + image + " --json");
  const auto one = RunGraspvs("--threads 1 -q predict --checkpoint " + ens + "/member_0 --image " + image + " --json");
  ASSERT_EQ(both.exit_code, 0) << both.err;
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto w = nlohmann::json::parse(both.out)["rect"], w0 = nlohmann::json::parse(one.out)["rect"];
  for (const char* k : {"x", "y", "w", "h", "theta_deg"}) EXPECT_NEAR(got[k].get<double>(), w[k].get<double>(), 1e-6) << k;
  EXPECT_NE(w["x"].get<double>(), w0["x"].get<double>());  // the mean, not the first member
  const auto e = RunGraspvs("-q export --checkpoint " + ens + " --format torchscript --out " + (*dir_ / "ens.pt"));
  EXPECT_NE(e.exit_code, 0);
  EXPECT_NE(e.err.find("member_0"), std::string::npos) << e.err;
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "ens.pt"));
}

TEST_F(Serve, AnswersAsPredictDoesAndRefusesBadRequests) {
  Server server("--grasp-checkpoint " + (*dir_ / "grasp") + " --vs-checkpoint " + (*dir_ / "vs") +
                " --port 0 --workers 2 --max-body-bytes 2000000 --image-pixels 1000000");
  ASSERT_GT(server.port(), 0);
  httplib::Client cli("127.0.0.1", server.port());
  cli.set_read_timeout(30, 0);

  auto health = cli.Get("/healthz");
  ASSERT_TRUE(health) << httplib::to_string(health.error());
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(nlohmann::json::parse(health->body)["status"], "ok");
  const int idle_threads = server.Threads();  // main, signals, the connection pool
  const auto models = nlohmann::json::parse(cli.Get("/v1/models")->body);
  EXPECT_EQ(models["vs"]["model"], "vs1");
  EXPECT_EQ(models["vs"]["input"], "160x128");
  EXPECT_GT(models["grasp"]["parameters"].get<int64_t>(), 100000);  // at crop.out_size 64

  // The grasp answer is predict's, for the same checkpoint and image.
  const std::string image = test::SampleDir() + "/pcd0100r.png";
  auto res = cli.Post("/v1/grasp", Bytes(image), "image/png");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  const auto got = nlohmann::json::parse(res->body);
  const auto want = RunGraspvs("--threads 1 -q predict --checkpoint " + (*dir_ / "grasp") + " --image " + image + " --json");
  ASSERT_EQ(want.exit_code, 0) << want.err;
  const auto w = nlohmann::json::parse(want.out)["rect"];
  for (const char* k : {"x", "y", "w", "h", "theta_deg"})
    EXPECT_NEAR(got["rect"][k].get<double>(), w[k].get<double>(), 1e-6) << k;
  EXPECT_EQ(got["rect"]["corners"].size(), 4u);
  EXPECT_GT(got["ms"].get<double>(), 0);
  // As `curl --data-binary @IMG` sends it (application/x-www-form-urlencoded, which httplib would
  // parse itself and refuse over 8,192 bytes): the same answer.
  res = cli.Post("/v1/grasp", Bytes(image), "application/x-www-form-urlencoded");
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_NEAR(nlohmann::json::parse(res->body)["rect"]["x"].get<double>(), w["x"].get<double>(), 1e-6);
  // Multipart with an "image" part works too.
  httplib::MultipartFormDataItems one = {{"image", Bytes(image), "a.png", "image/png"}};
  res = cli.Post("/v1/grasp", one);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_NEAR(nlohmann::json::parse(res->body)["rect"]["x"].get<double>(), w["x"].get<double>(), 1e-6);

  // The VS model: six finite numbers, the same for the same pair.
  const std::string other = test::SampleDir() + "/pcd0102r.png";
  httplib::MultipartFormDataItems pair = {{"desired", Bytes(image), "d.png", "image/png"},
                                          {"current", Bytes(other), "c.png", "image/png"}};
  res = cli.Post("/v1/servo", pair);
  ASSERT_EQ(res->status, 200) << res->body;
  const auto v = nlohmann::json::parse(res->body)["v"];
  ASSERT_EQ(v.size(), 6u);
  for (const auto& x : v) EXPECT_TRUE(std::isfinite(x.get<double>()));
  EXPECT_EQ(nlohmann::json::parse(cli.Post("/v1/servo", pair)->body)["v"], v);

  // Bad requests: a JSON error with the status, never a crash.
  auto error_of = [](const httplib::Result& r) { return r ? nlohmann::json::parse(r->body)["error"].get<std::string>() : "no answer"; };
  res = cli.Post("/v1/grasp", "not an image at all", "image/png");
  EXPECT_EQ(res->status, 400);
  EXPECT_EQ(error_of(res), "bad_image");
  res = cli.Post("/v1/grasp", Bytes(image).substr(0, 2000), "image/png");  // truncated
  EXPECT_EQ(res->status, 400);
  EXPECT_EQ(error_of(res), "bad_image");
  res = cli.Post("/v1/grasp", std::string(2500000, 'x'), "image/png");  // over --max-body-bytes
  EXPECT_EQ(res->status, 413);
  EXPECT_EQ(error_of(res), "too_large");
  std::vector<uchar> big;
  cv::imencode(".png", cv::Mat(1100, 1000, CV_8UC3, cv::Scalar(9, 9, 9)), big);  // 1.1 Mpx, a small file
  res = cli.Post("/v1/grasp", std::string(big.begin(), big.end()), "image/png");
  EXPECT_EQ(res->status, 413);
  EXPECT_EQ(error_of(res), "too_large");
  res = cli.Post("/v1/servo", one);  // no desired / current parts
  EXPECT_EQ(res->status, 400);
  EXPECT_EQ(error_of(res), "bad_request");
  res = cli.Get("/v2/nothing");
  EXPECT_EQ(res->status, 404);
  EXPECT_EQ(error_of(res), "not_found");

  // Concurrent clients all get answers.
  std::vector<std::thread> clients;
  std::atomic<int> ok{0};
  for (int c = 0; c < 4; ++c)
    clients.emplace_back([&] {
      httplib::Client mine("127.0.0.1", server.port());
      for (int i = 0; i < 5; ++i) {
        auto r = mine.Post("/v1/grasp", Bytes(image), "image/png");
        ok += r && r->status == 200;
      }
    });
  for (auto& t : clients) t.join();
  EXPECT_EQ(ok, 20);
  // Models ran in connection threads at --threads 1: no OpenMP team was started beside them
  // (UseTorchThreadsHere; without it 11 more threads here, and 14 % fewer requests/s under load).
  EXPECT_EQ(server.Threads(), idle_threads);

  const std::string metrics = cli.Get("/metrics")->body;
  EXPECT_NE(metrics.find("graspvs_requests_total{endpoint=\"/v1/grasp\",status=\"200\"} 23"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("graspvs_errors_total{kind=\"bad_image\"} 2"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("graspvs_request_seconds_count{endpoint=\"/v1/servo\"} 3"), std::string::npos) << metrics;
  EXPECT_EQ(server.Stop(), 0);  // SIGTERM: a clean exit
}

// --json (the CLI contract): one object on stdout once the server listens, then nothing more.
TEST_F(Serve, JsonSaysWhereItListens) {
  Server server("--grasp-checkpoint " + (*dir_ / "grasp") + " --port 0 --workers 1 --json");
  ASSERT_GT(server.port(), 0) << server.first_line();
  const auto j = nlohmann::json::parse(server.first_line());
  EXPECT_EQ(j["url"], "http://127.0.0.1:" + std::to_string(server.port()));
  EXPECT_EQ(j["host"], "127.0.0.1");
  EXPECT_EQ(j["workers"], 1);
  EXPECT_EQ(j["grasp_checkpoint"], *dir_ / "grasp");
  EXPECT_EQ(j["vs_checkpoint"], "");
  httplib::Client cli("127.0.0.1", server.port());
  cli.set_read_timeout(30, 0);
  const auto res = cli.Get("/v1/models");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(server.Stop(), 0);
}

TEST_F(Serve, StartupErrors) {
  auto r = RunGraspvs("serve --port 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("give --grasp-checkpoint RUN, --vs-checkpoint RUN or both"), std::string::npos) << r.err;
  r = RunGraspvs("serve --grasp-checkpoint " + (*dir_ / "vs") + " --port 0");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("not a grasp"), std::string::npos) << r.err;
  r = RunGraspvs("serve --grasp-checkpoint " + (*dir_ / "grasp") + " --workers 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--workers must be in [1, 64]"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace graspvs
