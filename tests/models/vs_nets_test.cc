#include "graspvs/models/vs_nets.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "graspvs/common/error.h"
#include "graspvs/models/catalog.h"
#include "graspvs/models/grasp_net.h"

namespace graspvs {
namespace {

// The trunk's layers up to conv3 with their batch norms, for c input channels.
int64_t EncoderParams(int c) { return (c * 9 * 32 + 32) + 64 + 47396 + 328 + 141792 + 192; }
// conv4 (c -> 128, 3x3), FC 4,608 -> 256, FC 256 -> 256, linear `outputs`.
int64_t DecoderParams(int c, int outputs) {
  return (c * 9 * 128 + 128) + 1179904 + 65792 + (256 * outputs + outputs);
}
// The gap between the paper's count and ours that each conv1..conv3 encoder carries (200,
// measured on the grasp CNN and Model 1; docs/models.md).
int64_t TrunkGap() { return PaperParameterCount("grasp") - TrainableParameterCounts().at("grasp"); }

struct Pair {
  torch::Tensor desired, current;
};
Pair RandomPair(int n, int w = 640, int h = 360) {
  return {torch::rand({n, 3, h, w}) * 2 - 1, torch::rand({n, 3, h, w}) * 2 - 1};
}

// Output shape, finiteness, and that swapping desired and current changes the answer.
void CheckForward(VsNetImpl& net, int w, int h) {
  net.eval();
  torch::NoGradGuard g;
  const Pair p = RandomPair(2, w, h);
  const auto v = net.forward(p.desired, p.current);
  EXPECT_EQ(v.sizes(), (std::vector<int64_t>{2, 6}));
  EXPECT_TRUE(torch::isfinite(v).all().item<bool>());
  EXPECT_GT(v.abs().max().item<double>(), 0.0);
  EXPECT_FALSE(torch::allclose(v, net.forward(p.current, p.desired)));  // the order of the pair matters
}

TEST(VsNets, Model1DirectRegression) {
  auto net = VsModels().Build("vs1", VsNetOptions{});
  auto* direct = dynamic_cast<VsDirectImpl*>(net.get());
  ASSERT_NE(direct, nullptr);
  EXPECT_EQ(direct->FlattenSize(), 4608);  // 9 x 4 x 128 at 640x360
  // conv1 sees 6 channels (1,760 + BN 64); the rest is the grasp CNN's trunk; 6 outputs (1,542).
  EXPECT_EQ(CountTrainable(*net), 1549490);
  EXPECT_EQ(CountTrainable(*net), EncoderParams(6) + DecoderParams(96, 6));
  EXPECT_EQ(TrainableParameterCounts().at("vs1"), 1549490);
  // The paper's count is 200 above ours, exactly as for the grasp CNN (docs/models.md).
  EXPECT_EQ(PaperParameterCount("vs1") - 1549490, TrunkGap());
  CheckForward(*net, 640, 360);
}

TEST(VsNets, Model2SharedEncoderTwoDecoders) {
  auto net = VsModels().Build("vs2", VsNetOptions{});
  auto* m = dynamic_cast<VsSharedEncoderImpl*>(net.get());
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->linear->FlattenSize(), 4608);
  EXPECT_EQ(m->angular->FlattenSize(), 4608);
  // One 6-channel encoder (191,532), two decoders with 3 outputs each (1,357,187 each).
  EXPECT_EQ(CountTrainable(*net), 2905906);
  EXPECT_EQ(CountTrainable(*net), EncoderParams(6) + 2 * DecoderParams(96, 3));
  EXPECT_EQ(TrainableParameterCounts().at("vs2"), 2905906);
  EXPECT_EQ(PaperParameterCount("vs2"), 2906106);
  EXPECT_EQ(PaperParameterCount("vs2") - 2905906, TrunkGap());  // one encoder, one gap
  CheckForward(*net, 640, 360);
  // v[0:3] is the linear decoder's, v[3:6] the angular one's, both on the shared features.
  torch::NoGradGuard g;
  const Pair p = RandomPair(1);
  const auto f = m->encoder->forward(torch::cat({p.desired, p.current}, 1));
  EXPECT_EQ(f.sizes(), (std::vector<int64_t>{1, 96, 11, 20}));
  const auto v = net->forward(p.desired, p.current);
  EXPECT_TRUE(torch::equal(v.slice(1, 0, 3), m->linear->forward(f)));
  EXPECT_TRUE(torch::equal(v.slice(1, 3, 6), m->angular->forward(f)));
}

TEST(VsNets, Model3TwoEncodersConcatenated) {
  auto net = VsModels().Build("vs3", VsNetOptions{});
  auto* m = dynamic_cast<VsTwoEncoderImpl*>(net.get());
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->decoder->FlattenSize(), 4608);
  // Two 3-channel encoders (190,668 each); conv4 on 192 channels (221,312); the head (1,247,238).
  EXPECT_EQ(CountTrainable(*net), 1849886);
  EXPECT_EQ(CountTrainable(*net), 2 * EncoderParams(3) + DecoderParams(192, 6));
  EXPECT_EQ(TrainableParameterCounts().at("vs3"), 1849886);
  EXPECT_EQ(PaperParameterCount("vs3") - 1849886, 2 * TrunkGap());  // two encoders, two gaps
  CheckForward(*net, 640, 360);
  // The encoders do not share weights.
  EXPECT_FALSE(torch::equal(m->encoder_desired->conv1->weight, m->encoder_current->conv1->weight));
}

TEST(VsNets, Model4TwoEncodersCorrelation) {
  auto net = VsModels().Build("vs4", VsNetOptions{});
  auto* m = dynamic_cast<VsCorrelationImpl*>(net.get());
  ASSERT_NE(m, nullptr);
  // +-4 cells in steps of 2: a 5 x 5 displacement grid.
  EXPECT_EQ(m->correlation->OutputChannels(), 25);
  EXPECT_EQ(VsNetOptions{}.CorrelationChannels(), 25);
  EXPECT_EQ(m->decoder->FlattenSize(), 4608);
  EXPECT_EQ(CountTrainable(*net), 1657502);
  EXPECT_EQ(CountTrainable(*net), 2 * EncoderParams(3) + DecoderParams(25, 6));
  EXPECT_EQ(TrainableParameterCounts().at("vs4"), 1657502);
  // 124,144 above the paper's 1,533,358: no design that keeps the 9x4x128 flatten can reach it
  // (docs/models.md, "Model 4").
  EXPECT_EQ(CountTrainable(*net) - PaperParameterCount("vs4"), 124144);
  CheckForward(*net, 640, 360);
  torch::NoGradGuard g;
  const Pair p = RandomPair(1);
  const auto c = m->correlation->forward(m->encoder_desired->forward(p.desired),
                                         m->encoder_current->forward(p.current));
  EXPECT_EQ(c.sizes(), (std::vector<int64_t>{1, 25, 11, 20}));
  // Other settings change only conv4's input channels: +-3 cells in steps of 1 is 49.
  VsNetOptions o;
  o.corr_max_displacement = 3;
  o.corr_stride = 1;
  EXPECT_EQ(CountTrainable(*VsModels().Build("vs4", o)), 2 * EncoderParams(3) + DecoderParams(49, 6));
}

TEST(VsNets, GradientsReachBothEncoders) {
  for (const std::string name : {"vs1", "vs2", "vs3", "vs4"}) {
    SCOPED_TRACE(name);
    torch::manual_seed(3);
    VsNetOptions o;
    o.width = 320;
    o.height = 180;
    auto net = VsModels().Build(name, o);
    net->train();
    const Pair p = RandomPair(2, 320, 180);
    torch::mse_loss(net->forward(p.desired, p.current), torch::randn({2, 6})).backward();
    int weights = 0;
    for (const auto& item : net->named_parameters()) {
      const std::string& pname = item.key();
      const torch::Tensor& t = item.value();
      ASSERT_TRUE(t.grad().defined()) << pname;
      EXPECT_TRUE(torch::isfinite(t.grad()).all().item<bool>()) << pname;
      // Weights, not biases: a convolution bias before a training-mode batch norm has an
      // analytically zero gradient (the norm removes the mean).
      if (pname.size() < 6 || pname.compare(pname.size() - 6, 6, "weight") != 0) continue;
      ++weights;
      EXPECT_GT(t.grad().abs().max().item<double>(), 0.0) << pname << " got no gradient";
    }
    // conv1..conv3 and their norms per encoder, conv4 and three linear layers per decoder.
    const int expected = name == "vs1" ? 10 : name == "vs2" ? 14 : 16;
    EXPECT_EQ(weights, expected);
  }
}

// The quick CPU config's resolution: every model sizes its head from the options.
TEST(VsNets, LowerResolution320x180) {
  VsNetOptions o;
  o.width = 320;
  o.height = 180;
  // 320x180 -> encoder 10x5 -> conv4 8x3 -> pool 4x1: 512 features.
  for (const std::string name : {"vs1", "vs2", "vs3", "vs4"}) {
    SCOPED_TRACE(name);
    auto net = VsModels().Build(name, o);
    CheckForward(*net, 320, 180);
  }
  EXPECT_EQ(dynamic_cast<VsDirectImpl&>(*VsModels().Build("vs1", o)).FlattenSize(), 512);
  EXPECT_EQ(dynamic_cast<VsTwoEncoderImpl&>(*VsModels().Build("vs3", o)).decoder->FlattenSize(), 512);
  EXPECT_EQ(dynamic_cast<VsCorrelationImpl&>(*VsModels().Build("vs4", o)).decoder->FlattenSize(), 512);
  // Every model has the same head size rule, so 4,608 -> 512 features removes the same
  // 4,096 x 256 weights from each head (and twice from Model 2's two heads).
  const auto full = TrainableParameterCounts();
  EXPECT_EQ(full.at("vs1") - CountTrainable(*VsModels().Build("vs1", o)), 4096 * 256);
  EXPECT_EQ(full.at("vs2") - CountTrainable(*VsModels().Build("vs2", o)), 2 * 4096 * 256);
  EXPECT_EQ(full.at("vs4") - CountTrainable(*VsModels().Build("vs4", o)), 4096 * 256);
}

// model.fine_grid: no pool after conv3, so conv4's map at 320x180 is the paper's 9x4 at 640x360
// (not 4x1) and the head is the paper's size; at 640x360 19x10.
TEST(VsNets, Model1FineGrid) {
  VsNetOptions o;
  o.width = 320;
  o.height = 180;
  o.fine_grid = true;
  auto net = VsModels().Build("vs1", o);
  EXPECT_EQ(dynamic_cast<VsDirectImpl&>(*net).FlattenSize(), 9 * 4 * 128);
  EXPECT_FALSE(dynamic_cast<VsDirectImpl&>(*net).trunk->pool_after_conv3());
  EXPECT_EQ(CountTrainable(*net), TrainableParameterCounts().at("vs1"));  // same layers, same flatten
  CheckForward(*net, 320, 180);
  o.width = 640;
  o.height = 360;
  EXPECT_EQ(dynamic_cast<VsDirectImpl&>(*VsModels().Build("vs1", o)).FlattenSize(), 19 * 10 * 128);
  // Without the pool a smaller image still leaves a cell: 59 is the least side (conv3's map 4).
  o.width = 58;
  EXPECT_EQ(o.Validate().rfind("model.width must be >= 59 (got 58", 0), 0u) << o.Validate();
  o.width = 59;
  o.height = 59;
  EXPECT_EQ(o.Validate(), "");
  CheckForward(*VsModels().Build("vs1", o), 59, 59);
}

TEST(VsNets, OptionsValidate) {
  EXPECT_EQ(VsNetOptions{}.Validate(), "");
  VsNetOptions o;
  o.width = 100;
  EXPECT_EQ(o.Validate(), "model.width must be >= 123 (got 100: no features would be left after conv4 and its pool)");
  EXPECT_THROW(VsModels().Build("vs3", o), OptionError);
  o = {};
  o.height = 122;
  EXPECT_EQ(o.Validate().rfind("model.height must be >= 123", 0), 0u) << o.Validate();
  o.height = 123;  // the smallest that works: a 1x1 map after conv4's pool
  EXPECT_EQ(o.Validate(), "");
  o = {};
  o.dropout = 1;
  EXPECT_EQ(o.Validate(), "model.dropout must be in [0, 1)");
  o = {};
  o.corr_stride = 3;
  EXPECT_EQ(o.Validate(), "model.corr_max_displacement must be a multiple of model.corr_stride (4 vs 3)");
  o.corr_stride = 0;
  EXPECT_EQ(o.Validate(), "model.corr_stride must be >= 1");
  o = {};
  o.corr_max_displacement = -1;
  EXPECT_EQ(o.Validate(), "model.corr_max_displacement must be >= 0");
  EXPECT_THROW(VsModels().Build("vs5", VsNetOptions{}), OptionError);
}

TEST(VsNets, InfoListsAllFourNextToThePaper) {
  const auto counts = TrainableParameterCounts();
  for (const std::string name : {"vs1", "vs2", "vs3", "vs4"}) {
    ASSERT_EQ(counts.count(name), 1u) << name;
    EXPECT_GT(PaperParameterCount(name), 0) << name;
  }
  EXPECT_EQ(PaperParameterCount("vs1"), 1549690);
  EXPECT_EQ(PaperParameterCount("vs4"), 1533358);
}

}  // namespace
}  // namespace graspvs
