// Word attention (ModelConfig::word_attention): a new model computes what the
// model without it computes, the denoiser then reads the word states and not
// only the pooled vector, a dropped text leaves the null word alone, and
// conditions keep their words through Select and Cat.
#include <torch/torch.h>

#include "gtest/gtest.h"
#include "model/nn/checkpoint.h"
#include "model/nn/edit_model.h"
#include "model/nn/model_config.h"
#include "tests/nn_test_fake_text.h"
#include "tests/nn_test_util.h"

namespace motionedit::nn {
namespace {

ModelConfig Tiny(bool words) {
  ModelConfig c = *PresetConfig("tiny");
  c.max_frames = 40;
  c.word_attention = words;
  return c;
}

using testing::MaxDiff;

// The silent parts, and with word_attention_too the word attentions' outputs.
void Perturb(EditModel& m, bool word_attention_too) {
  testing::PerturbParameters(m, [&](const std::string& k) {
    const bool words = k.rfind("word_attn.", 0) == 0;
    return words ? word_attention_too && k.find(".attn.out.") != std::string::npos : testing::IsAdaOrOutput(k);
  });
}

text::TextStates States(EditModel& m, const std::vector<std::string>& texts) {
  absl::StatusOr<text::TextStates> s = m->EncodeTextStates(texts);
  EXPECT_TRUE(s.ok()) << s.status();
  return *s;
}

TEST(WordAttentionTest, ConfigKeyRoundTripsAndIsAbsentWhenOff) {
  EXPECT_FALSE(PresetConfig("paper")->word_attention);
  EXPECT_FALSE(PresetConfig("small")->word_attention);
  EXPECT_EQ(ModelConfigToJson(Tiny(false)).find("word_attention"), std::string::npos);
  auto on = ParseModelConfig(ModelConfigToJson(Tiny(true)));
  ASSERT_TRUE(on.ok()) << on.status();
  EXPECT_TRUE(on->word_attention);
}

TEST(WordAttentionTest, ANewModelComputesWhatTheModelWithoutComputes) {
  auto [without, with] = testing::MakeModelPair(Tiny(false), Tiny(true), 5);
  Perturb(without, false);
  const auto from = CheckpointTensors(without);
  auto to = CheckpointTensors(with);
  // null_word, word_proj's weight and bias, and q, k, v, out (weight, bias) per DiT block.
  EXPECT_EQ(to.size(), from.size() + 3 + 8 * Tiny(true).dit_layers);
  torch::NoGradGuard g;
  for (auto& [name, t] : to) {
    if (name == "null_word" || name.rfind("word_", 0) == 0) continue;
    ASSERT_TRUE(from.count(name)) << name;
    t.copy_(from.at(name));
  }
  auto src = torch::randn({2, 14, 207});
  auto sm = torch::ones({2, 14}, torch::kBool);
  auto x = torch::randn({2, 9, 207});
  auto xm = torch::ones({2, 9}, torch::kBool);
  const std::vector<std::string> texts = {"raise your left arm", "walk faster"};
  auto a = without->Denoise(x, xm, torch::tensor({40, 7}), without->EncodeCondition(src, sm, *without->EncodeText(texts)));
  auto b = with->Denoise(x, xm, torch::tensor({40, 7}), with->EncodeCondition(src, sm, States(with, texts)));
  EXPECT_GT(a.abs().max().item<float>(), 1e-3);
  EXPECT_LT(MaxDiff(a, b), 1e-6);
  // The pooled-only form has no words to give a word-attention model.
  EXPECT_THROW(with->EncodeCondition(src, sm, *with->EncodeText(texts)), c10::Error);
}

TEST(WordAttentionTest, TheDenoiserReadsTheWordsAndADroppedTextOnlyTheNullWord) {
  torch::manual_seed(7);
  auto m = *MakeEditModel(Tiny(true), std::make_shared<testing::FakeTextEncoder>());
  m->eval();
  Perturb(m, true);
  auto src = torch::randn({1, 12, 207});
  auto sm = torch::ones({1, 12}, torch::kBool);
  auto x = torch::randn({1, 9, 207});
  auto xm = torch::ones({1, 9}, torch::kBool);
  const auto t = torch::tensor({50});
  text::TextStates left = States(m, {"raise your left arm"});
  // The same pooled vector with other words: only word attention can tell them apart.
  text::TextStates other = left;
  other.words = States(m, {"lower my right leg now"}).words.narrow(1, 0, left.words.size(1));
  torch::NoGradGuard g;
  auto a = m->Denoise(x, xm, t, m->EncodeCondition(src, sm, left));
  auto b = m->Denoise(x, xm, t, m->EncodeCondition(src, sm, other));
  EXPECT_GT(MaxDiff(a, b), 1e-4);

  const auto drop = torch::tensor({true});
  auto da = m->Denoise(x, xm, t, m->EncodeCondition(src, sm, left, drop));
  auto db = m->Denoise(x, xm, t, m->EncodeCondition(src, sm, other, drop));
  EXPECT_EQ(MaxDiff(da, db), 0.0f) << "a dropped text hides its words";
  // Dropping both is the null condition, words included.
  auto nc = m->Denoise(x, xm, t, m->NullCondition(1, 12));
  auto dd = m->Denoise(x, xm, t, m->EncodeCondition(src, sm, left, drop, drop));
  EXPECT_LT(MaxDiff(nc, dd), 1e-6);
}

TEST(WordAttentionTest, ConditionsKeepTheirWordsThroughSelectAndCat) {
  torch::manual_seed(9);
  auto m = *MakeEditModel(Tiny(true), std::make_shared<testing::FakeTextEncoder>());
  m->eval();
  Perturb(m, true);
  torch::NoGradGuard g;
  auto src = torch::randn({2, 10, 207});
  auto sm = torch::ones({2, 10}, torch::kBool);
  Condition both = m->EncodeCondition(src, sm, States(m, {"turn left", "raise the right arm higher please"}));
  const int64_t lw = Tiny(true).text.max_tokens + 1;
  ASSERT_EQ(both.words.sizes(), (std::vector<int64_t>{2, lw, Tiny(true).d_model}));
  EXPECT_EQ(both.words_mask.sum(1)[0].item<int64_t>(), 3);  // the null word and two words
  EXPECT_EQ(both.words_mask.sum(1)[1].item<int64_t>(), 7);
  Condition second = both.Select(torch::tensor({int64_t{1}}));
  EXPECT_TRUE(torch::equal(second.words, both.words.narrow(0, 1, 1)));
  Condition again = Condition::Cat({both.Select(torch::tensor({int64_t{0}})), second});
  EXPECT_TRUE(torch::equal(again.words, both.words));
  EXPECT_TRUE(torch::equal(again.words_mask, both.words_mask));
  // A batch computes each row as that row alone (the denoiser's batch invariance).
  auto x = torch::randn({2, 8, 207});
  auto xm = torch::ones({2, 8}, torch::kBool);
  auto all = m->Denoise(x, xm, torch::tensor({30, 3}), both);
  auto one = m->Denoise(x.narrow(0, 1, 1), xm.narrow(0, 1, 1), torch::tensor({3}), second);
  EXPECT_LT(MaxDiff(all.narrow(0, 1, 1), one), 1e-5);
}

}  // namespace
}  // namespace motionedit::nn
