// The `learned` text encoder over a tiny in-memory word table (and the real
// table when scripts/fetch_word_vectors has fetched it).
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "model/text/learned_text_encoder.h"
#include "model/text/text_encoder.h"
#include "model/text/word_vectors.h"
#include "tests/test_util.h"

namespace motionedit::text {
namespace {

using ::testing::HasSubstr;

constexpr int kDim = 16;

// Random vectors; "lift" is "raise" plus a tiny perturbation (synonyms),
// "kick" independent. `extra` adds filler words (a larger table).
std::shared_ptr<const WordVectorTable> Table(int extra = 0) {
  std::vector<std::string> words = {"raise", "lift",   "kick", "your", "left", "right", "arm",
                                    "leg",   "higher", "do",   "not",  "walk", "faster"};
  for (int i = 0; i < extra; ++i) words.push_back("filler" + std::to_string(i));
  std::mt19937 rng(3);
  std::normal_distribution<float> normal(0.0f, 0.5f);
  std::vector<float> v(words.size() * kDim);
  for (float& x : v) x = normal(rng);
  for (int d = 0; d < kDim; ++d) v[1 * kDim + d] = v[0 * kDim + d] + 1e-3f * normal(rng);
  absl::StatusOr<std::shared_ptr<const WordVectorTable>> t =
      WordVectorTable::FromVectors(words, v, kDim, "test table");
  EXPECT_TRUE(t.ok()) << t.status();
  return *t;
}

TextEncoderConfig SmallConfig() {
  TextEncoderConfig c;
  c.kind = "learned";
  c.width = 32;
  c.layers = 2;
  c.heads = 4;
  c.max_tokens = 8;
  c.dropout = 0.0;
  return c;
}

std::shared_ptr<LearnedTextEncoderImpl> Make(std::shared_ptr<const WordVectorTable> table = Table(),
                                             TextEncoderConfig config = SmallConfig()) {
  torch::manual_seed(11);
  absl::StatusOr<std::shared_ptr<LearnedTextEncoderImpl>> e =
      MakeLearnedTextEncoder(config, std::move(table));
  EXPECT_TRUE(e.ok()) << e.status();
  if (e.ok()) (*e)->eval();
  return e.ok() ? *e : nullptr;
}

torch::Tensor Encode(LearnedTextEncoderImpl& e, const std::vector<std::string>& texts) {
  absl::StatusOr<torch::Tensor> out = e.Encode(texts, torch::kCPU);
  EXPECT_TRUE(out.ok()) << out.status();
  return out.ok() ? *out : torch::Tensor();
}

float Distance(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).norm().item<float>();
}

TEST(LearnedTextEncoderTest, ShapeAndNormalisation) {
  auto e = Make();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->kind(), "learned");
  EXPECT_EQ(e->output_dim(), 32);
  EXPECT_EQ(e->content_hash(), e->table().content_hash());
  torch::NoGradGuard no_grad;
  const torch::Tensor out = Encode(*e, {"Raise your LEFT arm!", "raise your left arm", "walk"});
  ASSERT_EQ(out.sizes(), (std::vector<int64_t>{3, 32}));
  EXPECT_TRUE(torch::allclose(out[0], out[1], 1e-5, 1e-6));
  EXPECT_GT(Distance(out[0], out[2]), 1e-2);
}

TEST(LearnedTextEncoderTest, PaddingAndBatchDoNotChangeARow) {
  auto e = Make();
  ASSERT_TRUE(e);
  torch::NoGradGuard no_grad;
  const torch::Tensor alone = Encode(*e, {"raise your arm"});
  const torch::Tensor batch =
      Encode(*e, {"walk faster do not raise your left leg", "raise your arm"});
  EXPECT_TRUE(torch::allclose(alone[0], batch[1], 1e-5, 1e-6));
}

// EncodeStates: the pooled vector is Encode's and the EOT token's state; the
// states cover the words and EOT of each row, zeros after them.
TEST(LearnedTextEncoderTest, StatesHoldEveryWordAndTheEotToken) {
  auto e = Make();
  ASSERT_TRUE(e);
  torch::NoGradGuard no_grad;
  absl::StatusOr<TextStates> s = e->EncodeStates({"raise your left arm", "walk"}, torch::kCPU);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_TRUE(torch::allclose(s->pooled, Encode(*e, {"raise your left arm", "walk"}), 1e-6, 1e-7));
  ASSERT_EQ(s->words.sizes(), (std::vector<int64_t>{2, 5, 32}));
  EXPECT_EQ(s->mask.sum(1)[0].item<int64_t>(), 5);  // four words + EOT
  EXPECT_EQ(s->mask.sum(1)[1].item<int64_t>(), 2);
  EXPECT_TRUE(torch::allclose(s->words[0][4], s->pooled[0]));
  EXPECT_TRUE(torch::allclose(s->words[1][1], s->pooled[1]));
  EXPECT_EQ(s->words[1].narrow(0, 2, 3).abs().max().item<float>(), 0.0f);
  // "left" and "right" keep their own states at their position.
  absl::StatusOr<TextStates> r = e->EncodeStates({"raise your right arm"}, torch::kCPU);
  ASSERT_TRUE(r.ok());
  EXPECT_GT(Distance(r->words[0][2], s->words[0][2]), 0.1f);
  EXPECT_FALSE(e->EncodeStates({}, torch::kCPU).ok());
}

TEST(LearnedTextEncoderTest, UnknownWordsMapToUnk) {
  auto e = Make();
  ASSERT_TRUE(e);
  absl::StatusOr<WordBatch> b = e->Gather({"flurble your arm", "raise"});
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_TRUE(b->unknown[0][0].item<bool>());
  EXPECT_FALSE(b->unknown[0][1].item<bool>());
  EXPECT_EQ(b->lengths[0].item<int64_t>(), 3);
  EXPECT_EQ(b->lengths[1].item<int64_t>(), 1);
  EXPECT_EQ(b->vectors[0][0].abs().sum().item<float>(), 0.0f);
  torch::NoGradGuard no_grad;
  const torch::Tensor out = Encode(*e, {"flurble your arm", "blorp your arm", "raise your arm"});
  EXPECT_TRUE(torch::isfinite(out).all().item<bool>());
  EXPECT_TRUE(torch::allclose(out[0], out[1], 1e-5, 1e-6));  // both the UNK vector
  EXPECT_GT(Distance(out[0], out[2]), 1e-3);
}

TEST(LearnedTextEncoderTest, SynonymsAreCloseThroughTheTable) {
  auto e = Make();
  ASSERT_TRUE(e);
  torch::NoGradGuard no_grad;
  const torch::Tensor out =
      Encode(*e, {"raise your left arm", "lift your left arm", "kick your left arm"});
  const float raise_lift = Distance(out[0], out[1]);
  const float lift_kick = Distance(out[1], out[2]);
  EXPECT_LT(raise_lift, 0.1f * lift_kick) << raise_lift << " vs " << lift_kick;
}

TEST(LearnedTextEncoderTest, TruncatesToMaxTokens) {
  auto e = Make();  // max_tokens 8: 7 words + EOT
  ASSERT_TRUE(e);
  absl::StatusOr<WordBatch> b =
      e->Gather({"raise your left arm higher do not walk faster raise your leg"});
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->lengths[0].item<int64_t>(), 7);
  torch::NoGradGuard no_grad;
  const torch::Tensor long_text =
      Encode(*e, {"raise your left arm higher do not walk faster raise your leg"});
  const torch::Tensor cut = Encode(*e, {"raise your left arm higher do not"});
  EXPECT_TRUE(torch::allclose(long_text, cut, 1e-5, 1e-6));
}

TEST(LearnedTextEncoderTest, RejectsEmptyInput) {
  auto e = Make();
  ASSERT_TRUE(e);
  EXPECT_TRUE(absl::IsInvalidArgument(e->Encode({}, torch::kCPU).status()));
  absl::StatusOr<torch::Tensor> empty = e->Encode({"raise", "?! ..."}, torch::kCPU);
  EXPECT_TRUE(absl::IsInvalidArgument(empty.status()));
  EXPECT_THAT(std::string(empty.status().message()), HasSubstr("no words"));
}

TEST(LearnedTextEncoderTest, GradientsReachOnlyTheSmallTransformer) {
  auto e = Make();
  ASSERT_TRUE(e);
  e->train();
  const torch::Tensor out = Encode(*e, {"raise your left arm", "flurble faster"});
  ASSERT_TRUE(out.requires_grad());
  out.pow(2).sum().backward();
  int64_t params = 0;
  for (const auto& p : e->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<float>(), 0.0f) << p.key();
    params += p.value().numel();
  }
  EXPECT_TRUE(e->named_buffers().is_empty());
  // The gathered vectors are constants, and the table is no parameter: the
  // parameter count does not depend on the table's size.
  absl::StatusOr<WordBatch> b = e->Gather({"raise"});
  EXPECT_FALSE(b->vectors.requires_grad());
  auto bigger = Make(Table(500));
  int64_t bigger_params = 0;
  for (const auto& p : bigger->parameters()) bigger_params += p.numel();
  EXPECT_EQ(params, bigger_params);
  for (const auto& p : bigger->named_parameters())
    EXPECT_NE(p.value().size(0), bigger->table().size()) << p.key();
}

TEST(LearnedTextEncoderTest, ValidatesConfig) {
  TextEncoderConfig c = SmallConfig();
  c.width = 30;
  EXPECT_TRUE(absl::IsInvalidArgument(MakeLearnedTextEncoder(c, Table()).status()));
  c = SmallConfig();
  c.max_tokens = 1;
  EXPECT_FALSE(MakeLearnedTextEncoder(c, Table()).ok());
  c = SmallConfig();
  c.layers = 0;
  EXPECT_FALSE(MakeLearnedTextEncoder(c, Table()).ok());
  c = SmallConfig();
  c.hash = "fnv1a64:0123456789abcdef";
  EXPECT_TRUE(absl::IsFailedPrecondition(MakeLearnedTextEncoder(c, Table()).status()));
  c.hash = Table()->content_hash();
  EXPECT_TRUE(MakeLearnedTextEncoder(c, Table()).ok());
  c.kind = "bert";
  EXPECT_THAT(std::string(MakeTextEncoder(c).status().message()), HasSubstr("bert"));
}

TEST(LearnedTextEncoderTest, BuildsFromATableFile) {
  const std::string dir = testing::MakeTempDir("learned-file");
  const auto table = Table();
  std::vector<std::string> words;
  std::vector<float> vectors(table->size() * kDim);
  for (int i = 0; i < table->size(); ++i) {
    words.push_back(table->word(i));
    table->CopyRow(i, vectors.data() + i * kDim);
  }
  ASSERT_TRUE(WriteWordVectorTable(dir + "/t.safetensors", words, vectors, kDim).ok());
  TextEncoderConfig c = SmallConfig();
  c.path = dir + "/t.safetensors";
  absl::StatusOr<std::shared_ptr<TextEncoderImpl>> e = MakeTextEncoder(c);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ((*e)->kind(), "learned");
  absl::StatusOr<torch::Tensor> out = (*e)->Encode({"raise your arm"}, torch::kCPU);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->size(1), 32);

  c.path = dir + "/missing.safetensors";
  absl::StatusOr<std::shared_ptr<TextEncoderImpl>> missing = MakeTextEncoder(c);
  EXPECT_TRUE(absl::IsNotFound(missing.status()));
  EXPECT_THAT(std::string(missing.status().message()), HasSubstr("fetch_word_vectors"));
}

TEST(LearnedTextEncoderTest, RealTableWhenFetched) {
  const std::string path = DefaultWordVectorsPath();
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << path << " absent (scripts/fetch_word_vectors)";
  TextEncoderConfig c;  // defaults: width 128, 2 layers, 4 heads, empty path = default table
  absl::StatusOr<std::shared_ptr<TextEncoderImpl>> e = MakeTextEncoder(c);
  ASSERT_TRUE(e.ok()) << e.status();
  (*e)->eval();
  torch::NoGradGuard no_grad;
  absl::StatusOr<torch::Tensor> out =
      (*e)->Encode({"Raise your left arm higher!", "walk quicker", "don't kick"}, torch::kCPU);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->sizes(), (std::vector<int64_t>{3, 128}));
  int64_t params = 0;
  for (const auto& p : (*e)->parameters()) params += p.numel();
  EXPECT_LT(params, 1000000);  // the 341k x 100 table is not among them
}

}  // namespace
}  // namespace motionedit::text
