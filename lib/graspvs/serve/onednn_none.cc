// Stands in for onednn.cc in a build configured with -DGRASPVS_WITH_ONEDNN=OFF (see onednn.h):
// there is no oneDNN, Context::Create() says so with nullptr, and ConvChain runs LibTorch's ops.
#include "graspvs/serve/onednn.h"

#include <stdexcept>
#include <utility>

namespace graspvs::onednn {

struct Context::Impl {};
struct Plan::Impl {};

std::string Version() { return ""; }

Context::Context(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Context::~Context() = default;
std::unique_ptr<Context> Context::Create() { return nullptr; }

Plan::Plan(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Plan::~Plan() = default;

std::unique_ptr<Plan> Plan::Build(Context&, const std::vector<Conv>&, int, bool, const Shape&, std::string* why) {
  if (why) *why = "built without oneDNN";
  return nullptr;
}

void Plan::Run(const float*, float*) { throw std::logic_error("oneDNN: built without it, there is no plan to run"); }

const std::string& Plan::description() const {
  static const std::string none;
  return none;
}

}  // namespace graspvs::onednn
