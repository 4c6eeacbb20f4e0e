#include "graspvs/serve/http_service.h"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <sstream>
#include <vector>

#include "graspvs/common/error.h"
#include "graspvs/data/image_io.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/serve/vs_predictor.h"
#include "graspvs/serve/window.h"

namespace graspvs {

std::string ServeOptions::Validate() const {
  if (host.empty()) return "--host must not be empty";
  if (port < 0 || port > 65535) return "--port must be in [0, 65535]";
  if (workers < 1 || workers > 64) return "--workers must be in [1, 64]";
  if (max_concurrent < workers || max_concurrent > 1024) return "--max-concurrent must be in [--workers, 1024]";
  if (max_body_bytes < 1024 || max_body_bytes > (int64_t{1} << 31)) return "--max-body-bytes must be in [1024, 2^31]";
  if (max_image_pixels < 1) return "--max-image-pixels must be >= 1";
  if (!(timeout_s > 0 && timeout_s <= 3600)) return "--timeout must be in (0, 3600] s";
  return "";
}

namespace {

using Clock = std::chrono::steady_clock;

// N model instances, each used by one request at a time.
template <typename T>
class Pool {
 public:
  void Add(T t) { items_.push_back(std::make_unique<T>(std::move(t))), free_.push_back(items_.back().get()); }
  bool empty() const { return items_.empty(); }
  T& front() { return *items_.front(); }
  // nullptr when none frees up within `timeout_s`.
  T* Acquire(double timeout_s) {
    std::unique_lock<std::mutex> lock(mu_);
    if (!cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return !free_.empty(); })) return nullptr;
    T* t = free_.back();
    free_.pop_back();
    return t;
  }
  void Release(T* t) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      free_.push_back(t);
    }
    cv_.notify_one();
  }

 private:
  std::vector<std::unique_ptr<T>> items_;
  std::vector<T*> free_;
  std::mutex mu_;
  std::condition_variable cv_;
};

// An error answer: the status and {"error": kind, "message": ...}.
struct HttpError {
  int status;
  std::string kind, message;
};

// Latency buckets (seconds) of the /metrics histogram.
constexpr std::array<double, 11> kBuckets{0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 5};

struct Metrics {
  std::mutex mu;
  std::map<std::pair<std::string, int>, int64_t> requests;  // (endpoint, status)
  std::map<std::string, int64_t> errors;                     // kind
  struct Histogram {
    std::array<int64_t, kBuckets.size()> le{};
    int64_t count = 0;
    double sum = 0;
  };
  std::map<std::string, Histogram> latency;  // endpoint

  void Record(const std::string& endpoint, int status, const std::string& error_kind, double seconds) {
    std::lock_guard<std::mutex> lock(mu);
    ++requests[{endpoint, status}];
    if (!error_kind.empty()) ++errors[error_kind];
    Histogram& h = latency[endpoint];
    for (size_t b = 0; b < kBuckets.size(); ++b) h.le[b] += seconds <= kBuckets[b];
    ++h.count;
    h.sum += seconds;
  }
  std::string Text() {
    std::lock_guard<std::mutex> lock(mu);
    std::ostringstream o;
    o << "# HELP graspvs_requests_total Requests answered, by endpoint and HTTP status.\n"
         "# TYPE graspvs_requests_total counter\n";
    for (const auto& [k, n] : requests)
      o << "graspvs_requests_total{endpoint=\"" << k.first << "\",status=\"" << k.second << "\"} " << n << "\n";
    o << "# HELP graspvs_errors_total Requests refused or failed, by kind.\n# TYPE graspvs_errors_total counter\n";
    for (const auto& [k, n] : errors) o << "graspvs_errors_total{kind=\"" << k << "\"} " << n << "\n";
    o << "# HELP graspvs_request_seconds Time from the request read to the answer.\n"
         "# TYPE graspvs_request_seconds histogram\n";
    for (const auto& [e, h] : latency) {
      for (size_t b = 0; b < kBuckets.size(); ++b)
        o << "graspvs_request_seconds_bucket{endpoint=\"" << e << "\",le=\"" << kBuckets[b] << "\"} " << h.le[b] << "\n";
      o << "graspvs_request_seconds_bucket{endpoint=\"" << e << "\",le=\"+Inf\"} " << h.count << "\n";
      o << "graspvs_request_seconds_sum{endpoint=\"" << e << "\"} " << h.sum << "\n";
      o << "graspvs_request_seconds_count{endpoint=\"" << e << "\"} " << h.count << "\n";
    }
    return o.str();
  }
};

// The request with its body read through `read` into body (or into files, for multipart/form-data).
// The POST routes take a content reader so that httplib does not parse the body itself: it caps
// application/x-www-form-urlencoded bodies, what `curl --data-binary` sends unless told otherwise,
// at 8,192 bytes and answers 413 (in the compiled library, so the cap cannot be raised).
// False when the read failed; httplib has then set the status (413 over the body limit, 400).
bool ReadBody(const httplib::Request& req, const httplib::ContentReader& read, httplib::Request* out) {
  *out = req;
  if (req.is_multipart_form_data()) {
    httplib::MultipartFormData* part = nullptr;
    return read(
        [&](const httplib::MultipartFormData& f) {
          part = &out->files.emplace(f.name, f)->second;
          return true;
        },
        [&](const char* data, size_t n) {
          part->content.append(data, n);
          return true;
        });
  }
  return read([&](const char* data, size_t n) {
    out->body.append(data, n);
    return true;
  });
}

void SetJson(httplib::Response& res, int status, const nlohmann::json& j) {
  res.status = status;
  res.set_content(j.dump() + "\n", "application/json");
}

}  // namespace

struct HttpService::Impl {
  ServeOptions o;
  httplib::Server server;
  Pool<GraspPredictor> grasp;
  Pool<VsPredictor> vs;
  Metrics metrics;
  nlohmann::json models;

  // The image of a request part: 413 past the pixel limit (from the header, before decoding),
  // 400 when it is not an image.
  cv::Mat Image(const std::string& bytes, const std::string& what, const DecodeRegion& region = {}) const {
    int w = 0, h = 0;
    if (ImageHeaderSize(bytes, &w, &h) && static_cast<int64_t>(w) * h > o.max_image_pixels)
      throw HttpError{413, "too_large", what + ": " + std::to_string(w) + " x " + std::to_string(h) +
                                            " pixels is over the limit of " + std::to_string(o.max_image_pixels)};
    try {
      cv::Mat img = DecodeImage(bytes, what, region);
      if (static_cast<int64_t>(img.cols) * img.rows > o.max_image_pixels)
        throw HttpError{413, "too_large", what + ": over the limit of " + std::to_string(o.max_image_pixels) + " pixels"};
      return img;
    } catch (const DataError& e) {
      throw HttpError{400, "bad_image", e.what()};
    }
  }
  std::string Part(const httplib::Request& req, const std::string& name) const {
    if (!req.has_file(name))
      throw HttpError{400, "bad_request", "a multipart/form-data body with the images '" + name + "' and the other"};
    return req.get_file_value(name).content;
  }

  // Runs `body` on a free model, times it and counts it; errors become JSON answers.
  template <typename T, typename F>
  void Serve(const std::string& endpoint, Pool<T>* pool, const httplib::Request& req, httplib::Response& res, F body) {
    const auto t0 = Clock::now();
    std::string kind;
    try {
      if (pool && pool->empty())
        throw HttpError{404, "no_model", endpoint + ": no model loaded for it (graspvs serve --vs-checkpoint RUN)"};
      struct Back {
        Pool<T>* p;
        T* m;
        ~Back() { if (p && m) p->Release(m); }
      } back{pool, nullptr};
      // The body decodes its input first and takes a model instance only for the forward pass,
      // so decoding (6 ms for a 640x480 PNG) runs in every connection's thread at once.
      auto take = [&]() -> T* {
        if (!(back.m = pool->Acquire(o.timeout_s)))
          throw HttpError{503, "busy", "every model instance stayed busy for " + std::to_string(o.timeout_s) + " s"};
        return back.m;
      };
      nlohmann::json j = body(take);
      j["ms"] = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      SetJson(res, 200, j);
    } catch (const HttpError& e) {
      kind = e.kind;
      SetJson(res, e.status, {{"error", e.kind}, {"message", e.message}});
    } catch (const DataError& e) {
      kind = "bad_input";
      SetJson(res, 400, {{"error", kind}, {"message", e.what()}});
    } catch (const std::exception& e) {  // a bug, or a model that gave a non-finite answer
      kind = "internal";
      SetJson(res, 500, {{"error", kind}, {"message", e.what()}});
    }
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    metrics.Record(endpoint, res.status, kind, s);
    spdlog::info("{} {} {} {} B in, {:.2f} ms{}", req.method, req.path, res.status, req.body.size(), 1000 * s,
                 kind.empty() ? "" : " (" + kind + ")");
  }
};

HttpService::HttpService(const std::string& grasp_checkpoint, const std::string& vs_checkpoint, const ServeOptions& o)
    : impl_(std::make_unique<Impl>()) {
  if (const std::string why = o.Validate(); !why.empty()) throw OptionError(why);
  Impl& m = *impl_;
  m.o = o;
  if (grasp_checkpoint.empty() && vs_checkpoint.empty())
    throw OptionError("give --grasp-checkpoint RUN, --vs-checkpoint RUN or both");
  for (int w = 0; w < o.workers; ++w) {
    if (!grasp_checkpoint.empty()) m.grasp.Add(GraspPredictor::FromCheckpoint(grasp_checkpoint));
    if (!vs_checkpoint.empty()) m.vs.Add(VsPredictor::FromCheckpoint(vs_checkpoint));
  }
  m.models = nlohmann::json::object();
  if (!m.grasp.empty()) {
    GraspPredictor& g = m.grasp.front();
    m.models["grasp"] = {{"checkpoint", g.checkpoint()}, {"parameters", g.parameters()},
                         {"input", std::to_string(g.crop().out_size) + "x" + std::to_string(g.crop().out_size)},
                         {"window_px", g.crop().window}, {"test_time_views", g.test_time().Views()},
                         {"members", g.members()},
                         {"instances", o.workers}};
  }
  if (!m.vs.empty()) {
    VsPredictor& v = m.vs.front();
    m.models["vs"] = {{"checkpoint", v.checkpoint()}, {"model", v.name()}, {"parameters", v.parameters()},
                      {"input", std::to_string(v.options().width) + "x" + std::to_string(v.options().height)},
                      {"units", "m/s, rad/s (current camera frame)"}, {"instances", o.workers}};
  }

  httplib::Server& s = m.server;
  s.new_task_queue = [n = o.max_concurrent] { return new httplib::ThreadPool(n); };
  s.set_payload_max_length(static_cast<size_t>(o.max_body_bytes));
  s.set_tcp_nodelay(true);  // small answers go out at once, not after the peer's delayed ACK (~40 ms)
  s.set_read_timeout(std::chrono::duration<double>(o.timeout_s));
  s.set_write_timeout(std::chrono::duration<double>(o.timeout_s));
  s.Post("/v1/grasp", [&m](const httplib::Request& raw, httplib::Response& res, const httplib::ContentReader& read) {
    httplib::Request req;
    if (!ReadBody(raw, read, &req)) return;
    m.Serve("/v1/grasp", &m.grasp, req, res, [&](auto take) {
      // Only the window Predict reads is unfiltered and colour-converted (png_decode.h).
      const cv::Mat img = m.Image(req.is_multipart_form_data() ? m.Part(req, "image") : req.body, "the image",
                                  [&crop = m.grasp.front().crop()](int w, int h) {
                                    return CentredWindow(w, h, crop).Rect();
                                  });
      return nlohmann::json{{"rect", GraspRectJson(take()->Predict(img))}};
    });
  });
  s.Post("/v1/servo", [&m](const httplib::Request& raw, httplib::Response& res, const httplib::ContentReader& read) {
    httplib::Request req;
    if (!ReadBody(raw, read, &req)) return;
    m.Serve("/v1/servo", &m.vs, req, res, [&](auto take) {
      const cv::Mat desired = m.Image(m.Part(req, "desired"), "the desired image");
      const cv::Mat current = m.Image(m.Part(req, "current"), "the current image");
      return nlohmann::json{{"v", take()->Predict(desired, current)}, {"units", "m/s, rad/s (current camera frame)"}};
    });
  });
  s.Get("/v1/models", [&m](const httplib::Request& req, httplib::Response& res) {
    m.Serve<GraspPredictor>("/v1/models", nullptr, req, res, [&](auto) { return m.models; });
  });
  s.Get("/healthz", [&m](const httplib::Request& req, httplib::Response& res) {
    m.Serve<GraspPredictor>("/healthz", nullptr, req, res, [](auto) { return nlohmann::json{{"status", "ok"}}; });
  });
  s.Get("/metrics", [&m](const httplib::Request&, httplib::Response& res) {
    res.set_content(m.metrics.Text(), "text/plain; version=0.0.4");
  });
  // What httplib answers itself (unknown path, body over the limit, bad request line): JSON too.
  // It calls this for every status >= 400, ours too: those already hold their JSON.
  s.set_error_handler([&m](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    const std::string kind = res.status == 404 ? "not_found" : res.status == 413 ? "too_large" : "bad_request";
    const std::string message = res.status == 413 ? "the body is over --max-body-bytes " + std::to_string(m.o.max_body_bytes)
                                                  : "HTTP " + std::to_string(res.status) + " for " + req.method + " " + req.path;
    SetJson(res, res.status, {{"error", kind}, {"message", message}});
    m.metrics.Record("other", res.status, kind, 0);
    spdlog::info("{} {} {} ({})", req.method, req.path, res.status, kind);
  });
}

HttpService::~HttpService() = default;

int HttpService::BindToPort() {
  Impl& m = *impl_;
  int port = m.o.port;
  if (port == 0) {
    port = m.server.bind_to_any_port(m.o.host);
  } else if (!m.server.bind_to_port(m.o.host, port)) {
    port = -1;
  }
  if (port < 0) throw Error("cannot listen on " + m.o.host + ":" + std::to_string(m.o.port) + " (in use, or not this machine's address)");
  return port;
}

void HttpService::Run() { impl_->server.listen_after_bind(); }
void HttpService::Stop() { impl_->server.stop(); }
std::string HttpService::MetricsText() const { return impl_->metrics.Text(); }

}  // namespace graspvs
