// Source gate (ModelConfig::source_gate): a new model computes what the
// model without it computes (its projection starts at zero); the denoiser's
// x0 estimate then moves by z ⊙ s, the aligned source times the gate's
// coefficient — so z = −1 takes the source out of a channel — and a dropped
// source moves nothing.
#include <torch/torch.h>

#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include "gtest/gtest.h"
#include "model/nn/checkpoint.h"
#include "model/nn/edit_model.h"
#include "model/nn/model_config.h"
#include "tests/nn_test_fake_text.h"
#include "tests/nn_test_util.h"

namespace motionedit::nn {
namespace {

ModelConfig Tiny(bool source_gate) {
  ModelConfig c = *PresetConfig("tiny");
  c.max_frames = 40;
  c.prediction = diffusion::Prediction::kX0;
  c.retime_source = c.source_residual = c.source_input = true;
  c.source_gate = source_gate;
  return c;
}

using testing::MaxDiff;

Condition Encode(EditModel& m, const torch::Tensor& src, const torch::Tensor& mask, const torch::Tensor& drop_source = {}) {
  absl::StatusOr<torch::Tensor> text = m->EncodeText(std::vector<std::string>(src.size(0), "keep your arms still"));
  EXPECT_TRUE(text.ok()) << text.status();
  return m->EncodeCondition(src, mask, *text, {}, drop_source);
}

void ExpectRefused(ModelConfig c, const std::string& why) {
  const absl::Status s = ValidateModelConfig(c);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find(why), std::string::npos) << s;
}

TEST(SourceGateTest, ConfigKeyRoundTripsAndNeedsSourceInputAndX0) {
  EXPECT_FALSE(PresetConfig("paper")->source_gate);
  EXPECT_FALSE(PresetConfig("small")->source_gate);
  EXPECT_EQ(ModelConfigToJson(Tiny(false)).find("source_gate"), std::string::npos);
  auto on = ParseModelConfig(ModelConfigToJson(Tiny(true)));
  ASSERT_TRUE(on.ok()) << on.status();
  EXPECT_TRUE(on->source_gate);
  ModelConfig no_input = Tiny(true);
  no_input.source_input = false;
  ExpectRefused(no_input, "source_gate needs source_input");
  ModelConfig eps = Tiny(true);
  eps.prediction = diffusion::Prediction::kEpsilon;
  ExpectRefused(eps, "source_gate needs prediction x0");
}

TEST(SourceGateTest, TheEstimateMovesByTheGateTimesTheSourceFromZero) {
  auto [without, with] = testing::MakeModelPair(Tiny(false), Tiny(true), 11);
  testing::PerturbParameters(without, [](const std::string&) { return true; });
  EXPECT_EQ(testing::CopyIntoWithNewAtZero(without, with, "source_gate."), 2);  // its weight and bias
  torch::NoGradGuard g;
  auto src = torch::randn({2, 9, 207});
  auto sm = torch::ones({2, 9}, torch::kBool);
  auto x = torch::randn({2, 9, 207});
  const auto t = torch::tensor({40, 7});
  const auto plain = without->Denoise(x, sm, t, Encode(without, src, sm));
  EXPECT_GT(plain.abs().max().item<float>(), 1e-3);
  EXPECT_LT(MaxDiff(plain, with->Denoise(x, sm, t, Encode(with, src, sm))), 1e-6) << "a new gate changes nothing";

  // z = −1 on every channel (bias −1, no weight): the estimate loses the
  // source exactly; a dropped source (row 1) gives the gate nothing to move.
  CheckpointTensors(with).at("source_gate.bias").fill_(-1.0);
  const auto drop = torch::tensor({false, true});
  const auto base = without->Denoise(x, sm, t, Encode(without, src, sm, drop));
  const auto gated = with->Denoise(x, sm, t, Encode(with, src, sm, drop));
  EXPECT_LT(MaxDiff(gated[0], base[0] - src[0]), 1e-5);
  EXPECT_LT(MaxDiff(gated[1], base[1]), 1e-6);
}

TEST(SourceGateTest, TheGatesBoundRoundTripsAndNeedsTheGate) {
  EXPECT_TRUE(std::isinf(Tiny(true).source_gate_max)) << "unbounded unless asked";
  EXPECT_EQ(ModelConfigToJson(Tiny(true)).find("source_gate_max"), std::string::npos);
  ModelConfig bounded = Tiny(true);
  bounded.source_gate_max = 0;
  auto back = ParseModelConfig(ModelConfigToJson(bounded));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->source_gate_max, 0.0);
  ModelConfig no_gate = Tiny(false);
  no_gate.source_gate_max = 0;
  ExpectRefused(no_gate, "source_gate_max needs source_gate");
  bounded.source_gate_max = -2;
  ExpectRefused(bounded, "source_gate_max must be in [-1, 10]");
}

// A gate pushed to z = +2 on every channel amplifies the source; bounded at
// 0.5 it adds half the source, bounded at 0 nothing; z = −1 stays −1.
TEST(SourceGateTest, TheBoundClampsTheCoefficientFromAbove) {
  torch::manual_seed(12);
  auto text = std::make_shared<testing::FakeTextEncoder>();
  auto without = *MakeEditModel(Tiny(false), text);
  without->eval();
  testing::PerturbParameters(without, [](const std::string&) { return true; });
  torch::NoGradGuard g;
  auto src = torch::randn({1, 9, 207});
  auto sm = torch::ones({1, 9}, torch::kBool);
  auto x = torch::randn({1, 9, 207});
  const auto t = torch::tensor({25});
  const auto base = without->Denoise(x, sm, t, Encode(without, src, sm));
  for (const auto& [bound, bias, share] : std::vector<std::tuple<double, double, double>>{
           {std::numeric_limits<double>::infinity(), 2.0, 2.0}, {0.5, 2.0, 0.5}, {0.0, 2.0, 0.0}, {0.0, -1.0, -1.0}}) {
    ModelConfig c = Tiny(true);
    c.source_gate_max = bound;
    auto with = *MakeEditModel(c, text);
    with->eval();
    EXPECT_EQ(testing::CopyIntoWithNewAtZero(without, with, "source_gate."), 2);
    CheckpointTensors(with).at("source_gate.bias").fill_(bias);
    const auto gated = with->Denoise(x, sm, t, Encode(with, src, sm));
    EXPECT_LT(MaxDiff(gated, base + share * src), 1e-4) << "bound " << bound << ", z " << bias;
  }
}

}  // namespace
}  // namespace motionedit::nn
