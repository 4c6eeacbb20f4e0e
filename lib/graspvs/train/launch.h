// Data-parallel training's processes, without LibTorch: the torchrun environment a worker reads
// (MASTER_ADDR, MASTER_PORT, WORLD_SIZE, RANK, LOCAL_RANK), and `graspvs train --nproc N`'s
// launcher, which starts N workers on this machine and watches them.
#pragma once

#include <string>
#include <vector>

namespace graspvs {

struct WorldEnv {
  int rank = 0;
  int world_size = 1;
  int local_rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  bool distributed() const { return world_size > 1; }
  // From the environment; none set: one process. A value that is not a number in range, or a
  // world without RANK: an OptionError naming the variable.
  static WorldEnv FromEnvironment();
};

// Runs this program (/proc/self/exe) with `args` (its arguments, --nproc removed) as ranks
// 0..nproc-1 of one world on this machine (MASTER_ADDR 127.0.0.1, a free MASTER_PORT) and waits
// for all. When one fails, the others get `grace_seconds` to stop on their own (their next
// collective fails) and are then terminated. Throws an Error naming the first rank that failed
// and how, then `after_failure` (what the user can do); SIGINT and SIGTERM to the launcher reach
// every worker.
void RunWorkers(int nproc, const std::vector<std::string>& args, double grace_seconds = 10,
                const std::string& after_failure =
                    "A run that saved a checkpoint continues with --resume RUN (with any --nproc)");

// This process's arguments (/proc/self/cmdline, the program name dropped) without `option` and
// its value ("--nproc 2" or "--nproc=2"): what each worker of RunWorkers is given.
std::vector<std::string> OwnArgsWithout(const std::string& option);

}  // namespace graspvs
