#include "graspvs/models/grasp_net.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "graspvs/models/catalog.h"

namespace graspvs {
namespace {

TEST(GraspNet, ArchitectureAndParameterCount) {
  GraspNet net = GraspModels().Build("grasp_cnn", ModelOptions{});
  EXPECT_EQ(net->FlattenSize(), 4608);  // the paper's flatten: conv4 unpadded gives 6x6x128
  // conv 896 + 47,396 + 141,792 + 110,720; BN 64 + 328 + 192; FC 1,179,904 + 65,792 + 1,285.
  EXPECT_EQ(CountTrainable(*net), 1548369);
  EXPECT_EQ(TrainableParameterCounts().at("grasp"), 1548369);
  EXPECT_EQ(PaperParameterCount("grasp"), 1548569);
  net->eval();
  torch::NoGradGuard g;
  const auto y = net->forward(torch::randn({2, 3, 224, 224}));
  EXPECT_EQ(y.sizes(), (std::vector<int64_t>{2, 5}));
  EXPECT_TRUE(torch::isfinite(y).all().item<bool>());
  // A smaller input works too (flatten follows the input size).
  ModelOptions small;
  small.input_size = 64;
  GraspNet s = GraspModels().Build("grasp_cnn", small);
  EXPECT_EQ(s->FlattenSize(), 128);
  EXPECT_THROW(GraspModels().Build("nope", ModelOptions{}), OptionError);
}

}  // namespace
}  // namespace graspvs
