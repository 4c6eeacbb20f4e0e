#include "graspvs/models/grasp_net.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>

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

// grasp_fcn: one rectangle and a score per trunk cell, row-major, each centre an offset (in
// cells) from its cell's middle, in the codec's units. G = 6: the trunk's pooled map; G = 12
// (model.hypotheses 144): conv4's map before that pool, the same weights.
void ExpectCellsAreOffsetsFromTheirMiddles(int G) {
  ModelOptions o;
  o.name = "grasp_fcn";
  o.angle = "sincos";
  o.hypotheses = G * G;
  GraspNet net = GraspModels().Build("grasp_fcn", o);
  // The paper's trunk, a 3x3 conv 128 -> 128 and a 1x1 conv to 6 + 1 values per cell.
  ConvTrunk trunk(TrunkOptions{3, false});
  EXPECT_EQ(CountTrainable(*net), CountTrainable(*trunk) + (128 * 128 * 9 + 128) + (128 * 7 + 7));
  EXPECT_EQ(net->trunk->OutputSide(224), G);
  net->eval();
  torch::NoGradGuard g;
  net->cell_out->weight.zero_();
  net->cell_out->bias.zero_();
  net->cell_out->bias[0] = 0.5;   // half a cell to the right
  net->cell_out->bias[3] = 0.25;  // h
  net->cell_out->bias[6] = 2.0;   // the score
  const torch::Tensor y = net->forward(torch::randn({2, 3, 224, 224}));
  const int K = G * G;
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{2, K * 7}));
  const auto a = y.accessor<float, 2>();
  const double cell = 2.0 / G;  // a cell's width in codec units
  for (int b = 0; b < 2; ++b)
    for (int i = 0; i < G; ++i)
      for (int j = 0; j < G; ++j) {
        const int k = i * G + j;
        EXPECT_NEAR(a[b][6 * k + 0], (j + 0.5) * cell - 1 + 0.5 * cell, 1e-6) << k;
        EXPECT_NEAR(a[b][6 * k + 1], (i + 0.5) * cell - 1, 1e-6) << k;
        EXPECT_FLOAT_EQ(a[b][6 * k + 2], 0.f);
        EXPECT_FLOAT_EQ(a[b][6 * k + 3], 0.25f);
        EXPECT_FLOAT_EQ(a[b][6 * K + k], 2.f);
      }
}

TEST(GraspNet, ConvolutionalCellsAreOffsetsFromTheirMiddles) { ExpectCellsAreOffsetsFromTheirMiddles(6); }

TEST(GraspNet, FineConvolutionalCellsAreConv4sMapBeforeItsPool) { ExpectCellsAreOffsetsFromTheirMiddles(12); }

// grasp_fcn on its 6 x 6 cells at 224, the angle as (cos 2t, sin 2t).
ModelOptions FcnOptions() {
  ModelOptions o;
  o.name = "grasp_fcn";
  o.angle = "sincos";
  o.hypotheses = 36;
  return o;
}

// model.angle_anchors A: A rectangles and scores per cell, rectangle k = cell * A + anchor, each
// anchor's channels its own block of the 1x1 conv's A (D + 1) outputs.
TEST(GraspNet, AngleAnchorsAreRectanglesOfEachCellInTurn) {
  ModelOptions o = FcnOptions();
  o.angle_anchors = 3;
  ASSERT_EQ(o.Validate(), "");
  EXPECT_EQ(o.Rectangles(), 108);
  GraspNet net = GraspModels().Build("grasp_fcn", o);
  ConvTrunk trunk(TrunkOptions{3, false});
  EXPECT_EQ(CountTrainable(*net), CountTrainable(*trunk) + (128 * 128 * 9 + 128) + 3 * (128 * 7 + 7));
  net->eval();
  torch::NoGradGuard g;
  net->cell_out->weight.zero_();
  net->cell_out->bias.zero_();
  for (int a = 0; a < 3; ++a) {
    net->cell_out->bias[7 * a + 0] = 0.1 * a;  // x offset, in cells
    net->cell_out->bias[7 * a + 4] = a;        // cos 2t
    net->cell_out->bias[7 * a + 6] = 10 + a;   // the score
  }
  const torch::Tensor y = net->forward(torch::randn({2, 3, 224, 224}));
  const int G = 6, K = 108;
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{2, K * 7}));
  const auto v = y.accessor<float, 2>();
  const double cell = 2.0 / G;
  for (int b = 0; b < 2; ++b)
    for (int i = 0; i < G; ++i)
      for (int j = 0; j < G; ++j)
        for (int a = 0; a < 3; ++a) {
          const int k = (i * G + j) * 3 + a;
          EXPECT_NEAR(v[b][6 * k + 0], (j + 0.5) * cell - 1 + 0.1 * a * cell, 1e-6) << k;
          EXPECT_NEAR(v[b][6 * k + 1], (i + 0.5) * cell - 1, 1e-6) << k;
          EXPECT_FLOAT_EQ(v[b][6 * k + 4], static_cast<float>(a)) << k;
          EXPECT_FLOAT_EQ(v[b][6 * K + k], 10.f + a) << k;
        }
  o.name = "grasp_cnn";
  o.hypotheses = 1;
  EXPECT_EQ(o.Validate(), "model.angle_anchors needs model.name grasp_fcn (its cells), got grasp_cnn");
  o.name = "grasp_fcn";
  o.hypotheses = 36;
  o.angle_anchors = 9;
  EXPECT_EQ(o.Validate(), "model.angle_anchors must be in [1, 8]");
}

// model.head_layers L, model.head_channels C: L 3x3 convolutions of C channels before the 1x1
// output, the first named cell_conv as in the one-layer head (whose checkpoints must still load),
// the others cell_conv2, ...; each one's ReLU is there (a negative bias of the last layer zeroes
// every output but cell_out's bias).
TEST(GraspNet, TheHeadsDepthAndWidthAreOptionsWithTheOneLayerHeadsNames) {
  ModelOptions o = FcnOptions();
  o.head_channels = 64;
  o.head_layers = 3;
  ASSERT_EQ(o.Validate(), "");
  GraspNet net = GraspModels().Build("grasp_fcn", o);
  ConvTrunk trunk(TrunkOptions{3, false});
  EXPECT_EQ(CountTrainable(*net),
            CountTrainable(*trunk) + (128 * 64 * 9 + 64) + 2 * (64 * 64 * 9 + 64) + (64 * 7 + 7));
  std::vector<std::string> names;
  for (const auto& p : net->named_parameters()) names.push_back(p.key());
  for (const char* want : {"cell_conv.weight", "cell_conv2.weight", "cell_conv3.bias", "cell_out.weight"})
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  EXPECT_EQ(std::count_if(names.begin(), names.end(), [](const std::string& n) { return n.rfind("cell_conv", 0) == 0; }), 6);
  ASSERT_EQ(net->cell_convs.size(), 3u);
  EXPECT_EQ(GraspNetImpl::CellConvName(2), "cell_conv3");
  net->eval();
  torch::NoGradGuard g;
  net->cell_convs.back()->bias.fill_(-1e6);  // every input to cell_out ReLU'd to 0
  net->cell_out->bias.fill_(0.5);
  const torch::Tensor y = net->forward(torch::randn({1, 3, 224, 224}));
  ASSERT_EQ(y.size(1), 36 * 7);
  EXPECT_FLOAT_EQ(y[0][6 * 36].item<float>(), 0.5f);  // a score: the bias alone
  o.head_layers = 5;
  EXPECT_EQ(o.Validate(), "model.head_layers must be in [1, 4]");
  o.head_layers = 2;
  o.head_channels = 4;
  EXPECT_EQ(o.Validate(), "model.head_channels must be in [8, 1024]");
  o.name = "grasp_cnn";
  o.hypotheses = 1;
  o.head_channels = 128;
  EXPECT_EQ(o.Validate(), "model.head_channels and model.head_layers need model.name grasp_fcn (its cells), got grasp_cnn");
}

}  // namespace
}  // namespace graspvs
