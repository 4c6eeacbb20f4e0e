#include "graspvs/train/data_parallel.h"

#include <spdlog/spdlog.h>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <sstream>

#include "graspvs/common/error.h"
#include "graspvs/common/rng.h"

namespace graspvs {

struct DataParallel::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
  double timeout_seconds = 0;
  int rank = 0;
  double sync_seconds = 0;

  // A collective that fails (a rank died, or stopped answering) is the run's end: one message.
  void AllReduce(torch::Tensor& t) {
    std::vector<torch::Tensor> ts = {t};
    const auto t0 = std::chrono::steady_clock::now();
    try {
      group->allreduce(ts)->wait();
    } catch (const std::exception& e) {
      throw Error(Lost(e.what()));
    }
    sync_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  std::string Lost(const std::string& what) const {
    std::string first = what.substr(0, what.find('\n'));
    return "data-parallel rank " + std::to_string(rank) +
           ": lost the other ranks (one died or did not answer within " +
           std::to_string(static_cast<int>(timeout_seconds)) + " s): " + first;
  }
};

namespace {

std::string FirstDifference(const std::string& a, const std::string& b) {
  std::istringstream ia(a), ib(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ea = !std::getline(ia, la), eb = !std::getline(ib, lb);
    if (ea && eb) return "";
    if (ea || eb || la != lb)
      return "line " + std::to_string(line) + ": rank 0 has '" + (ea ? "" : la) + "', this rank '" + (eb ? "" : lb) + "'";
  }
}

}  // namespace

DataParallel::DataParallel(const WorldEnv& env, const std::string& fingerprint, double timeout_seconds)
    : impl_(std::make_unique<Impl>()), rank_(env.rank), world_size_(env.world_size) {
  if (!(timeout_seconds > 0)) throw OptionError("the data-parallel timeout must be positive");
  impl_->timeout_seconds = timeout_seconds;
  impl_->rank = env.rank;
  const auto timeout = std::chrono::milliseconds(static_cast<int64_t>(timeout_seconds * 1000));
  const std::string where = env.master_addr + ":" + std::to_string(env.master_port);
  try {
    c10d::TCPStoreOptions o;
    o.port = static_cast<std::uint16_t>(env.master_port);
    o.isServer = env.rank == 0;
    o.numWorkers = static_cast<std::size_t>(env.world_size);
    o.waitWorkers = true;
    o.timeout = timeout;
    impl_->store = c10::make_intrusive<c10d::TCPStore>(env.master_addr, o);
  } catch (const std::exception& e) {
    throw Error("data-parallel rank " + std::to_string(env.rank) + " of " + std::to_string(env.world_size) +
                ": the world did not meet at " + where + " within " + std::to_string(static_cast<int>(timeout_seconds)) +
                " s (MASTER_ADDR, MASTER_PORT, WORLD_SIZE): " + std::string(e.what()).substr(0, 200));
  }
  // Same config on every rank, before anything trains: rank 0 publishes its own and gives the verdict.
  auto& store = *impl_->store;
  auto bytes = [](const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); };
  auto text = [](const std::vector<uint8_t>& b) { return std::string(b.begin(), b.end()); };
  try {
    if (env.rank == 0) {
      store.set("graspvs/config", bytes(fingerprint));
      std::string verdict = "ok";
      for (int r = 1; r < env.world_size; ++r) {
        const std::string answer = text(store.get("graspvs/check/" + std::to_string(r)));
        if (answer != "ok" && verdict == "ok") verdict = "rank " + std::to_string(r) + "'s config differs from rank 0's (" + answer + ")";
      }
      store.set("graspvs/verdict", bytes(verdict));
      if (verdict != "ok") {
        // The store lives in this process: keep it up until every rank has read the verdict, or
        // a rank would see a reset connection instead of the line that differs.
        std::vector<std::string> seen;
        for (int r = 1; r < env.world_size; ++r) seen.push_back("graspvs/seen/" + std::to_string(r));
        try {
          store.wait(seen, std::min(timeout, std::chrono::milliseconds(10000)));
        } catch (const std::exception&) {
          // A rank that is gone cannot read it; the refusal below is the message either way.
        }
        throw Error("data-parallel: refused to start: " + verdict);
      }
    } else {
      const std::string diff = FirstDifference(text(store.get("graspvs/config")), fingerprint);
      store.set("graspvs/check/" + std::to_string(env.rank), bytes(diff.empty() ? "ok" : diff));
      const std::string verdict = text(store.get("graspvs/verdict"));
      store.set("graspvs/seen/" + std::to_string(env.rank), bytes("1"));
      if (verdict != "ok") throw Error("data-parallel: refused to start: " + verdict);
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(impl_->Lost(e.what()));
  }
  auto options = c10d::ProcessGroupGloo::Options::create(timeout);
  const char* ifname = std::getenv("GLOO_SOCKET_IFNAME");  // PyTorch's variable for the interface
  if (ifname && *ifname)
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
  else if (env.master_addr == "127.0.0.1" || env.master_addr == "localhost")
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
  else
    options->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
  try {
    impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, env.rank, env.world_size, options);
  } catch (const std::exception& e) {
    throw Error(impl_->Lost(e.what()));
  }
  spdlog::info("data-parallel: rank {} of {} (local rank {}), met at {}", env.rank, env.world_size, env.local_rank, where);
}

DataParallel::~DataParallel() = default;

double DataParallel::AllReduceGradients(torch::nn::Module& model, double loss) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> params = model.parameters();
  std::vector<torch::Tensor> flat;
  flat.reserve(params.size() + 1);
  for (torch::Tensor& p : params) {
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    flat.push_back(p.grad().reshape(-1));
  }
  flat.push_back(torch::full({1}, loss));
  torch::Tensor buffer = torch::cat(flat);
  impl_->AllReduce(buffer);
  int64_t offset = 0;
  for (torch::Tensor& p : params) {
    const int64_t n = p.numel();
    p.mutable_grad().copy_(buffer.narrow(0, offset, n).view(p.sizes()));
    offset += n;
  }
  return buffer[offset].item<double>();
}

void DataParallel::AllReduceInPlace(torch::Tensor& t) {
  TORCH_CHECK(t.is_contiguous(), "AllReduceInPlace: a contiguous tensor is expected");
  impl_->AllReduce(t);
}

double DataParallel::TakeSyncSeconds() {
  const double s = impl_->sync_seconds;
  impl_->sync_seconds = 0;
  return s;
}

RankShare::RankShare(DataParallel* dp, int batch_size, uint64_t seed, Precision precision, const torch::Device& device)
    : dp_(dp), batch_size_(batch_size), seed_(seed), precision_(precision), device_(device) {
  if (dp_) all_reduce_ = [this](torch::Tensor& t) { dp_->AllReduceInPlace(t); };
}

void RankShare::BeginEpoch(const std::vector<int64_t>& order, int epoch) {
  plan_ = PlanShard(order, batch_size_, dp_ ? dp_->rank() : 0, dp_ ? dp_->world_size() : 1);
  dropout_seed_ = Rng::Derive(seed_ ^ 0xD5A2u, static_cast<uint64_t>(epoch));
}

torch::Tensor RankShare::Forward(int64_t b, const std::vector<int64_t>& samples,
                                 const std::function<torch::Tensor()>& forward) {
  BatchScope scope;
  if (dp_) scope.all_reduce_sum = &all_reduce_;
  scope.counted = plan_.counted.at(b);
  for (int64_t id : samples) scope.dropout_keys.push_back(Rng::Derive(dropout_seed_, static_cast<uint64_t>(id)));
  const BatchScopeGuard guard(&scope);
  const PrecisionGuard precision(precision_, device_.is_cuda());
  return forward().to(torch::kFloat);
}

torch::Tensor RankShare::Loss(int64_t b, const torch::Tensor& pred,
                              const std::function<torch::Tensor(int64_t)>& loss_of) const {
  const int counted = plan_.counted.at(b), global = plan_.global.at(b);
  if (counted == 0) return pred.sum() * 0;  // only pads this batch: no loss, every collective
  const torch::Tensor loss = loss_of(counted);
  return counted < global ? loss * (static_cast<double>(counted) / global) : loss;
}

}  // namespace graspvs
