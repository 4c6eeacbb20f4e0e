#include <signal.h>

#include <cstdio>
#include <thread>

#include "commands.h"
#include "graspvs/serve/http_service.h"

namespace graspvs::app {

void RegisterServe(CLI::App& root) {
  auto* cmd = root.add_subcommand("serve", "serve the grasp and VS models over HTTP (docs/serve.md)");
  static std::string grasp_checkpoint, vs_checkpoint;
  static ServeOptions o;
  static bool json = false;
  cmd->add_option("--grasp-checkpoint", grasp_checkpoint, "grasp checkpoint or run folder (POST /v1/grasp)");
  cmd->add_option("--vs-checkpoint", vs_checkpoint, "VS checkpoint or run folder (POST /v1/servo)");
  cmd->add_option("--host", o.host, "address to listen on")->capture_default_str();
  cmd->add_option("--port", o.port, "port (0: any free one, printed)")->capture_default_str();
  cmd->add_option("--workers", o.workers, "model instances: requests predicted at once")->capture_default_str();
  cmd->add_option("--max-concurrent", o.max_concurrent, "connections served at once")->capture_default_str();
  cmd->add_option("--max-body-bytes", o.max_body_bytes, "larger request bodies get 413")->capture_default_str();
  cmd->add_option("--image-pixels", o.max_image_pixels, "larger images get 413")->capture_default_str();
  cmd->add_option("--timeout", o.timeout_s, "connection read/write timeout and longest wait for a model, s")
      ->capture_default_str();
  cmd->add_flag("--json", json, "once listening, print one JSON object (url, port, workers, checkpoints) "
                "instead of the bare port");
  cmd->callback([] {
    // SIGTERM and SIGINT are taken by one thread (blocked in every other, which inherit the
    // mask): it stops the server, which lets the requests in flight finish.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGTERM);
    sigaddset(&stop_signals, SIGINT);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    HttpService service(grasp_checkpoint, vs_checkpoint, o);
    const int port = service.BindToPort();
    const std::string url = "http://" + o.host + ":" + std::to_string(port);
    std::fprintf(stderr, "graspvs serve: listening on %s (%d workers); SIGTERM stops\n", url.c_str(), o.workers);
    // The port, for scripts that asked for any (--port 0); with --json, the CLI contract's one
    // object, printed when the server is ready (nothing more goes to stdout).
    if (json) {
      PrintJson({{"url", url},
                 {"host", o.host},
                 {"port", port},
                 {"workers", o.workers},
                 {"grasp_checkpoint", grasp_checkpoint},
                 {"vs_checkpoint", vs_checkpoint}});
    } else {
      std::printf("%d\n", port);
    }
    std::fflush(stdout);
    std::thread waiter([&] {
      int sig = 0;
      sigwait(&stop_signals, &sig);
      std::fprintf(stderr, "graspvs serve: signal %d, finishing the requests in flight\n", sig);
      service.Stop();
    });
    service.Run();
    // Run() also returns when the listening socket fails: wake the waiter so it can be joined.
    pthread_kill(waiter.native_handle(), SIGTERM);
    waiter.join();
  });
}

}  // namespace graspvs::app
