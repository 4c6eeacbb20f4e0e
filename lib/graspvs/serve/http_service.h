// `graspvs serve`: the trained models behind an HTTP/1.1 service (Debian's cpp-httplib), loaded
// once. POST /v1/grasp (an image body -> predict's JSON), POST /v1/servo (multipart desired and
// current -> the camera velocity), GET /v1/models, /healthz and /metrics (Prometheus text).
// Every limit has a default and past it the answer is a JSON error with a 4xx or 503 status.
// No LibTorch in this header.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace graspvs {

struct ServeOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                        // 0: any free port (BindToPort says which)
  int workers = 2;                        // model instances: requests predicted at once
  int max_concurrent = 16;                // connections served at once; more wait to be accepted
  int64_t max_body_bytes = 20 << 20;      // larger bodies: 413
  int64_t max_image_pixels = 50'000'000;  // larger images: 413, checked from the header
  double timeout_s = 10;                  // read and write timeout of a connection, and the
                                          // longest wait for a free model (then 503)
  std::string Validate() const;           // "" or "--<option> ..."
};

class HttpService {
 public:
  // Loads the grasp model (and the VS model when `vs_checkpoint` is not empty), `workers`
  // instances each; throws what FromCheckpoint throws.
  HttpService(const std::string& grasp_checkpoint, const std::string& vs_checkpoint, const ServeOptions& o);
  ~HttpService();
  // Binds host:port; returns the port (useful with port 0). Throws Error when it cannot.
  int BindToPort();
  // Serves until Stop(): in-flight requests finish, then it returns.
  void Run();
  void Stop();  // from any thread
  std::string MetricsText() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace graspvs
