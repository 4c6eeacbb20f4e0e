#include "graspvs/train/launch.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <thread>
#include <utility>

#include "graspvs/common/error.h"

extern char** environ;

namespace graspvs {

namespace {

int EnvInt(const char* name, int fallback, int lo, int hi) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(v, &end, 10);
  if (errno || *end || x < lo || x > hi)
    throw OptionError(std::string("environment variable ") + name + "='" + v + "': expected an integer in [" +
                      std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(x);
}

// A TCP port free on this machine now (the kernel's pick); the store binds it a moment later.
int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw Error(std::string("--nproc: cannot open a socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    ::close(fd);
    throw Error(std::string("--nproc: cannot find a free port: ") + std::strerror(errno));
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

std::string Describe(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("was killed by signal ") + std::to_string(WTERMSIG(status)) +
                                  " (" + strsignal(WTERMSIG(status)) + ")";
  return "stopped";
}

volatile sig_atomic_t forwarded_signal = 0;
void OnSignal(int sig) { forwarded_signal = sig; }

}  // namespace

WorldEnv WorldEnv::FromEnvironment() {
  WorldEnv e;
  e.world_size = EnvInt("WORLD_SIZE", 1, 1, 1 << 16);
  if (e.world_size > 1 && !std::getenv("RANK"))
    throw OptionError("environment variable WORLD_SIZE=" + std::to_string(e.world_size) +
                      " but RANK is not set (the torchrun convention: MASTER_ADDR, MASTER_PORT, WORLD_SIZE, RANK)");
  e.rank = EnvInt("RANK", 0, 0, e.world_size - 1);
  e.local_rank = EnvInt("LOCAL_RANK", e.rank, 0, 1 << 16);
  e.master_port = EnvInt("MASTER_PORT", e.master_port, 1, 65535);
  if (const char* a = std::getenv("MASTER_ADDR"); a && *a) e.master_addr = a;
  return e;
}

void RunWorkers(int nproc, const std::vector<std::string>& args, double grace_seconds,
                const std::string& after_failure) {
  if (nproc < 1) throw OptionError("--nproc must be at least 1, got " + std::to_string(nproc));
  if (WorldEnv::FromEnvironment().distributed())
    throw OptionError("--nproc inside a data-parallel world (WORLD_SIZE is set): give one or the other");
  const std::string port = std::to_string(FreePort());
  std::vector<pid_t> pids;
  struct sigaction sa{}, old_int{}, old_term{};
  sa.sa_handler = OnSignal;
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  // argv and each rank's environment are built before fork: the child only calls execve.
  std::vector<std::string> argv_s = {"graspvs"};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  for (int r = 0; r < nproc; ++r) {
    const std::vector<std::pair<std::string, std::string>> world = {
        {"MASTER_ADDR", "127.0.0.1"}, {"MASTER_PORT", port}, {"WORLD_SIZE", std::to_string(nproc)},
        {"RANK", std::to_string(r)}, {"LOCAL_RANK", std::to_string(r)}};
    std::vector<std::string> env_s;
    for (char** e = environ; *e; ++e) {
      const std::string kv = *e;
      bool replaced = false;
      for (const auto& [k, v] : world) replaced = replaced || kv.rfind(k + "=", 0) == 0;
      if (!replaced) env_s.push_back(kv);
    }
    for (const auto& [k, v] : world) env_s.push_back(k + "=" + v);
    std::vector<char*> envp;
    for (std::string& kv : env_s) envp.push_back(kv.data());
    envp.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) throw Error(std::string("--nproc: fork failed: ") + std::strerror(errno));
    if (pid == 0) {
      ::execve("/proc/self/exe", argv.data(), envp.data());
      static const char msg[] = "graspvs: error: --nproc: cannot start a worker\n";
      (void)!::write(2, msg, sizeof msg - 1);
      ::_exit(127);
    }
    pids.push_back(pid);
  }
  // Watch: the first failure starts the grace period, after which the rest are terminated.
  using Clock = std::chrono::steady_clock;
  int failed_rank = -1, failed_status = 0, running = nproc;
  Clock::time_point deadline{};
  bool terminated = false;
  while (running > 0) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      for (int r = 0; r < nproc; ++r)
        if (pids[r] == pid) {
          pids[r] = -1;
          --running;
          const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
          if (ok) continue;
          if (failed_rank < 0)
            deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(grace_seconds));
          // The rank to name is the cause: a rank killed by a signal, not one that exited because
          // it lost the others (both can be reaped in the same watch interval, either order).
          if (failed_rank < 0 || (WIFEXITED(failed_status) && WIFSIGNALED(status))) {
            failed_rank = r;
            failed_status = status;
          }
        }
      continue;
    }
    if (forwarded_signal && !terminated) {
      for (pid_t p : pids)
        if (p > 0) ::kill(p, forwarded_signal);
      terminated = true;
    }
    if (failed_rank >= 0 && !terminated && Clock::now() > deadline) {
      for (pid_t p : pids)
        if (p > 0) ::kill(p, SIGTERM);
      terminated = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // a watcher, not a spinner
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  if (forwarded_signal) throw Error(std::string("--nproc: stopped by ") + strsignal(forwarded_signal));
  if (failed_rank >= 0)
    throw Error("--nproc " + std::to_string(nproc) + ": rank " + std::to_string(failed_rank) + " " +
                Describe(failed_status) + " (its message is above); the other ranks were stopped. " + after_failure);
}

std::vector<std::string> OwnArgsWithout(const std::string& option) {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> all;
  for (std::string a; std::getline(in, a, '\0');) all.push_back(a);
  std::vector<std::string> out;
  for (size_t i = 1; i < all.size(); ++i) {
    if (all[i] == option) {
      ++i;  // and its value
      continue;
    }
    if (all[i].rfind(option + "=", 0) == 0) continue;
    out.push_back(all[i]);
  }
  return out;
}

}  // namespace graspvs
