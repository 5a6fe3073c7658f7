// Tempo input and the length head (ModelConfig::tempo_input, lambda_length):
// a new tempo MLP changes nothing (its output layer starts at zero); once
// trained, the pair's tempo moves the prediction, row by row, batched or
// rowwise alike; conditions carry it through Select and Cat, and the null
// condition has none. The length head answers one number per instruction.
#include <torch/torch.h>

#include <cmath>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "model/nn/checkpoint.h"
#include "model/nn/edit_model.h"
#include "model/nn/model_config.h"
#include "tests/nn_test_fake_text.h"
#include "tests/nn_test_util.h"

namespace motionedit::nn {
namespace {

using testing::MaxDiff;

ModelConfig Tiny(bool tempo_input, double lambda_length = 0.0) {
  ModelConfig c = *PresetConfig("tiny");
  c.max_frames = 40;
  c.prediction = diffusion::Prediction::kX0;
  c.retime_source = c.source_residual = true;
  c.tempo_input = tempo_input;
  c.lambda_length = lambda_length;
  return c;
}

Condition Encode(EditModel& m, const torch::Tensor& src, const torch::Tensor& mask) {
  absl::StatusOr<torch::Tensor> text = m->EncodeText(std::vector<std::string>(src.size(0), "walk faster"));
  EXPECT_TRUE(text.ok()) << text.status();
  return m->EncodeCondition(src, mask, *text);
}

void ExpectRefused(const ModelConfig& c, const std::string& why) {
  const absl::Status s = ValidateModelConfig(c);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find(why), std::string::npos) << s;
}

TEST(TempoInputTest, ConfigKeysRoundTripAndTheInputNeedsRetimeSource) {
  EXPECT_FALSE(PresetConfig("small")->tempo_input);
  EXPECT_EQ(PresetConfig("paper")->lambda_length, 0.0);
  const std::string plain = ModelConfigToJson(Tiny(false));
  EXPECT_EQ(plain.find("tempo_input"), std::string::npos);
  EXPECT_EQ(plain.find("lambda_length"), std::string::npos);
  auto on = ParseModelConfig(ModelConfigToJson(Tiny(true, 0.25)));
  ASSERT_TRUE(on.ok()) << on.status();
  EXPECT_TRUE(on->tempo_input);
  EXPECT_DOUBLE_EQ(on->lambda_length, 0.25);
  ModelConfig unaligned = Tiny(true);
  unaligned.retime_source = unaligned.source_residual = false;
  ExpectRefused(unaligned, "tempo_input needs retime_source");
  ExpectRefused(Tiny(false, -1), "lambda_length must be >= 0");
}

TEST(TempoInputTest, ANewTempoInputChangesNothingThenTheTempoMovesEachRow) {
  auto [without, with] = testing::MakeModelPair(Tiny(false), Tiny(true), 21);
  testing::PerturbParameters(without, [](const std::string&) { return true; });
  const auto have = CheckpointTensors(without);
  auto into = CheckpointTensors(with);
  {
    torch::NoGradGuard g;
    int added = 0;
    for (auto& [name, t] : into) {
      if (name.rfind("tempo_", 0) == 0) {
        ++added;
        if (name.rfind("tempo_out.", 0) == 0) EXPECT_EQ(t.abs().max().item<float>(), 0.0f) << name << " starts at zero";
        continue;
      }
      ASSERT_EQ(have.count(name), 1u) << name;
      t.copy_(have.at(name));
    }
    EXPECT_EQ(added, 4);  // tempo_in and tempo_out, weight and bias each
  }
  torch::NoGradGuard g;
  auto src = torch::randn({2, 9, 207});
  auto sm = torch::ones({2, 9}, torch::kBool);
  auto x = torch::randn({2, 9, 207});
  const auto t = torch::tensor({40, 7});
  const auto plain = without->Denoise(x, sm, t, Encode(without, src, sm));
  Condition fast = Encode(with, src, sm);
  fast.tempo = torch::tensor({0.5f, -0.4f});
  EXPECT_LT(MaxDiff(plain, with->Denoise(x, sm, t, fast)), 1e-6) << "a new tempo input changes nothing";

  // Trained (perturbed) weights, no bias: a tempo of 0 is still the plain
  // model; another tempo moves the prediction, each row by its own.
  into.at("tempo_in.weight").normal_(0, 1);
  into.at("tempo_in.bias").zero_();
  into.at("tempo_out.weight").normal_(0, 0.5);
  Condition zero = Encode(with, src, sm);
  zero.tempo = torch::zeros({2});
  EXPECT_LT(MaxDiff(plain, with->Denoise(x, sm, t, zero)), 1e-6);
  const auto moved = with->Denoise(x, sm, t, fast);
  EXPECT_GT(MaxDiff(moved[0], plain[0]), 1e-3);
  EXPECT_GT(MaxDiff(moved[1], plain[1]), 1e-3);
  // Row 0 alone (Select) gives row 0's answer; rowwise matches batched.
  const auto index = torch::tensor({0}, torch::kLong);
  EXPECT_LT(MaxDiff(with->Denoise(x.index_select(0, index), sm.index_select(0, index), t.index_select(0, index),
                                  fast.Select(index))[0],
                    moved[0]),
            1e-5);
  EXPECT_LT(MaxDiff(with->Denoise(x, sm, t, fast, /*rowwise=*/true), moved), 1e-5);
  // Cat keeps each part's tempo; the null condition has a tempo of 0.
  const Condition both = Condition::Cat({fast.Select(index), zero.Select(index)});
  ASSERT_TRUE(both.tempo.defined());
  EXPECT_FLOAT_EQ(both.tempo[0].item<float>(), 0.5f);
  EXPECT_FLOAT_EQ(both.tempo[1].item<float>(), 0.0f);
  const Condition null = with->NullCondition(3, 1);
  ASSERT_TRUE(null.tempo.defined());
  EXPECT_EQ(null.tempo.abs().max().item<float>(), 0.0f);
  EXPECT_FALSE(without->NullCondition(1, 1).tempo.defined());
}

TEST(TempoInputTest, TheLengthHeadAnswersOneNumberPerInstruction) {
  auto text = std::make_shared<testing::FakeTextEncoder>();
  auto without = *MakeEditModel(Tiny(false), text);
  auto with = *MakeEditModel(Tiny(false, 0.1), text);
  torch::NoGradGuard g;
  auto v = with->EncodeText({"walk faster", "walk slower", "raise your arm"});
  ASSERT_TRUE(v.ok()) << v.status();
  const torch::Tensor r = with->TextLengthLogRatio(*v);
  ASSERT_TRUE(r.defined());
  EXPECT_EQ(r.dim(), 1);
  EXPECT_EQ(r.size(0), 3);
  EXPECT_FALSE(without->TextLengthLogRatio(*v).defined());
  EXPECT_EQ(CheckpointTensors(with).count("text_length.weight"), 1u);
}

}  // namespace
}  // namespace motionedit::nn
