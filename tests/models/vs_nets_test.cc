#include "graspvs/models/vs_nets.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "graspvs/models/catalog.h"
#include "graspvs/models/grasp_net.h"

namespace graspvs {
namespace {

TEST(VsNets, Model1DirectRegression) {
  auto net = VsModels().Build("vs1", VsNetOptions{});
  auto* direct = dynamic_cast<VsDirectImpl*>(net.get());
  ASSERT_NE(direct, nullptr);
  EXPECT_EQ(direct->FlattenSize(), 4608);  // 9 x 4 x 128 at 640x360
  // conv1 sees 6 channels (1,760 + BN 64); the rest is the grasp CNN's trunk; 6 outputs (1,542).
  EXPECT_EQ(CountTrainable(*net), 1549490);
  EXPECT_EQ(TrainableParameterCounts().at("vs1"), 1549490);
  // The paper's count is 200 above ours, exactly as for the grasp CNN (docs/models.md).
  EXPECT_EQ(PaperParameterCount("vs1") - 1549490,
            PaperParameterCount("grasp") - TrainableParameterCounts().at("grasp"));
  net->eval();
  torch::NoGradGuard g;
  const auto d = torch::randn({2, 3, 360, 640}), c = torch::randn({2, 3, 360, 640});
  const auto v = net->forward(d, c);
  EXPECT_EQ(v.sizes(), (std::vector<int64_t>{2, 6}));
  EXPECT_TRUE(torch::isfinite(v).all().item<bool>());
  EXPECT_FALSE(torch::allclose(v, net->forward(c, d)));  // the order of the pair matters
}

}  // namespace
}  // namespace graspvs
