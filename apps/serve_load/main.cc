// A load test client for `graspvs serve` (scripts/bench/serve.sh runs it): C clients, each on its
// own keep-alive connection, post grasp requests for T seconds; a fraction of the requests are
// bad on purpose (garbage bytes, a truncated image, a body over the server's limit), and each
// kind must get its own answer (200; 400; 400; 413). Prints one JSON object: requests,
// throughput, latency percentiles of the good requests, answers by kind and status, and
// `unexpected` (a wrong status or a failed connection: must be 0).
#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

struct Kind {
  const char* name;
  std::string body;
  int want;  // the status this request must get
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "serve_load: %s\n", message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string host = "127.0.0.1", image;
  int port = 8080, clients = 4;
  double seconds = 10, bad_fraction = 0.1;
  size_t oversize_bytes = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--host") host = v;
    else if (k == "--port") port = std::stoi(v);
    else if (k == "--image") image = v;
    else if (k == "--clients") clients = std::stoi(v);
    else if (k == "--seconds") seconds = std::stod(v);
    else if (k == "--bad-fraction") bad_fraction = std::stod(v);
    else if (k == "--oversize-bytes") oversize_bytes = std::stoul(v);
    else return Fail("unknown option " + k);
  }
  if (argc % 2 == 0) return Fail("options come in pairs: --name value");
  if (image.empty()) return Fail("--image PNG is required");
  if (clients < 1 || seconds <= 0 || bad_fraction < 0 || bad_fraction > 1) return Fail("bad --clients, --seconds or --bad-fraction");
  const std::string png = Slurp(image);
  if (png.size() < 100) return Fail(image + ": not an image");
  std::vector<Kind> kinds = {{"good", png, 200},
                             {"garbage", std::string(4096, '\x5a'), 400},
                             {"truncated", png.substr(0, png.size() / 3), 400}};
  if (oversize_bytes > 0) kinds.push_back({"oversized", std::string(oversize_bytes, '\0'), 413});

  std::mutex mu;
  std::vector<double> good_ms;
  std::map<std::string, std::map<int, int64_t>> answers;  // kind -> status -> count (-1: no answer)
  std::atomic<int64_t> unexpected{0};
  const auto t0 = std::chrono::steady_clock::now();
  const auto until = t0 + std::chrono::duration<double>(seconds);
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c)
    threads.emplace_back([&, c] {
      httplib::Client cli(host, port);
      cli.set_keep_alive(true);
      cli.set_tcp_nodelay(true);
      cli.set_read_timeout(30, 0);
      std::mt19937 rng(1234 + c);
      std::uniform_real_distribution<double> u(0, 1);
      std::vector<double> ms;
      std::map<std::string, std::map<int, int64_t>> seen;
      while (std::chrono::steady_clock::now() < until) {
        const Kind& k = u(rng) >= bad_fraction ? kinds[0] : kinds[1 + rng() % (kinds.size() - 1)];
        const auto s0 = std::chrono::steady_clock::now();
        const auto res = cli.Post("/v1/grasp", k.body, "application/octet-stream");
        const double dt = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s0).count();
        const int status = res ? res->status : -1;
        ++seen[k.name][status];
        if (status != k.want) ++unexpected;
        if (status == 200 && k.want == 200) ms.push_back(dt);
      }
      std::lock_guard<std::mutex> lock(mu);
      good_ms.insert(good_ms.end(), ms.begin(), ms.end());
      for (const auto& [kind, by] : seen)
        for (const auto& [status, n] : by) answers[kind][status] += n;
    });
  for (auto& t : threads) t.join();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::sort(good_ms.begin(), good_ms.end());
  auto pct = [&](double p) { return good_ms.empty() ? 0.0 : good_ms[std::min(good_ms.size() - 1, size_t(p * good_ms.size()))]; };
  int64_t total = 0;
  nlohmann::json by_kind = nlohmann::json::object();
  for (const auto& [kind, by] : answers)
    for (const auto& [status, n] : by) {
      by_kind[kind][std::to_string(status)] = n;
      total += n;
    }
  const nlohmann::json out = {{"clients", clients},
                              {"seconds", wall},
                              {"requests", total},
                              {"requests_per_s", total / wall},
                              {"good_per_s", good_ms.size() / wall},
                              {"p50_ms", pct(0.50)},
                              {"p99_ms", pct(0.99)},
                              {"max_ms", good_ms.empty() ? 0.0 : good_ms.back()},
                              {"answers", by_kind},
                              {"unexpected", unexpected.load()}};
  std::printf("%s\n", out.dump(1).c_str());
  return unexpected.load() == 0 ? 0 : 2;
}
