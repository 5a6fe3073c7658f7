// Source input (ModelConfig::source_input): a new model computes what the
// model without it computes (its projection starts at zero), the denoiser
// then reads each source frame, a dropped source gives it zeros, and
// conditions keep their aligned source through Select and Cat.
#include <torch/torch.h>

#include "gtest/gtest.h"
#include "model/nn/checkpoint.h"
#include "model/nn/edit_model.h"
#include "model/nn/model_config.h"
#include "tests/nn_test_fake_text.h"
#include "tests/nn_test_util.h"

namespace motionedit::nn {
namespace {

ModelConfig Tiny(bool source_input) {
  ModelConfig c = *PresetConfig("tiny");
  c.max_frames = 40;
  c.retime_source = true;
  c.source_input = source_input;
  return c;
}

using testing::MaxDiff;

// The silent parts, and with source_in_too the source-input projection.
void Perturb(EditModel& m, bool source_in_too) {
  testing::PerturbParameters(m, [&](const std::string& k) {
    return k.rfind("source_in.", 0) == 0 ? source_in_too : testing::IsAdaOrOutput(k);
  });
}

Condition Encode(EditModel& m, const torch::Tensor& src, const torch::Tensor& mask, const torch::Tensor& drop_text = {},
                 const torch::Tensor& drop_source = {}) {
  absl::StatusOr<torch::Tensor> text = m->EncodeText(std::vector<std::string>(src.size(0), "raise your left arm"));
  EXPECT_TRUE(text.ok()) << text.status();
  return m->EncodeCondition(src, mask, *text, drop_text, drop_source);
}

TEST(SourceInputTest, ConfigKeyRoundTripsNeedsRetimingAndIsAbsentWhenOff) {
  EXPECT_FALSE(PresetConfig("paper")->source_input);
  EXPECT_FALSE(PresetConfig("small")->source_input);
  EXPECT_EQ(ModelConfigToJson(Tiny(false)).find("source_input"), std::string::npos);
  auto on = ParseModelConfig(ModelConfigToJson(Tiny(true)));
  ASSERT_TRUE(on.ok()) << on.status();
  EXPECT_TRUE(on->source_input);
  ModelConfig bad = Tiny(true);
  bad.retime_source = false;
  const absl::Status s = ValidateModelConfig(bad);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("source_input needs retime_source"), std::string::npos) << s;
}

TEST(SourceInputTest, ANewModelComputesWhatTheModelWithoutComputes) {
  auto [without, with] = testing::MakeModelPair(Tiny(false), Tiny(true), 5);
  Perturb(without, false);
  EXPECT_EQ(testing::CopyIntoWithNewAtZero(without, with, "source_in."), 2);  // its weight and bias
  torch::NoGradGuard g;
  auto src = torch::randn({2, 9, 207});
  auto sm = torch::ones({2, 9}, torch::kBool);
  auto x = torch::randn({2, 9, 207});
  auto a = without->Denoise(x, sm, torch::tensor({40, 7}), Encode(without, src, sm));
  auto b = with->Denoise(x, sm, torch::tensor({40, 7}), Encode(with, src, sm));
  EXPECT_GT(a.abs().max().item<float>(), 1e-3);
  EXPECT_LT(MaxDiff(a, b), 1e-6);
}

TEST(SourceInputTest, TheDenoiserReadsEachSourceFrameAndADroppedSourceGivesZeros) {
  torch::manual_seed(7);
  auto m = *MakeEditModel(Tiny(true), std::make_shared<testing::FakeTextEncoder>());
  m->eval();
  Perturb(m, true);
  torch::NoGradGuard g;
  auto src = torch::randn({2, 10, 207});
  auto sm = torch::ones({2, 10}, torch::kBool);
  sm[1].narrow(0, 7, 3).fill_(false);  // row 1: 7 valid frames
  const Condition c = Encode(m, src, sm, {}, torch::tensor({false, true}));
  ASSERT_EQ(c.aligned_source.sizes(), src.sizes());
  EXPECT_TRUE(torch::equal(c.aligned_source[0], src[0]));
  EXPECT_EQ(c.aligned_source[1].abs().max().item<float>(), 0.0f) << "a dropped source is zeros";
  const Condition kept = Encode(m, src, sm);
  EXPECT_EQ(kept.aligned_source[1].narrow(0, 7, 3).abs().max().item<float>(), 0.0f) << "padded frames are zeros";
  EXPECT_TRUE(torch::equal(kept.aligned_source[1].narrow(0, 0, 7), src[1].narrow(0, 0, 7)));

  // The same condition tokens with another aligned source: only the source
  // input can tell them apart, and it moves the frame it stands on most.
  auto x = torch::randn({1, 10, 207});
  auto xm = torch::ones({1, 10}, torch::kBool);
  const auto t = torch::tensor({50});
  Condition one = kept.Select(torch::tensor({int64_t{0}}));
  Condition other = one;
  other.aligned_source = one.aligned_source.clone();
  other.aligned_source[0][4] += 3.0;
  auto a = m->Denoise(x, xm, t, one);
  auto b = m->Denoise(x, xm, t, other);
  const auto per_frame = (a - b).abs().amax({0, 2});
  EXPECT_GT(per_frame[4].item<float>(), 1e-3);
  EXPECT_EQ(per_frame.argmax().item<int64_t>(), 4);

  // Dropping both is the null condition, source input included.
  auto both = torch::tensor({true});
  auto nc = m->Denoise(x, xm, t, m->NullCondition(1, 10));
  auto dd = m->Denoise(x, xm, t, Encode(m, src.narrow(0, 0, 1), sm.narrow(0, 0, 1), both, both));
  EXPECT_LT(MaxDiff(nc, dd), 1e-6);
}

TEST(SourceInputTest, ConditionsKeepTheirSourceThroughSelectAndCat) {
  torch::manual_seed(9);
  auto m = *MakeEditModel(Tiny(true), std::make_shared<testing::FakeTextEncoder>());
  m->eval();
  Perturb(m, true);
  torch::NoGradGuard g;
  // Two requests of different lengths, batched as the engine batches them.
  auto long_src = torch::randn({1, 10, 207}), short_src = torch::randn({1, 6, 207});
  Condition a = Encode(m, long_src, torch::ones({1, 10}, torch::kBool));
  Condition b = Encode(m, short_src, torch::ones({1, 6}, torch::kBool));
  Condition cat = Condition::Cat({a, b});
  ASSERT_EQ(cat.aligned_source.sizes(), (std::vector<int64_t>{2, 10, 207}));
  EXPECT_TRUE(torch::equal(cat.aligned_source[1].narrow(0, 0, 6), short_src[0]));
  EXPECT_EQ(cat.aligned_source[1].narrow(0, 6, 4).abs().max().item<float>(), 0.0f);
  EXPECT_TRUE(torch::equal(cat.Select(torch::tensor({int64_t{0}})).aligned_source, a.aligned_source));
  auto x = torch::randn({2, 10, 207});
  auto xm = torch::ones({2, 10}, torch::kBool);
  xm[1].narrow(0, 6, 4).fill_(false);
  auto all = m->Denoise(x, xm, torch::tensor({30, 3}), cat);
  auto alone = m->Denoise(x.narrow(0, 1, 1).narrow(1, 0, 6), xm.narrow(0, 1, 1).narrow(1, 0, 6), torch::tensor({3}), b);
  EXPECT_LT(MaxDiff(all.narrow(0, 1, 1).narrow(1, 0, 6), alone), 1e-5);
}

}  // namespace
}  // namespace motionedit::nn
