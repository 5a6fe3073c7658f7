// Training: loss terms, condition dropout, overfitting, checkpoints and
// kill-and-resume determinism (tiny preset, synthetic data, fake text).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <optional>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "absl/strings/str_split.h"
#include "model/data/dataset.h"
#include "model/data/edits.h"
#include "model/data/stats.h"
#include "model/data/synth.h"
#include "model/diffusion/sampler.h"
#include "model/nn/checkpoint.h"
#include "model/train/losses.h"
#include "model/train/trainer.h"
#include "model/train/word_dropout.h"
#include "tests/nn_test_fake_text.h"
#include "tests/test_util.h"

namespace motionedit::train {
namespace {

namespace fs = std::filesystem;

// A 16-triplet synthetic dataset in a temp dir; returns its path and the
// longest sequence.
std::string MakeDataset(const std::string& name, int* max_frames) {
  data::SynthOptions opt;
  opt.pairs = 16;
  opt.seed = 3;
  opt.num_threads = 2;
  auto all = data::GenerateTriplets(opt);
  EXPECT_TRUE(all.ok()) << all.status();
  int longest = 1;
  for (const auto& t : *all) longest = std::max(longest, std::max(t.source.num_frames, t.target.num_frames));
  *max_frames = longest;
  const std::string dir = testing::MakeTempDir(name) + "/ds";
  EXPECT_TRUE(data::WriteDataset(dir, *all, {}).ok());
  return dir;
}

TrainConfig TinyConfig(const std::string& dataset, int max_frames) {
  TrainConfig c;
  c.model = *nn::PresetConfig("tiny");
  c.model.max_frames = max_frames;
  c.dataset = dataset;
  c.batch_size = 4;
  c.steps = 8;
  c.lr = 1e-3;
  c.checkpoint_every = 3;
  c.log_every = 1;
  c.seed = 5;
  c.threads = 2;
  return c;
}

std::shared_ptr<text::TextEncoderImpl> Text() {
  torch::manual_seed(11);
  return std::make_shared<testing::FakeTextEncoder>();
}

std::unique_ptr<Trainer> MakeTrainer(const TrainConfig& c, const std::string& out, bool resume = false,
                                     std::vector<StepLog>* logs = nullptr) {
  TrainerOptions o;
  o.out_dir = out;
  o.resume = resume;
  o.text_encoder = Text();
  if (logs) o.on_step = [logs](const StepLog& l) { logs->push_back(l); };
  auto t = Trainer::Create(c, o);
  EXPECT_TRUE(t.ok()) << t.status();
  return t.ok() ? std::move(*t) : nullptr;
}

bool Finite(const torch::Tensor& t) { return t.defined() && std::isfinite(t.item<double>()); }

TEST(TrainConfigTest, ParsesAndRejects) {
  auto c = ParseTrainConfig(R"({"model": "tiny", "dataset": "ds", "batch_size": 3, "steps": 7, "ema": 0.99})", "/base");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->dataset, "/base/ds");
  EXPECT_EQ(c->batch_size, 3);
  EXPECT_EQ(c->steps, 7);
  EXPECT_DOUBLE_EQ(c->ema, 0.99);
  EXPECT_EQ(c->model.d_model, 32);
  auto obj = ParseTrainConfig(R"({"model": {"preset": "tiny", "joint_head": false}})");
  ASSERT_TRUE(obj.ok()) << obj.status();
  EXPECT_FALSE(obj->model.joint_head);
  auto bad = ParseTrainConfig(R"({"bogus": 1})");
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(std::string(bad.status().message()).find("bogus"), std::string::npos);
  EXPECT_FALSE(ParseTrainConfig(R"({"batch_size": 0})").ok());
  EXPECT_FALSE(ParseTrainConfig("{not json").ok());
  EXPECT_FALSE(ParseTrainConfig(R"({"warmup_steps": -1})").ok());
  auto round = ParseTrainConfig(TrainConfigToJson(*c));
  ASSERT_TRUE(round.ok()) << round.status();
  EXPECT_EQ(round->steps, 7);
  auto fine = ParseTrainConfig(R"({"init_from": "ck", "warmup_steps": 50})", "/base");
  ASSERT_TRUE(fine.ok()) << fine.status();
  EXPECT_EQ(fine->init_from, "/base/ck");
  EXPECT_EQ(fine->warmup_steps, 50);
  auto fine_round = ParseTrainConfig(TrainConfigToJson(*fine));
  ASSERT_TRUE(fine_round.ok()) << fine_round.status();
  EXPECT_EQ(fine_round->init_from, "/base/ck");
  EXPECT_EQ(fine_round->warmup_steps, 50);
}

TEST(TrainConfigTest, EveryKeyRoundTripsAndAWrongTypeNamesItsKey) {
  // Every field away from its default, written and read back unchanged.
  auto c = ParseTrainConfig(R"({"model": "tiny", "dataset": "ds", "batch_size": 5, "steps": 70, "epochs": 3,
      "lr": 0.003, "weight_decay": 0.01, "grad_clip": 0.5, "ema": 0.9, "checkpoint_every": 7,
      "log_every": 2, "seed": 11, "threads": 2, "device": "cuda", "drop_source": 0.1, "drop_text": 0.2,
      "drop_both": 0.3, "bucket_by_length": true, "init_from": "ck", "warmup_steps": 4,
      "lr_schedule": "cosine", "lr_final": 0.0002, "word_dropout": 0.15,
      "family_repeat": {"faster": 2, "slower": 3}, "lr_scale": {"word_attn.": 10}})", "/base");
  ASSERT_TRUE(c.ok()) << c.status();
  auto r = ParseTrainConfig(TrainConfigToJson(*c));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->model.d_model, 32);
  EXPECT_EQ(r->dataset, "/base/ds");
  EXPECT_EQ(r->batch_size, 5);
  EXPECT_EQ(r->steps, 70);
  EXPECT_EQ(r->epochs, 3);
  EXPECT_DOUBLE_EQ(r->lr, 0.003);
  EXPECT_DOUBLE_EQ(r->weight_decay, 0.01);
  EXPECT_DOUBLE_EQ(r->grad_clip, 0.5);
  EXPECT_DOUBLE_EQ(r->ema, 0.9);
  EXPECT_EQ(r->checkpoint_every, 7);
  EXPECT_EQ(r->log_every, 2);
  EXPECT_EQ(r->seed, 11u);
  EXPECT_EQ(r->threads, 2);
  EXPECT_EQ(r->device, "cuda");
  EXPECT_DOUBLE_EQ(r->drop_source, 0.1);
  EXPECT_DOUBLE_EQ(r->drop_text, 0.2);
  EXPECT_DOUBLE_EQ(r->drop_both, 0.3);
  EXPECT_TRUE(r->bucket_by_length);
  EXPECT_EQ(r->init_from, "/base/ck");
  EXPECT_EQ(r->warmup_steps, 4);
  EXPECT_EQ(r->lr_schedule, LrSchedule::kCosine);
  EXPECT_DOUBLE_EQ(r->lr_final, 0.0002);
  EXPECT_DOUBLE_EQ(r->word_dropout, 0.15);
  EXPECT_EQ(r->family_repeat, (std::map<std::string, int>{{"faster", 2}, {"slower", 3}}));
  EXPECT_EQ(r->lr_scale, (std::map<std::string, double>{{"word_attn.", 10.0}}));

  auto wrong = ParseTrainConfig(R"({"steps": "many"})");
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(std::string(wrong.status().message()).find("'steps'"), std::string::npos) << wrong.status();
  EXPECT_FALSE(ParseTrainConfig(R"({"model": 3})").ok());
}

TEST(TrainConfigTest, CosineScheduleDecaysFromLrToLrFinal) {
  auto c = ParseTrainConfig(R"({"lr": 0.001, "steps": 110, "warmup_steps": 10, "lr_schedule": "cosine", "lr_final": 0.0001})");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_NEAR(ScheduledLearningRate(*c, 5), 0.0005, 1e-12) << "the warm-up is unchanged";
  EXPECT_NEAR(ScheduledLearningRate(*c, 10), 0.001, 1e-12) << "the decay starts at the end of the warm-up";
  EXPECT_NEAR(ScheduledLearningRate(*c, 60), 0.00055, 1e-12) << "half way: the mean of lr and lr_final";
  EXPECT_NEAR(ScheduledLearningRate(*c, 110), 0.0001, 1e-12) << "the last step runs at lr_final";
  EXPECT_NEAR(ScheduledLearningRate(*c, 500), 0.0001, 1e-12) << "steps past the end stay at lr_final";
  EXPECT_GT(ScheduledLearningRate(*c, 30), ScheduledLearningRate(*c, 31)) << "it falls monotonically";
  auto round = ParseTrainConfig(TrainConfigToJson(*c));
  ASSERT_TRUE(round.ok()) << round.status();
  EXPECT_EQ(round->lr_schedule, LrSchedule::kCosine);
  EXPECT_DOUBLE_EQ(round->lr_final, 0.0001);
  c->lr_schedule = LrSchedule::kConstant;
  EXPECT_NEAR(ScheduledLearningRate(*c, 100), 0.001, 1e-12) << "constant: lr after the warm-up";

  auto bad = ParseTrainConfig(R"({"lr_schedule": "step"})");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(std::string(bad.status().message()).find("'step'"), std::string::npos) << bad.status();
  EXPECT_FALSE(ParseTrainConfig(R"({"lr": 0.001, "lr_final": 0.002, "lr_schedule": "cosine"})").ok())
      << "lr_final above lr";
}

TEST(WordDropoutTest, DropsWordsInOrderAtTheRateAndNeverEmpties) {
  const std::vector<std::string> in(400, "raise your left arm a lot higher");  // 7 words each
  EXPECT_EQ(DropWords(in, 0.0, 1), in) << "p = 0 leaves the instructions alone";
  const auto a = DropWords(in, 0.3, 7);
  EXPECT_EQ(a, DropWords(in, 0.3, 7)) << "the same seed drops the same words";
  EXPECT_NE(a, DropWords(in, 0.3, 8));
  ASSERT_EQ(a.size(), in.size());
  size_t kept = 0;
  for (const std::string& s : a) {
    ASSERT_FALSE(s.empty());
    // What is kept is a subsequence of the original words.
    std::vector<std::string> got = absl::StrSplit(s, ' '), all = absl::StrSplit(in[0], ' ');
    size_t j = 0;
    for (const std::string& w : got) {
      while (j < all.size() && all[j] != w) ++j;
      ASSERT_LT(j, all.size()) << "'" << s << "' is not the original words in order";
      ++j;
    }
    kept += got.size();
  }
  EXPECT_NEAR(static_cast<double>(kept) / (7.0 * in.size()), 0.7, 0.03) << "about 1 - p of the words stay";
  EXPECT_EQ(DropWords({"faster"}, 0.9, 3), std::vector<std::string>{"faster"}) << "a lone word is never dropped";
  EXPECT_FALSE(ParseTrainConfig(R"({"word_dropout": 1.0})").ok());
  auto c = ParseTrainConfig(R"({"word_dropout": 0.1})");
  ASSERT_TRUE(c.ok()) << c.status();
  auto round = ParseTrainConfig(TrainConfigToJson(*c));
  ASSERT_TRUE(round.ok()) << round.status();
  EXPECT_DOUBLE_EQ(round->word_dropout, 0.1);
}

TEST(TrainConfigTest, RootWeightRoundTripsAndMustBePositive) {
  // A value out of range is refused naming its key; a good one round-trips.
  auto refused = [](const char* text, const char* key) {
    auto c = ParseTrainConfig(text);
    ASSERT_FALSE(c.ok()) << text;
    EXPECT_NE(std::string(c.status().message()).find(key), std::string::npos) << c.status();
  };
  auto round = [](const char* text) {
    auto c = ParseTrainConfig(text);
    EXPECT_TRUE(c.ok()) << c.status();
    return c.ok() ? ParseTrainConfig(TrainConfigToJson(*c)) : c;
  };
  const TrainConfig defaults = *ParseTrainConfig("{}");
  EXPECT_DOUBLE_EQ(defaults.root_weight, 1.0) << "the plain MSE by default";
  EXPECT_DOUBLE_EQ(defaults.heading_weight, 1.0);
  EXPECT_EQ(defaults.lambda_heading, 0.0);
  EXPECT_EQ(defaults.lambda_velocity, 0.0);
  refused(R"({"root_weight": 0})", "root_weight");
  refused(R"({"root_weight": -2})", "root_weight");
  refused(R"({"heading_weight": 0})", "heading_weight");
  refused(R"({"lambda_heading": -1})", "lambda_heading");
  refused(R"({"lambda_velocity": -0.5})", "lambda_velocity");
  auto r = round(R"({"root_weight": 8})");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_DOUBLE_EQ(r->root_weight, 8.0);
  auto h = round(R"({"heading_weight": 4})");
  ASSERT_TRUE(h.ok()) << h.status();
  EXPECT_DOUBLE_EQ(h->heading_weight, 4.0);
  auto v = round(R"({"lambda_velocity": 3})");
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_DOUBLE_EQ(v->lambda_velocity, 3.0);
}

TEST(TrainConfigTest, EditWeightRoundTripsAndNeedsTheRetimedSource) {
  auto d = ParseTrainConfig("{}");
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_DOUBLE_EQ(d->edit_weight, 1.0) << "off by default";
  for (const char* bad : {R"({"edit_weight": 0})", R"({"edit_threshold": -1})",
                          R"({"edit_weight": 4, "model": {"preset": "tiny", "retime_source": false}})"}) {
    auto c = ParseTrainConfig(bad);
    ASSERT_FALSE(c.ok()) << bad;
    EXPECT_NE(std::string(c.status().message()).find("edit_"), std::string::npos) << c.status();
  }
  auto c = ParseTrainConfig(
      R"({"edit_weight": 4, "edit_threshold": 0.5, "model": {"preset": "tiny", "retime_source": true}})");
  ASSERT_TRUE(c.ok()) << c.status();
  auto round = ParseTrainConfig(TrainConfigToJson(*c));
  ASSERT_TRUE(round.ok()) << round.status();
  EXPECT_DOUBLE_EQ(round->edit_weight, 4.0);
  EXPECT_DOUBLE_EQ(round->edit_threshold, 0.5);
}

TEST(LossesTest, EditElementWeightCountsTheChangedElements) {
  torch::Tensor change = torch::tensor({0.0f, 0.1f, -0.3f, 2.0f, -0.25f}).view({1, 1, 5});
  const torch::Tensor w = EditElementWeight(change, 5.0, 0.25);
  EXPECT_TRUE(torch::equal(w, torch::tensor({1.0f, 1.0f, 5.0f, 5.0f, 1.0f}).view({1, 1, 5}))) << w;
  // Per-element weights in MaskedMse: pred 0, target 1 everywhere.
  const torch::Tensor mask = torch::ones({1, 1}, torch::kBool);
  EXPECT_NEAR(MaskedMse(torch::zeros({1, 1, 5}), torch::ones({1, 1, 5}), mask, w).item<double>(), 13.0 / 5.0, 1e-6);
}

TEST(LossesTest, ConditionDropoutRates) {
  at::Generator gen = diffusion::MakeGenerator(42);
  const int64_t n = 200000;
  DropMasks d = SampleConditionDropout(n, gen);
  const torch::Tensor s = d.drop_source, t = d.drop_text;
  const double source_only = (s & ~t).sum().item<double>() / n;
  const double text_only = (t & ~s).sum().item<double>() / n;
  const double both = (s & t).sum().item<double>() / n;
  EXPECT_NEAR(source_only, 0.05, 0.005);
  EXPECT_NEAR(text_only, 0.05, 0.005);
  EXPECT_NEAR(both, 0.15, 0.005);
}

TEST(LossesTest, MaskedMseIgnoresPadding) {
  torch::Tensor pred = torch::zeros({1, 3, 2}), target = torch::zeros({1, 3, 2});
  target[0][2] = 100.0;  // padding frame
  target[0][0][0] = 2.0;
  torch::Tensor mask = torch::tensor({true, true, false}).view({1, 3});
  EXPECT_NEAR(MaskedMse(pred, target, mask).item<double>(), 4.0 / 4.0, 1e-6);
  // Channel weights scale each channel's squared errors; the denominator
  // (valid frames x channels) does not change.
  target[0][1][1] = 1.0;
  EXPECT_NEAR(MaskedMse(pred, target, mask).item<double>(), 5.0 / 4.0, 1e-6);
  EXPECT_NEAR(MaskedMse(pred, target, mask, torch::tensor({3.0f, 1.0f})).item<double>(), 13.0 / 4.0, 1e-6);
  EXPECT_NEAR(MaskedMse(pred, target, mask, torch::tensor({1.0f, 0.5f})).item<double>(), 4.5 / 4.0, 1e-6);
  // Similarity: all rows dropped -> 0; labels -1 ignored.
  torch::Tensor logits = torch::randn({2, 3, 3});
  torch::Tensor labels = torch::tensor({0, 1, -1, 2, -1, -1}, torch::kInt64).view({2, 3});
  EXPECT_EQ(SimilarityLoss(logits, labels, torch::tensor({false, false})).item<double>(), 0.0);
  EXPECT_GT(SimilarityLoss(logits, labels, {}).item<double>(), 0.0);
  // Joint regression: only kept rows count.
  torch::Tensor p = torch::zeros({2, 126}), y = torch::ones({2, 126});
  y[1] = 3.0;
  EXPECT_NEAR(JointRegressionLoss(p, y, torch::tensor({true, false})).item<double>(), 1.0, 1e-6);
  EXPECT_NEAR(JointRegressionLoss(p, y, {}).item<double>(), 5.0, 1e-6);
}

TEST(LossesTest, HeadingChangeAnglesReadTheTurnOfEachFrame) {
  // The 6D of Rz(a) (rows 0 and 1: c -s 0 s c 0) for a few angles, both
  // signs and past 90 degrees, gives back a; a scaled 6D (off a rotation)
  // gives the same angle.
  const std::vector<double> angles = {0.0, 0.01, -0.02, 1.0, -2.5};
  torch::Tensor six = torch::zeros({1, 5, 6});
  for (int f = 0; f < 5; ++f) {
    const double c = std::cos(angles[f]), s = std::sin(angles[f]);
    const double k = f == 3 ? 1.3 : 1.0;
    six[0][f][0] = k * c;
    six[0][f][1] = -k * s;
    six[0][f][3] = k * s;
    six[0][f][4] = k * c;
    six[0][f][5] = 0.0;
  }
  const torch::Tensor a = HeadingChangeAngles(six);
  ASSERT_EQ(a.sizes(), (std::vector<int64_t>{1, 5, 1}));
  for (int f = 0; f < 5; ++f) EXPECT_NEAR(a[0][f][0].item<double>(), angles[f], 1e-6) << f;
}

TEST(LossesTest, TextClassLossCountsKeptRowsWithALabel) {
  // Three rows: one kept with family 2, one kept without a family (-1), one
  // with family 0 whose text is dropped. Only the first counts.
  const torch::Tensor logits = torch::tensor({0.0, 1.0, 2.0, 5.0, 0.0, 0.0, 9.0, 0.0, 0.0}).view({3, 3});
  const torch::Tensor families = torch::tensor({int64_t{2}, int64_t{-1}, int64_t{0}});
  const torch::Tensor keep = torch::tensor({true, true, false});
  const double expect = -std::log(std::exp(2.0) / (1 + std::exp(1.0) + std::exp(2.0)));
  EXPECT_NEAR(TextClassLoss(logits, families, keep).item<double>(), expect, 1e-5);
  EXPECT_EQ(TextClassLoss(logits, families, torch::zeros({3}, torch::kBool)).item<double>(), 0.0);
}

TEST(LossesTest, TrajectoryLossGrowsWithDriftNotWithJitter) {
  // Four real frames and a padding frame; an error of 0.1 m on the x delta of
  // every frame (a bias) against the same size alternating in sign (jitter):
  // equal MSE, but the running sums drift 0.1, 0.2, 0.3, 0.4 m in the first
  // case (mean square 0.075) and 0.1, 0, 0.1, 0 in the second (0.005).
  torch::Tensor target = torch::zeros({1, 5, 3});
  target[0][4] = 100.0;  // padding
  const torch::Tensor mask = torch::tensor({true, true, true, true, false}).view({1, 5});
  torch::Tensor bias = target.clone(), jitter = target.clone();
  for (int f = 0; f < 4; ++f) {
    bias[0][f][0] = 0.1;
    jitter[0][f][0] = f % 2 == 0 ? 0.1 : -0.1;
  }
  EXPECT_NEAR(TrajectoryLoss(bias, target, mask).item<double>(), 0.075, 1e-6);
  EXPECT_NEAR(TrajectoryLoss(jitter, target, mask).item<double>(), 0.005, 1e-6);
  EXPECT_NEAR(MaskedMse(bias, target, mask).item<double>(), MaskedMse(jitter, target, mask).item<double>(), 1e-7);
  EXPECT_EQ(TrajectoryLoss(target, target, mask).item<double>(), 0.0);
  EXPECT_EQ(TrajectoryLoss(bias, target, torch::zeros({1, 5}, torch::kBool)).item<double>(), 0.0);
}

TEST(LossesTest, VelocityLossSeesASwingNotAnOffset) {
  // Four real frames and a padding frame, 3 channels. An offset of 0.1 on
  // every frame changes no frame-to-frame step; a swing of the same size
  // (+0.1, -0.1, ...) changes each of the three real steps by 0.2 on one
  // channel: 3 x 0.04 over 3 pairs x 3 channels. The padding frame, far off
  // in the target, is not a pair.
  torch::Tensor target = torch::zeros({1, 5, 3});
  target[0][4] = 100.0;
  const torch::Tensor mask = torch::tensor({true, true, true, true, false}).view({1, 5});
  torch::Tensor offset = target.clone(), swing = target.clone();
  swing[0][4] = 0.0;
  for (int f = 0; f < 4; ++f) {
    offset[0][f] = 0.1;
    swing[0][f][0] = f % 2 == 0 ? 0.1 : -0.1;
  }
  EXPECT_NEAR(VelocityLoss(offset, target, mask).item<double>(), 0.0, 1e-9);
  EXPECT_NEAR(VelocityLoss(swing, target, mask).item<double>(), 0.12 / 9, 1e-7);
  EXPECT_GT(MaskedMse(offset, target, mask).item<double>(), MaskedMse(swing, target, mask).item<double>());
  EXPECT_EQ(VelocityLoss(swing, target, torch::zeros({1, 5}, torch::kBool)).item<double>(), 0.0);
  EXPECT_EQ(VelocityLoss(swing.narrow(1, 0, 1), target.narrow(1, 0, 1), mask.narrow(1, 0, 1)).item<double>(), 0.0);
}

TEST(LossesTest, TextJointLossIsTheCrossEntropyOfTheKeptRows) {
  const torch::Tensor changed = torch::tensor({1.0f, 0.0f, 1.0f, 0.0f, 0.0f, 1.0f}).view({2, 3});
  // Logits of 0 say 1/2 everywhere: ln 2 whatever the labels.
  EXPECT_NEAR(TextJointLoss(torch::zeros({2, 3}), changed, {}).item<double>(), std::log(2.0), 1e-6);
  // Confident and right: near 0; confident and wrong: large.
  const torch::Tensor right = (changed * 2 - 1) * 20;
  EXPECT_LT(TextJointLoss(right, changed, {}).item<double>(), 1e-6);
  EXPECT_GT(TextJointLoss(-right, changed, {}).item<double>(), 10.0);
  // A row left out counts nothing, however wrong it is.
  torch::Tensor mixed = right.clone();
  mixed[1] = -right[1];
  const torch::Tensor first = torch::tensor({true, false});
  EXPECT_LT(TextJointLoss(mixed, changed, first).item<double>(), 1e-6);
  EXPECT_EQ(TextJointLoss(mixed, changed, torch::zeros({2}, torch::kBool)).item<double>(), 0.0);
}

// Rows without their instruction teach the auxiliary heads nothing: with
// every row's text dropped (and no source dropped) both terms are zero, as
// they are with every source dropped.
TEST(TrainerTest, AuxiliaryTermsSkipRowsWithoutTextOrSource) {
  int frames = 0;
  const std::string ds = MakeDataset("train-aux-drop", &frames);
  const std::string root = testing::MakeTempDir("train-aux-drop-out");
  for (const char* which : {"text", "source"}) {
    TrainConfig c = TinyConfig(ds, frames);
    c.drop_both = 0;
    c.drop_text = std::string(which) == "text" ? 1.0 : 0.0;
    c.drop_source = std::string(which) == "source" ? 1.0 : 0.0;
    auto t = MakeTrainer(c, root + "/" + which);
    ASSERT_TRUE(t);
    auto b = t->NextBatch();
    ASSERT_TRUE(b.ok()) << b.status();
    auto l = t->ComputeLoss(*b, 1);
    ASSERT_TRUE(l.ok()) << l.status();
    EXPECT_EQ(l->similarity.item<double>(), 0.0) << which;
    EXPECT_EQ(l->aux.item<double>(), 0.0) << which;
    EXPECT_GT(l->diffusion.item<double>(), 0.0) << which;
  }
}

// source_residual: L_diff learns target − source. A fresh model's output
// layer is zero, so with x0 prediction its diffusion loss is the mean square
// of the variable itself: of the difference, not of the target.
TEST(TrainerTest, SourceResidualLearnsTheDifference) {
  int frames = 0;
  const std::string ds = MakeDataset("train-residual", &frames);
  const std::string root = testing::MakeTempDir("train-residual-out");
  for (bool residual : {false, true}) {
    TrainConfig c = TinyConfig(ds, frames);
    c.model.prediction = diffusion::Prediction::kX0;
    c.model.retime_source = true;
    c.model.source_residual = residual;
    auto t = MakeTrainer(c, root + (residual ? "/on" : "/off"));
    ASSERT_TRUE(t);
    auto b = t->NextBatch();
    ASSERT_TRUE(b.ok()) << b.status();
    ASSERT_EQ(b->source.size(1), b->target.size(1));  // retimed: the same frames
    auto l = t->ComputeLoss(*b, 5);
    ASSERT_TRUE(l.ok()) << l.status();
    const torch::Tensor m = b->target_mask.unsqueeze(-1).to(torch::kFloat);
    const torch::Tensor var = residual ? (b->target - b->source) * m : b->target;
    const double expect = MaskedMse(torch::zeros_like(var), var, b->target_mask, {}).item<double>();
    EXPECT_NEAR(l->diffusion.item<double>(), expect, 1e-5 * std::max(1.0, expect)) << residual;
    if (residual) {
      const double plain = MaskedMse(torch::zeros_like(var), b->target, b->target_mask, {}).item<double>();
      EXPECT_LT(expect, 0.9 * plain);  // the difference is smaller than the target
    }
  }
}

// edit_weight: a fresh residual model predicts 0, so L_diff is the weighted
// mean square of target − source, the changed elements counting edit_weight
// times.
TEST(TrainerTest, EditWeightWeighsWhatTheEditChanges) {
  int frames = 0;
  const std::string ds = MakeDataset("train-editw", &frames);
  const std::string root = testing::MakeTempDir("train-editw-out");
  TrainConfig c = TinyConfig(ds, frames);
  c.model.prediction = diffusion::Prediction::kX0;
  c.model.retime_source = true;
  c.model.source_residual = true;
  c.edit_weight = 5.0;
  c.edit_threshold = 0.25;
  auto t = MakeTrainer(c, root + "/w5");
  ASSERT_TRUE(t);
  auto b = t->NextBatch();
  ASSERT_TRUE(b.ok()) << b.status();
  auto l = t->ComputeLoss(*b, 5);
  ASSERT_TRUE(l.ok()) << l.status();
  const torch::Tensor m = b->target_mask.unsqueeze(-1).to(torch::kFloat);
  const torch::Tensor var = (b->target - b->source) * m;
  const torch::Tensor changed = (var.abs() > 0.25).to(torch::kFloat) * m;
  const double share = changed.sum().item<double>() / (m.sum().item<double>() * var.size(-1));
  EXPECT_GT(share, 0.001) << "the tiny data's edits change something";
  EXPECT_LT(share, 0.9) << "and keep something";
  const double plain = MaskedMse(torch::zeros_like(var), var, b->target_mask).item<double>();
  const double in_edit = ((var.pow(2) * changed).sum() / (m.sum() * var.size(-1))).item<double>();
  EXPECT_NEAR(l->diffusion.item<double>(), plain + 4.0 * in_edit, 1e-5 * std::max(1.0, plain + 4.0 * in_edit));
}

// `term` of the loss l is finite and positive, and l's total is the paper's
// terms (for c's weights) plus weight x term.
void ExpectTermAddsToThePaperLoss(const LossTerms& l, const TrainConfig& c, torch::Tensor LossTerms::*term,
                                  double weight) {
  ASSERT_TRUE(Finite(l.*term));
  EXPECT_GT((l.*term).item<double>(), 0.0);
  const double rest =
      l.diffusion.item<double>() + c.model.lambda_sim * l.similarity.item<double>() + c.model.lambda_aux * l.aux.item<double>();
  EXPECT_NEAR(l.total.item<double>() - rest, weight * (l.*term).item<double>(), 1e-5);
}

// The loss terms of a new trainer for `c` (in `out`) on its first batch.
absl::StatusOr<LossTerms> FirstBatchLoss(const TrainConfig& c, const std::string& out) {
  auto t = MakeTrainer(c, out);
  if (!t) return absl::InternalError("no trainer");
  auto b = t->NextBatch();
  if (!b.ok()) return b.status();
  return t->ComputeLoss(*b, 1);
}

TEST(TrainerTest, LossTermsFollowTheHeads) {
  int frames = 0;
  const std::string ds = MakeDataset("train-terms", &frames);
  const std::string root = testing::MakeTempDir("train-terms-out");
  TrainConfig c = TinyConfig(ds, frames);
  {
    auto t = MakeTrainer(c, root + "/a");
    ASSERT_TRUE(t);
    auto b = t->NextBatch();
    ASSERT_TRUE(b.ok()) << b.status();
    // Step seed 5 keeps every row's source and text (seed 1 drops one or the
    // other on all four rows, leaving the auxiliary heads nothing to learn).
    auto l = t->ComputeLoss(*b, 5);
    ASSERT_TRUE(l.ok()) << l.status();
    EXPECT_TRUE(Finite(l->total) && Finite(l->diffusion) && Finite(l->similarity) && Finite(l->aux));
    EXPECT_GT(l->similarity.item<double>(), 0.0);
    EXPECT_GT(l->aux.item<double>(), 0.0);
    const double expect = l->diffusion.item<double>() + c.model.lambda_sim * l->similarity.item<double>() +
                          c.model.lambda_aux * l->aux.item<double>();
    EXPECT_NEAR(l->total.item<double>(), expect, 1e-5);
    EXPECT_FALSE(l->trajectory.defined());  // lambda_traj 0: the paper's objective
  }
  for (const char* prediction : {"x0", "epsilon"}) {
    // The trajectory term, on the de-standardised root channels of x0 (or of
    // the x0 implied by a predicted epsilon).
    TrainConfig d = c;
    d.model.prediction = *diffusion::ParsePrediction(prediction);
    d.model.lambda_traj = 0.5;
    auto round = nn::ParseModelConfig(nn::ModelConfigToJson(d.model));
    ASSERT_TRUE(round.ok()) << round.status();
    EXPECT_EQ(round->lambda_traj, 0.5);
    auto l = FirstBatchLoss(d, root + "/traj-" + prediction);
    ASSERT_TRUE(l.ok()) << l.status();
    ExpectTermAddsToThePaperLoss(*l, d, &LossTerms::trajectory, 0.5);
  }
  {
    // root_weight > 1 adds (w - 1) x the root channels' share to L_diff only.
    auto plain = MakeTrainer(c, root + "/rw1");
    TrainConfig d = c;
    d.root_weight = 6.0;
    auto weighted = MakeTrainer(d, root + "/rw6");
    ASSERT_TRUE(plain && weighted);
    auto l1 = plain->ComputeLoss(*plain->NextBatch(), 1);
    auto l6 = weighted->ComputeLoss(*weighted->NextBatch(), 1);
    ASSERT_TRUE(l1.ok() && l6.ok());
    EXPECT_GT(l6->diffusion.item<double>(), l1->diffusion.item<double>() * (1 + 1e-4));
    EXPECT_LT(l6->diffusion.item<double>(), 6.0 * l1->diffusion.item<double>());
    EXPECT_NEAR(l6->aux.item<double>(), l1->aux.item<double>(), 1e-6);
    // heading_weight does the same on the heading-change channels [9:15]:
    // other channels than root_weight's, so the two add up.
    TrainConfig h = c;
    h.heading_weight = 6.0;
    TrainConfig both = d;
    both.heading_weight = 6.0;
    auto heading = MakeTrainer(h, root + "/hw6");
    auto two = MakeTrainer(both, root + "/rw6hw6");
    ASSERT_TRUE(heading && two);
    auto lh = heading->ComputeLoss(*heading->NextBatch(), 1);
    auto l66 = two->ComputeLoss(*two->NextBatch(), 1);
    ASSERT_TRUE(lh.ok() && l66.ok());
    const double plain_d = l1->diffusion.item<double>();
    EXPECT_GT(lh->diffusion.item<double>(), plain_d * (1 + 1e-4));
    EXPECT_GT(std::abs(lh->diffusion.item<double>() - l6->diffusion.item<double>()), 1e-4 * plain_d);
    EXPECT_NEAR(l66->diffusion.item<double>() - plain_d,
                (l6->diffusion.item<double>() - plain_d) + (lh->diffusion.item<double>() - plain_d), 1e-4 * plain_d);
    EXPECT_FALSE(l1->heading.defined());  // lambda_heading 0: off
  }
  for (const char* prediction : {"x0", "epsilon"}) {
    // The summed-heading term, on the angles of the de-standardised heading
    // channels of x0 (or of the x0 implied by a predicted epsilon); L_diff
    // and the other terms do not change.
    TrainConfig d = c;
    d.model.prediction = *diffusion::ParsePrediction(prediction);
    auto plain = MakeTrainer(d, root + "/hs0-" + prediction);
    d.lambda_heading = 2.0;
    auto round = ParseTrainConfig(TrainConfigToJson(d));
    ASSERT_TRUE(round.ok()) << round.status();
    EXPECT_EQ(round->lambda_heading, 2.0);
    auto t = MakeTrainer(d, root + "/hs-" + prediction);
    ASSERT_TRUE(plain && t);
    auto l0 = plain->ComputeLoss(*plain->NextBatch(), 1);
    auto l = t->ComputeLoss(*t->NextBatch(), 1);
    ASSERT_TRUE(l0.ok() && l.ok()) << l.status();
    ASSERT_TRUE(Finite(l->heading)) << prediction;
    EXPECT_GT(l->heading.item<double>(), 0.0);
    EXPECT_FALSE(l->trajectory.defined());
    EXPECT_NEAR(l->diffusion.item<double>(), l0->diffusion.item<double>(), 1e-6);
    EXPECT_NEAR(l->total.item<double>(), l0->total.item<double>() + 2.0 * l->heading.item<double>(), 1e-5)
        << prediction;
    // The velocity term likewise, on the body channels of the same x0.
    TrainConfig v = d;
    v.lambda_heading = 0;
    v.lambda_velocity = 3.0;
    auto lv = FirstBatchLoss(v, root + "/vel-" + prediction);
    ASSERT_TRUE(lv.ok()) << lv.status();
    ExpectTermAddsToThePaperLoss(*lv, v, &LossTerms::velocity, 3.0);
    EXPECT_FALSE(lv->heading.defined());
    EXPECT_FALSE(l0->velocity.defined());
    EXPECT_NEAR(lv->diffusion.item<double>(), l0->diffusion.item<double>(), 1e-6) << prediction;
  }
  {
    TrainConfig d = c;
    d.model.joint_head = false;
    d.model.similarity_head = false;
    auto t = MakeTrainer(d, root + "/b");
    ASSERT_TRUE(t);
    auto l = t->ComputeLoss(*t->NextBatch(), 1);
    ASSERT_TRUE(l.ok()) << l.status();
    EXPECT_FALSE(l->aux.defined());
    EXPECT_FALSE(l->similarity.defined());
    EXPECT_NEAR(l->total.item<double>(), l->diffusion.item<double>(), 1e-7);
  }
  {
    TrainConfig d = c;
    d.model.joint_target = "l2";
    d.model.prediction = diffusion::Prediction::kX0;
    auto t = MakeTrainer(d, root + "/c");
    ASSERT_TRUE(t);
    auto l = t->ComputeLoss(*t->NextBatch(), 1);
    ASSERT_TRUE(l.ok()) << l.status();
    EXPECT_TRUE(Finite(l->aux) && Finite(l->total));
  }
}

TEST(TrainerTest, LossDecreasesWhenOverfitting) {
  int frames = 0;
  const std::string ds = MakeDataset("train-overfit", &frames);
  const std::string root = testing::MakeTempDir("train-overfit-out");
  TrainConfig c = TinyConfig(ds, frames);
  c.batch_size = 2;
  c.steps = 40;
  c.lr = 3e-3;
  c.checkpoint_every = 1000;
  auto t = MakeTrainer(c, root + "/a");
  ASSERT_TRUE(t);
  // A fixed batch and fixed randomness, evaluated before and after training on it.
  auto batch = t->NextBatch();
  ASSERT_TRUE(batch.ok());
  auto eval = [&]() {
    double sum = 0;
    for (uint64_t s = 100; s < 104; ++s) sum += t->ComputeLoss(*batch, s)->total.item<double>();
    return sum / 4;
  };
  const double before = eval();
  torch::optim::AdamW opt(t->model()->parameters(), torch::optim::AdamWOptions(3e-3));
  t->model()->train();
  for (int i = 0; i < 40; ++i) {
    opt.zero_grad();
    auto l = t->ComputeLoss(*batch, 1000 + i);
    ASSERT_TRUE(l.ok());
    l->total.backward();
    opt.step();
  }
  const double after = eval();
  EXPECT_LT(after, 0.8 * before) << "before " << before << " after " << after;
}

TEST(TrainerTest, CheckpointEveryKIsLoadable) {
  int frames = 0;
  const std::string ds = MakeDataset("train-ckpt", &frames);
  const std::string out = testing::MakeTempDir("train-ckpt-out") + "/run";
  TrainConfig c = TinyConfig(ds, frames);
  c.ema = 0.9;
  auto t = MakeTrainer(c, out);
  ASSERT_TRUE(t);
  ASSERT_TRUE(t->RunUntil(4).ok());
  EXPECT_TRUE(fs::exists(out + "/latest"));
  EXPECT_TRUE(fs::exists(out + "/state-3/optimizer.pt"));
  EXPECT_TRUE(fs::exists(out + "/state-3/trainer_state.json"));
  auto ck = nn::LoadCheckpoint(out + "/checkpoint", Text());
  ASSERT_TRUE(ck.ok()) << ck.status();
  EXPECT_EQ(ck->metadata["step"], "3");
  EXPECT_EQ(ck->metadata["weights"], "ema");
  EXPECT_TRUE(ck->target_stats.has_value());
  // Starting over in a directory with a run needs --resume.
  TrainerOptions o;
  o.out_dir = out;
  o.text_encoder = Text();
  EXPECT_FALSE(Trainer::Create(c, o).ok());
}

// One epoch of batches: each item's length, batch by batch.
std::vector<std::vector<int64_t>> EpochLengths(Trainer& t) {
  std::vector<std::vector<int64_t>> out;
  while (t.epoch() == 0) {
    auto b = t.NextBatch();
    EXPECT_TRUE(b.ok()) << b.status();
    if (!b.ok()) break;
    torch::Tensor len = torch::maximum(b->source_mask.sum(1), b->target_mask.sum(1));
    out.emplace_back(len.data_ptr<int64_t>(), len.data_ptr<int64_t>() + len.numel());
  }
  return out;
}

TEST(TrainerTest, LengthBucketsCutPaddingAndKeepEverySample) {
  int frames = 0;
  const std::string ds = MakeDataset("train-buckets", &frames);
  const std::string root = testing::MakeTempDir("train-buckets-out");
  TrainConfig c = TinyConfig(ds, frames);
  c.batch_size = 3;
  auto plain = MakeTrainer(c, root + "/plain");
  c.bucket_by_length = true;
  auto bucketed = MakeTrainer(c, root + "/bucketed");
  ASSERT_TRUE(plain && bucketed);
  const auto a = EpochLengths(*plain), b = EpochLengths(*bucketed);
  std::vector<int64_t> all_a, all_b;
  int64_t padded_a = 0, padded_b = 0;
  for (const auto& v : a) all_a.insert(all_a.end(), v.begin(), v.end()), padded_a += *std::max_element(v.begin(), v.end()) * v.size();
  for (const auto& v : b) all_b.insert(all_b.end(), v.begin(), v.end()), padded_b += *std::max_element(v.begin(), v.end()) * v.size();
  // The bucketed epoch holds exactly the training samples once (the plain
  // one's last batch may borrow from the next epoch), in whole batches with a
  // smaller last one, and no two batches' length ranges interleave (the whole
  // epoch fits one window here).
  std::sort(all_b.begin(), all_b.end());
  std::vector<int64_t> first_epoch(all_a.begin(), all_a.begin() + all_b.size());
  std::sort(first_epoch.begin(), first_epoch.end());
  EXPECT_EQ(all_b, first_epoch);
  for (size_t i = 0; i + 1 < b.size(); ++i) EXPECT_EQ(b[i].size(), 3u);
  EXPECT_LE(b.back().size(), 3u);
  for (size_t i = 0; i < b.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j)
      if (i != j && *std::min_element(b[i].begin(), b[i].end()) < *std::min_element(b[j].begin(), b[j].end())) {
        EXPECT_LE(*std::max_element(b[i].begin(), b[i].end()), *std::min_element(b[j].begin(), b[j].end()));
      }
  EXPECT_LT(padded_b, padded_a);
  // The order is a function of seed and epoch: a second trainer repeats it.
  auto again = MakeTrainer(c, root + "/again");
  EXPECT_EQ(EpochLengths(*again), b);
}

// Runs config `c` into root/a; returns its checkpoint's tensors (empty on failure).
std::map<std::string, torch::Tensor> TrainedTensors(const TrainConfig& c, const std::string& root) {
  auto a = MakeTrainer(c, root + "/a");
  if (!a || !a->Run().ok()) return {};
  auto saved = nn::LoadCheckpoint(root + "/a/checkpoint", Text());
  EXPECT_TRUE(saved.ok()) << saved.status();
  return saved.ok() ? nn::CheckpointTensors(saved->model) : std::map<std::string, torch::Tensor>{};
}

// Why a trainer for `c` cannot be created in `out` ("" if it can).
std::string RefusalOf(const TrainConfig& c, const std::string& out) {
  TrainerOptions o;
  o.out_dir = out;
  o.text_encoder = Text();
  auto t = Trainer::Create(c, o);
  return t.ok() ? "" : std::string(t.status().message());
}

// An init_from pair: the tiny config of dataset `name` (edited by `base`)
// trained into root/a, and a trainer in root/b of that config edited by
// `next`, started from root/a's checkpoint (null if either failed).
struct InitFromRun {
  TrainConfig base, next;
  std::string root;
  std::map<std::string, torch::Tensor> want;  // root/a's checkpoint
  std::unique_ptr<Trainer> b;
};
InitFromRun StartFrom(const std::string& name, const std::function<void(TrainConfig&)>& base,
                      const std::function<void(TrainConfig&)>& next, std::vector<StepLog>* logs = nullptr) {
  InitFromRun r;
  int frames = 0;
  const std::string ds = MakeDataset(name, &frames);
  r.root = testing::MakeTempDir(name + "-out");
  r.base = TinyConfig(ds, frames);
  base(r.base);
  r.want = TrainedTensors(r.base, r.root);
  EXPECT_FALSE(r.want.empty());
  r.next = r.base;
  r.next.init_from = r.root + "/a/checkpoint";
  next(r.next);
  if (!r.want.empty()) r.b = MakeTrainer(r.next, r.root + "/b", false, logs);
  return r;
}

// Every tensor of t's model equals want's, but those `is_new` names, each
// handed to `check_new`; returns how many those are.
int ExpectCopiedBut(Trainer& t, const std::map<std::string, torch::Tensor>& want,
                    const std::function<bool(const std::string&)>& is_new,
                    const std::function<void(const std::string&, const torch::Tensor&)>& check_new) {
  int n = 0;
  for (const auto& [name, tensor] : nn::CheckpointTensors(t.model())) {
    if (is_new(name)) {
      ++n;
      check_new(name, tensor);
      continue;
    }
    const auto it = want.find(name);
    EXPECT_TRUE(it != want.end()) << name;
    if (it != want.end()) {
      EXPECT_TRUE(torch::equal(tensor, it->second)) << name;
    }
  }
  return n;
}

void ExpectZero(const std::string& name, const torch::Tensor& t) {
  EXPECT_EQ(t.abs().max().item<float>(), 0.0f) << name << " starts at zero";
}

bool Nothing(const std::string&) { return false; }

// After a backward pass: each named parameter of t's model has a gradient
// that is not all zero.
void ExpectGradientsReach(Trainer& t, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    bool found = false;
    for (const auto& p : t.model()->named_parameters(/*recurse=*/true)) {
      if (p.key() != name) continue;
      found = true;
      ASSERT_TRUE(p.value().grad().defined()) << name;
      EXPECT_GT(p.value().grad().abs().max().item<double>(), 0.0) << name;
    }
    EXPECT_TRUE(found) << name;
  }
}

// A model started from `plain`'s checkpoint with init_from: every tensor is
// plain's, unchanged, but the `added` new ones whose names start with prefix.
void ExpectInitFromAdds(Trainer& from, const std::map<std::string, torch::Tensor>& plain, const std::string& prefix,
                        int added) {
  const auto is_new = [&prefix](const std::string& name) { return name.rfind(prefix, 0) == 0; };
  EXPECT_EQ(ExpectCopiedBut(from, plain, is_new, [](const std::string&, const torch::Tensor&) {}), added) << prefix;
}

// The loss term `term` of a trainer for `c` with every instruction dropped.
double TermWithoutText(TrainConfig c, const std::string& out, torch::Tensor LossTerms::*term) {
  c.drop_text = 1.0;
  auto t = MakeTrainer(c, out);
  if (!t) return -1;
  auto b = t->NextBatch();
  if (!b.ok()) return -1;
  auto l = t->ComputeLoss(*b, 1);
  return l.ok() ? ((*l).*term).item<double>() : -1;
}

// One epoch's instructions, batch after batch (bucketed, so the epoch ends exactly).
std::multiset<std::string> EpochInstructions(Trainer& t) {
  std::multiset<std::string> out;
  while (t.epoch() == 0) {
    auto b = t.NextBatch();
    EXPECT_TRUE(b.ok()) << b.status();
    if (!b.ok()) break;
    out.insert(b->instructions.begin(), b->instructions.end());
  }
  return out;
}

TEST(TrainerTest, FamilyRepeatOversamplesANamedFamily) {
  int frames = 0;
  const std::string ds = MakeDataset("train-repeat", &frames);
  const std::string root = testing::MakeTempDir("train-repeat-out");
  auto dataset = data::Dataset::Load(ds);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  const std::vector<size_t> train = dataset->Split("train");
  ASSERT_GE(train.size(), 4u);
  const std::string family = dataset->info(train[0]).family;
  TrainConfig c = TinyConfig(ds, frames);
  c.batch_size = 3;
  c.bucket_by_length = true;
  c.family_repeat = {{family, 3}};
  auto t = MakeTrainer(c, root + "/repeat");
  ASSERT_TRUE(t);
  // Each train triplet of `family` comes three times per epoch, every other one once.
  std::multiset<std::string> expected;
  int named = 0;
  for (size_t i : train) {
    const bool in_family = dataset->info(i).family == family;
    named += in_family;
    for (int k = 0; k < (in_family ? 3 : 1); ++k) expected.insert(dataset->info(i).instruction);
  }
  ASSERT_GE(named, 1);
  EXPECT_EQ(EpochInstructions(*t), expected);
  EXPECT_EQ(expected.size(), train.size() + 2u * named);

  c.family_repeat = {{"no_such_family", 2}};
  EXPECT_NE(RefusalOf(c, root + "/unknown").find("'no_such_family'"), std::string::npos);
  auto zero = ParseTrainConfig(R"({"family_repeat": {"faster": 0}})");
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(std::string(zero.status().message()).find("family_repeat['faster']"), std::string::npos);
}

TEST(TrainerTest, InitFromStartsANewRunFromACheckpoint) {
  std::vector<StepLog> logs;
  auto r = StartFrom("train-init", [](TrainConfig&) {}, [](TrainConfig& n) { n.warmup_steps = 4; }, &logs);
  ASSERT_TRUE(r.b);
  const TrainConfig &c = r.base, &fine = r.next;
  const std::string& root = r.root;
  auto& b = r.b;
  EXPECT_EQ(b->step(), 0) << "a new run: the step count starts again";
  EXPECT_EQ(nn::CheckpointTensors(b->model()).size(), r.want.size());
  EXPECT_EQ(ExpectCopiedBut(*b, r.want, Nothing, ExpectZero), 0);
  ASSERT_TRUE(b->Run().ok());
  ASSERT_EQ(logs.size(), 8u);
  EXPECT_NEAR(logs[0].lr, c.lr / 4, 1e-12) << "warm-up starts at lr / warmup_steps";
  EXPECT_NEAR(logs[2].lr, 3 * c.lr / 4, 1e-12);
  EXPECT_NEAR(logs[3].lr, c.lr, 1e-12);
  EXPECT_NEAR(logs[7].lr, c.lr, 1e-12);
  auto cb = nn::LoadCheckpoint(root + "/b/checkpoint", Text());
  ASSERT_TRUE(cb.ok());
  EXPECT_EQ(cb->metadata["init_from"], fine.init_from) << "the checkpoint records where it started";

  // A checkpoint of another architecture is refused, naming a tensor.
  TrainConfig other = fine;
  other.model.d_model *= 2;
  const std::string refused = RefusalOf(other, root + "/c");
  EXPECT_NE(refused.find("init_from"), std::string::npos) << refused;
  EXPECT_NE(refused.find("tensor '"), std::string::npos) << refused;
}

TEST(TrainerTest, InitFromAddsRelativeTimeToACheckpointWithoutIt) {
  auto r = StartFrom("train-init-rel", [](TrainConfig& c) { c.steps = 2; },
                     [](TrainConfig& n) { n.model.relative_time = true; });
  ASSERT_TRUE(r.b);
  const TrainConfig& c = r.base;
  const std::string& root = r.root;
  auto& b = r.b;
  const auto rel_time = [](const std::string& name) { return name.find(".rel_time.") != std::string::npos; };
  EXPECT_EQ(ExpectCopiedBut(*b, r.want, rel_time, ExpectZero), 4);
  ASSERT_TRUE(b->Run().ok());
  auto cb = nn::LoadCheckpoint(root + "/b/checkpoint", Text());
  ASSERT_TRUE(cb.ok()) << cb.status();
  EXPECT_TRUE(cb->model->config().relative_time) << "the saved config keeps the switch";
  float moved = 0;
  for (const auto& [name, tensor] : nn::CheckpointTensors(cb->model))
    if (name.find(".rel_time.") != std::string::npos) moved = std::max(moved, tensor.abs().max().item<float>());
  EXPECT_GT(moved, 0.0f) << "training moves the new projections";

  // The other way round is refused: the model would drop trained tensors.
  TrainConfig back = c;
  back.init_from = root + "/b/checkpoint";
  const std::string refused = RefusalOf(back, root + "/c");
  EXPECT_NE(refused.find("tensors"), std::string::npos) << refused;
}

// word_attention: a checkpoint without it is a valid start (its new
// tensors are the only ones not copied, the output projections at zero), and
// training opens the word attention's outputs.
TEST(TrainerTest, InitFromAddsWordAttentionToACheckpointWithoutIt) {
  auto r = StartFrom("train-init-words", [](TrainConfig& c) { c.steps = 2; },
                     [](TrainConfig& n) { n.model.word_attention = true; });
  ASSERT_TRUE(r.b);
  const std::string& root = r.root;
  auto& b = r.b;
  const auto words = [](const std::string& name) { return name == "null_word" || name.rfind("word_", 0) == 0; };
  const auto outputs_zero = [](const std::string& name, const torch::Tensor& t) {
    if (name.find(".attn.out.") != std::string::npos) ExpectZero(name, t);
  };
  EXPECT_EQ(ExpectCopiedBut(*b, r.want, words, outputs_zero), 3 + 8 * r.base.model.dit_layers);
  ASSERT_TRUE(b->Run().ok());
  auto cb = nn::LoadCheckpoint(root + "/b/checkpoint", Text());
  ASSERT_TRUE(cb.ok()) << cb.status();
  EXPECT_TRUE(cb->model->config().word_attention) << "the saved config keeps the switch";
  float opened = 0;
  for (const auto& [name, tensor] : nn::CheckpointTensors(cb->model))
    if (name.rfind("word_attn.", 0) == 0 && name.find(".attn.out.weight") != std::string::npos)
      opened = std::max(opened, tensor.abs().max().item<float>());
  EXPECT_GT(opened, 0.0f) << "training moves the word attention's outputs";
}

// lr_scale: Adam moves each parameter by about its group's learning rate a
// step, so the named prefix moves ten times as far as the rest. (A fresh
// model's zero output layer is the only tensor with a gradient at step 1, so
// it is the prefix, and two steps let the rest move.) A wrong multiplier is
// refused by name.
TEST(TrainerTest, LrScaleGivesANamedPrefixItsOwnRate) {
  int frames = 0;
  const std::string ds = MakeDataset("train-lr-scale", &frames);
  const std::string root = testing::MakeTempDir("train-lr-scale-out");
  TrainConfig c = TinyConfig(ds, frames);
  c.weight_decay = 0;
  c.grad_clip = 0;
  c.lr_scale = {{"out.", 10.0}};
  auto t = MakeTrainer(c, root + "/a");
  ASSERT_TRUE(t);
  std::map<std::string, torch::Tensor> before;
  for (const auto& p : t->model()->named_parameters()) before[p.key()] = p.value().detach().clone();
  ASSERT_TRUE(t->Step().ok());
  ASSERT_TRUE(t->Step().ok());
  float scaled = 0, rest = 0;
  for (const auto& p : t->model()->named_parameters()) {
    float& max = p.key().rfind("out.", 0) == 0 ? scaled : rest;
    max = std::max(max, (p.value().detach() - before.at(p.key())).abs().max().item<float>());
  }
  EXPECT_GT(scaled, 8 * c.lr);
  EXPECT_LT(scaled, 20.5 * c.lr);
  EXPECT_GT(rest, 0.3 * c.lr);
  EXPECT_LT(rest, 2.05 * c.lr);
  auto parsed = ParseTrainConfig(R"({"model": "tiny", "lr_scale": {"word_attn.": 10}})");
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->lr_scale.at("word_attn."), 10.0);
  auto refused = ParseTrainConfig(R"({"model": "tiny", "lr_scale": {"blocks.0.": 0}})");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(std::string(refused.status().message()).find("lr_scale['blocks.0.']"), std::string::npos)
      << refused.status();
}

// A run with a text head (lambda_KEY 0.5 in c) started with init_from from
// the plain run's checkpoint in root/a: only the head's two tensors are new,
// the saved model keeps the weight and has the head (`logits` of 3 pooled
// vectors has `classes` columns), and the log reports the term `key`.
void ExpectTextHeadAddedByInitFrom(TrainConfig c, const std::string& root,
                                   const std::map<std::string, torch::Tensor>& plain, const std::string& key,
                                   const std::function<torch::Tensor(nn::Checkpoint&, const torch::Tensor&)>& logits,
                                   int64_t classes) {
  c.init_from = root + "/a/checkpoint";
  auto from = MakeTrainer(c, root + "/b");
  ASSERT_TRUE(from);
  ExpectInitFromAdds(*from, plain, key + ".", 2);
  ASSERT_TRUE(from->Run().ok());
  auto saved = nn::LoadCheckpoint(root + "/b/checkpoint", Text());
  ASSERT_TRUE(saved.ok()) << saved.status();
  const std::string config = nn::ModelConfigToJson(saved->model->config());
  EXPECT_NE(config.find("\"lambda_" + key + "\": 0.5"), std::string::npos) << "the saved config keeps the weight\n"
                                                                          << config;
  EXPECT_EQ(logits(*saved, torch::zeros({3, 16})).sizes(), (std::vector<int64_t>{3, classes}));
  std::ifstream log(root + "/b/train_log.jsonl");
  std::string first;
  std::getline(log, first);
  EXPECT_NE(first.find("\"" + key + "\""), std::string::npos) << first;
}

// lambda_text_joints: a head on the pooled text vector alone learns the
// changed joints, its gradient reaches the text encoder, rows without their
// instruction count nothing, and a checkpoint without the head is a valid
// start (its tensors are new).
TEST(TrainerTest, TextJointsHeadReadsTheInstructionAlone) {
  int frames = 0;
  const std::string ds = MakeDataset("train-text-joints", &frames);
  const std::string root = testing::MakeTempDir("train-text-joints-out");
  TrainConfig c = TinyConfig(ds, frames);
  c.steps = 2;
  const auto plain = TrainedTensors(c, root);
  ASSERT_FALSE(plain.empty());
  EXPECT_EQ(plain.count("text_joints.weight"), 0u);

  TrainConfig tj = c;
  tj.model.lambda_text_joints = 0.5;
  tj.drop_text = tj.drop_source = tj.drop_both = 0;
  auto t = MakeTrainer(tj, root + "/loss");
  ASSERT_TRUE(t);
  auto b = t->NextBatch();
  ASSERT_TRUE(b.ok()) << b.status();
  auto l = t->ComputeLoss(*b, 1);
  ASSERT_TRUE(l.ok()) << l.status();
  ExpectTermAddsToThePaperLoss(*l, tj, &LossTerms::text_joints, 0.5);
  l->text_joints.backward();
  ExpectGradientsReach(*t, {"text_joints.weight", "text_encoder.table.weight"});
  EXPECT_EQ(TermWithoutText(tj, root + "/dropped", &LossTerms::text_joints), 0.0);

  ExpectTextHeadAddedByInitFrom(
      tj, root, plain, "text_joints",
      [](nn::Checkpoint& ck, const torch::Tensor& v) { return ck.model->TextJointLogits(v); }, 22);
  // The other way round drops a trained head: refused.
  c.init_from = root + "/b/checkpoint";
  EXPECT_NE(RefusalOf(c, root + "/c").find("tensors"), std::string::npos);
}

// lambda_text_family: the batch names each triplet's family, a head on the
// pooled text vector alone is trained to name it too (its gradient reaches
// the text encoder), rows without their instruction count nothing, and a
// checkpoint without the head is a valid start.
TEST(TrainerTest, TextFamilyHeadNamesTheEditFromTheInstruction) {
  int frames = 0;
  const std::string ds = MakeDataset("train-text-family", &frames);
  const std::string root = testing::MakeTempDir("train-text-family-out");
  TrainConfig c = TinyConfig(ds, frames);
  c.steps = 2;
  const auto plain = TrainedTensors(c, root);
  ASSERT_FALSE(plain.empty());
  EXPECT_EQ(plain.count("text_family.weight"), 0u);

  TrainConfig tf = c;
  tf.model.lambda_text_family = 0.5;
  tf.drop_text = tf.drop_source = tf.drop_both = 0;
  auto round = nn::ParseModelConfig(nn::ModelConfigToJson(tf.model));
  ASSERT_TRUE(round.ok()) << round.status();
  EXPECT_DOUBLE_EQ(round->lambda_text_family, 0.5);
  auto t = MakeTrainer(tf, root + "/loss");
  ASSERT_TRUE(t);
  auto b = t->NextBatch();
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(b->families.size(0), static_cast<int64_t>(b->instructions.size()));
  for (int64_t k = 0; k < b->families.size(0); ++k) EXPECT_GE(b->families[k].item<int64_t>(), 0) << k;
  auto l = t->ComputeLoss(*b, 1);
  ASSERT_TRUE(l.ok()) << l.status();
  ExpectTermAddsToThePaperLoss(*l, tf, &LossTerms::text_family, 0.5);
  l->text_family.backward();
  ExpectGradientsReach(*t, {"text_family.weight", "text_encoder.table.weight"});
  EXPECT_EQ(TermWithoutText(tf, root + "/dropped", &LossTerms::text_family), 0.0);

  ExpectTextHeadAddedByInitFrom(
      tf, root, plain, "text_family",
      [](nn::Checkpoint& ck, const torch::Tensor& v) { return ck.model->TextFamilyLogits(v); },
      static_cast<int64_t>(data::AllEditFamilies().size()));
}

// lambda_text_side: the batch names the side each triplet changes alone, a
// head on the pooled text vector alone is trained to name it (its gradient
// reaches the text encoder), rows without their instruction or a side count
// nothing, and a checkpoint without the head is a valid start.
TEST(TrainerTest, TextSideHeadNamesTheSideFromTheInstruction) {
  int frames = 0;
  const std::string ds = MakeDataset("train-text-side", &frames);
  const std::string root = testing::MakeTempDir("train-text-side-out");
  TrainConfig c = TinyConfig(ds, frames);
  c.steps = 2;
  const auto plain = TrainedTensors(c, root);
  ASSERT_FALSE(plain.empty());
  EXPECT_EQ(plain.count("text_side.weight"), 0u);

  TrainConfig ts = c;
  ts.model.lambda_text_side = 0.5;
  ts.drop_text = ts.drop_source = ts.drop_both = 0;
  auto t = MakeTrainer(ts, root + "/loss");
  ASSERT_TRUE(t);
  // A batch with a one-sided edit: the term is the head's cross-entropy there.
  std::optional<data::Batch> b;
  for (int i = 0; i < 8 && !b; ++i) {
    auto next = t->NextBatch();
    ASSERT_TRUE(next.ok()) << next.status();
    if ((next->sides >= 0).any().item<bool>()) b = *next;
  }
  ASSERT_TRUE(b) << "no batch of the 16-triplet set has a one-sided edit";
  auto l = t->ComputeLoss(*b, 1);
  ASSERT_TRUE(l.ok()) << l.status();
  ExpectTermAddsToThePaperLoss(*l, ts, &LossTerms::text_side, 0.5);
  l->text_side.backward();
  ExpectGradientsReach(*t, {"text_side.weight", "text_encoder.table.weight"});
  EXPECT_EQ(TermWithoutText(ts, root + "/dropped", &LossTerms::text_side), 0.0);

  ExpectTextHeadAddedByInitFrom(
      ts, root, plain, "text_side",
      [](nn::Checkpoint& ck, const torch::Tensor& v) { return ck.model->TextSideLogits(v); }, 2);

  // Without changed-joint labels (a MotionFix set) there is no side to name: refused.
  data::SynthOptions opt;
  opt.pairs = 4;
  opt.seed = 3;
  auto unlabelled = data::GenerateTriplets(opt);
  ASSERT_TRUE(unlabelled.ok()) << unlabelled.status();
  for (data::Triplet& tr : *unlabelled) tr.has_labels = false;
  ASSERT_TRUE(data::WriteDataset(root + "/unlabelled", *unlabelled, {}).ok());
  TrainConfig bare = ts;
  bare.init_from.clear();
  bare.dataset = root + "/unlabelled";
  bare.model.similarity_head = false;
  bare.model.joint_head = false;
  EXPECT_NE(RefusalOf(bare, root + "/d").find("no changed-joint labels (needed by lambda_text_side)"), std::string::npos);
}

// tempo_input and lambda_length: a batch carries each pair's tempo, log(the
// source's frames before retiming / the target's), positive for a faster
// edit played in fewer frames and 0 for an edit that keeps the length; the
// length head's term is its squared error against -tempo (its gradient
// reaches the text encoder), and the diffusion loss reaches the tempo MLP's
// output layer, which starts at zero.
TEST(TrainerTest, TempoInputAndLengthHeadLearnTheLengthOfATempoEdit) {
  int frames = 0;
  const std::string ds = MakeDataset("train-tempo", &frames);
  const std::string root = testing::MakeTempDir("train-tempo-out");
  TrainConfig c = TinyConfig(ds, frames);
  c.model.retime_source = true;
  c.model.tempo_input = true;
  c.model.lambda_length = 0.5;
  c.drop_text = c.drop_source = c.drop_both = 0;
  auto t = MakeTrainer(c, root);
  ASSERT_TRUE(t);
  const int64_t faster = *data::EditFamilyIndex("faster"), slower = *data::EditFamilyIndex("slower");
  std::optional<data::Batch> b;
  for (int i = 0; i < 8 && !b; ++i) {
    auto next = t->NextBatch();
    ASSERT_TRUE(next.ok()) << next.status();
    if ((next->tempo.abs() > 1e-3).any().item<bool>()) b = *next;
  }
  ASSERT_TRUE(b) << "no batch of the 16-triplet set has a tempo edit that changes the length";
  for (int64_t k = 0; k < b->tempo.size(0); ++k) {
    const double r = b->tempo[k].item<double>();
    const int64_t f = b->families[k].item<int64_t>();
    if (f == faster) EXPECT_GT(r, 0.1) << "a faster edit plays in fewer frames";
    else if (f == slower) EXPECT_LT(r, -0.1) << "a slower edit plays in more frames";
    else EXPECT_EQ(r, 0.0) << "family " << f << " keeps its length";
  }
  {  // adaLN-Zero: a new model's output depends on nothing yet (the
     // modulations and the output layer start at zero); give them weights
    torch::NoGradGuard g;
    for (auto& p : t->model()->named_parameters())
      if (p.key().find("ada") != std::string::npos || p.key().rfind("out.", 0) == 0) p.value().normal_(0, 0.05);
  }
  auto l = t->ComputeLoss(*b, 1);
  ASSERT_TRUE(l.ok()) << l.status();
  ExpectTermAddsToThePaperLoss(*l, c, &LossTerms::length, 0.5);
  // The term by hand: the head's answer against -tempo over the batch.
  torch::Tensor expected;
  {
    torch::NoGradGuard g;
    auto text = t->model()->EncodeText(b->instructions);
    ASSERT_TRUE(text.ok()) << text.status();
    expected = (t->model()->TextLengthLogRatio(*text) + b->tempo).pow(2).mean();
  }
  EXPECT_NEAR(l->length.item<double>(), expected.item<double>(), 1e-5);
  l->total.backward();
  ExpectGradientsReach(*t, {"text_length.weight", "text_encoder.table.weight", "tempo_out.weight"});

  // Without the switch the batch still says the tempo, and the model has
  // neither part.
  TrainConfig plain = TinyConfig(ds, frames);
  plain.steps = 1;
  const auto tensors = TrainedTensors(plain, root + "/plain");
  EXPECT_EQ(tensors.count("tempo_in.weight"), 0u);
  EXPECT_EQ(tensors.count("text_length.weight"), 0u);
}

// A source_residual model started from a plain checkpoint keeps every tensor
// but the output layer, which starts at zero: "no change".
TEST(TrainerTest, InitFromAPlainCheckpointZeroesTheResidualOutput) {
  auto r = StartFrom("train-init-res",
                     [](TrainConfig& c) {
                       c.steps = 2;
                       c.model.retime_source = true;
                     },
                     [](TrainConfig& n) { n.model.source_residual = true; });
  ASSERT_TRUE(r.b);
  const auto& want = r.want;
  const auto output = [](const std::string& name) { return name.rfind("out.", 0) == 0; };
  const auto trained_then_zero = [&want](const std::string& name, const torch::Tensor& t) {
    ASSERT_TRUE(want.count(name)) << name;
    EXPECT_GT(want.at(name).abs().max().item<float>(), 0.0f) << name << " was trained";
    ExpectZero(name, t);
  };
  EXPECT_EQ(ExpectCopiedBut(*r.b, want, output, trained_then_zero), 2);  // weight and bias
}

// A source_input and source_gate model started from a checkpoint without
// them keeps every tensor; the source-input and gate projections are new and
// start at zero.
TEST(TrainerTest, InitFromACheckpointWithoutSourceInputAddsItAtZero) {
  auto r = StartFrom("train-init-srcin",
                     [](TrainConfig& c) {
                       c.steps = 2;
                       c.model.retime_source = c.model.source_residual = true;
                       c.model.prediction = diffusion::Prediction::kX0;  // source_gate needs it
                     },
                     [](TrainConfig& n) { n.model.source_input = n.model.source_gate = true; });
  ASSERT_TRUE(r.b);
  const auto source_parts = [](const std::string& name) {
    return name.rfind("source_in.", 0) == 0 || name.rfind("source_gate.", 0) == 0;
  };
  EXPECT_EQ(ExpectCopiedBut(*r.b, r.want, source_parts, ExpectZero), 4);  // two weights and two biases
}

// Turning separator_text off in a fine-tune leaves the separator's text
// projection behind and keeps every other tensor; turning it on from a
// checkpoint without it is refused, naming the tensor.
TEST(TrainerTest, InitFromTurnsSeparatorTextOffLeavingItsProjection) {
  auto r = StartFrom("train-init-sep", [](TrainConfig& c) { c.steps = 2; },
                     [](TrainConfig& n) { n.model.separator_text = false; });
  ASSERT_TRUE(r.b);
  ASSERT_TRUE(r.base.model.separator_text);
  const TrainConfig& c = r.base;
  const std::string& root = r.root;
  const auto& want = r.want;
  auto& b = r.b;
  ASSERT_EQ(want.count("sep_text.weight"), 1u);
  EXPECT_EQ(ExpectCopiedBut(*b, want, Nothing, ExpectZero), 0);
  const auto got = nn::CheckpointTensors(b->model());
  EXPECT_EQ(got.size() + 2, want.size());  // sep_text's weight and bias
  EXPECT_EQ(got.count("sep_text.weight"), 0u);
  ASSERT_TRUE(b->Run().ok());
  TrainConfig on = c;
  on.init_from = root + "/b/checkpoint";
  const std::string refused = RefusalOf(on, root + "/c");
  EXPECT_NE(refused.find("sep_text"), std::string::npos) << refused;
}

TEST(TrainerTest, EmaWarmsUp) {
  // After step 1 the EMA decay is min(0.999, 2/11): the checkpoint holds
  // 2/11 of the initial weights and 9/11 of the trained ones, not 99.9% init.
  int frames = 0;
  const std::string ds = MakeDataset("train-ema", &frames);
  TrainConfig c = TinyConfig(ds, frames);
  c.ema = 0.999;
  const std::string out = testing::MakeTempDir("train-ema-out") + "/run";
  auto t = MakeTrainer(c, out);
  ASSERT_TRUE(t);
  std::map<std::string, torch::Tensor> init;
  for (const auto& p : t->model()->named_parameters())
    if (p.value().requires_grad()) init[p.key()] = p.value().detach().clone();
  ASSERT_TRUE(t->Step().ok());
  ASSERT_TRUE(t->Save().ok());
  auto ck = nn::LoadCheckpoint(out + "/checkpoint", Text());
  ASSERT_TRUE(ck.ok()) << ck.status();
  std::map<std::string, torch::Tensor> saved;
  for (const auto& p : ck->model->named_parameters()) saved[p.key()] = p.value();
  int compared = 0;
  for (const auto& p : t->model()->named_parameters()) {
    if (!init.count(p.key()) || !saved.count(p.key())) continue;
    const torch::Tensor moved = p.value().detach() - init[p.key()];
    if (moved.abs().max().item<double>() < 1e-6) continue;  // untouched by the step
    const torch::Tensor expected = init[p.key()] * (2.0 / 11) + p.value().detach() * (9.0 / 11);
    EXPECT_LT((saved[p.key()] - expected).abs().max().item<double>(), 1e-5) << p.key();
    ++compared;
  }
  EXPECT_GT(compared, 10);
}

std::vector<double> LogLosses(const std::string& path) {
  std::vector<double> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    const size_t p = line.find("\"loss\":");
    if (p != std::string::npos) out.push_back(std::stod(line.substr(p + 7)));
  }
  return out;
}

// stop_after ends a run early on the whole run's schedule: the same steps
// and rates as the first steps of the full run, a checkpoint at its end,
// and an OK status (the recipe's stage is complete).
TEST(TrainerTest, StopAfterEndsTheRunEarlyOnTheFullSchedule) {
  int frames = 0;
  const std::string ds = MakeDataset("train-stop-after", &frames);
  const std::string root = testing::MakeTempDir("train-stop-after-out");
  TrainConfig c = TinyConfig(ds, frames);
  c.lr_schedule = LrSchedule::kCosine;
  c.lr_final = c.lr / 10;
  std::vector<StepLog> full, early;
  auto a = MakeTrainer(c, root + "/a", false, &full);
  ASSERT_TRUE(a);
  ASSERT_TRUE(a->Run().ok());
  TrainConfig s = c;
  s.stop_after = 5;
  auto b = MakeTrainer(s, root + "/b", false, &early);
  ASSERT_TRUE(b);
  ASSERT_TRUE(b->Run().ok());
  EXPECT_EQ(b->step(), 5);
  ASSERT_EQ(early.size(), 5u);
  for (size_t i = 0; i < early.size(); ++i) {
    EXPECT_EQ(early[i].lr, full[i].lr) << "step " << early[i].step;
    EXPECT_NEAR(early[i].loss, full[i].loss, 1e-5) << "step " << early[i].step;
  }
  EXPECT_GT(early.back().lr, full.back().lr) << "the rate still on its way down";
  std::ifstream latest(root + "/b/latest");
  std::string state;
  latest >> state;
  EXPECT_EQ(state, "state-5");
  for (const char* bad : {R"({"steps": 10, "stop_after": 11})", R"({"steps": 10, "stop_after": -1})"}) {
    auto refused = ParseTrainConfig(bad);
    ASSERT_FALSE(refused.ok()) << bad;
    EXPECT_NE(std::string(refused.status().message()).find("stop_after"), std::string::npos);
  }
  auto round = ParseTrainConfig(TrainConfigToJson(s));
  ASSERT_TRUE(round.ok()) << round.status();
  EXPECT_EQ(round->stop_after, 5);
}

TEST(TrainerTest, KillAndResumeRepeatsTheRun) {
  int frames = 0;
  const std::string ds = MakeDataset("train-resume", &frames);
  const std::string root = testing::MakeTempDir("train-resume-out");
  TrainConfig c = TinyConfig(ds, frames);
  c.ema = 0.9;
  c.batch_size = 3;  // batches span epochs
  std::vector<StepLog> full, resumed;
  auto a = MakeTrainer(c, root + "/a", false, &full);
  ASSERT_TRUE(a);
  ASSERT_TRUE(a->Run().ok());
  ASSERT_EQ(full.size(), 8u);
  EXPECT_GT(std::filesystem::file_size(root + "/a/loss.png"), 1000u) << "the run ends with a loss plot";
  {
    auto b = MakeTrainer(c, root + "/b");
    ASSERT_TRUE(b);
    ASSERT_TRUE(b->RunUntil(5).ok());  // checkpoint at 3; steps 4-5 are lost ("killed")
  }
  auto b = MakeTrainer(c, root + "/b", true, &resumed);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->step(), 3);
  ASSERT_TRUE(b->Run().ok());
  ASSERT_EQ(resumed.size(), 5u);
  for (size_t i = 0; i < resumed.size(); ++i) {
    EXPECT_EQ(resumed[i].step, full[i + 3].step);
    EXPECT_NEAR(resumed[i].loss, full[i + 3].loss, 1e-5) << "step " << resumed[i].step;
    EXPECT_NEAR(resumed[i].aux, full[i + 3].aux, 1e-5);
  }
  const std::vector<double> la = LogLosses(root + "/a/train_log.jsonl"), lb = LogLosses(root + "/b/train_log.jsonl");
  ASSERT_EQ(la.size(), 8u);
  ASSERT_EQ(lb.size(), 8u);
  for (size_t i = 0; i < la.size(); ++i) EXPECT_NEAR(la[i], lb[i], 1e-5) << i;
  auto pa = a->model()->parameters(), pb = b->model()->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_LT((pa[i] - pb[i]).abs().max().item<double>(), 1e-5);
  auto ca = nn::LoadCheckpoint(root + "/a/checkpoint", Text()), cb = nn::LoadCheckpoint(root + "/b/checkpoint", Text());
  ASSERT_TRUE(ca.ok() && cb.ok());
  auto ta = nn::CheckpointTensors(ca->model), tb = nn::CheckpointTensors(cb->model);
  for (const auto& [name, tensor] : ta) EXPECT_LT((tensor - tb.at(name)).abs().max().item<double>(), 1e-5) << name;
  // A run whose saved statistics are not the ones computed now (here: a
  // first-version file without first-frame statistics) is refused.
  auto st = data::ReadFeatureStats(root + "/b/checkpoint/stats.safetensors");
  ASSERT_TRUE(st.ok() && st->first_frame);
  st->first_frame = false;
  ASSERT_TRUE(data::WriteFeatureStats(root + "/b/checkpoint/stats.safetensors", *st).ok());
  TrainerOptions o;
  o.out_dir = root + "/b";
  o.resume = true;
  o.text_encoder = Text();
  auto refused = Trainer::Create(c, o);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(std::string(refused.status().message()).find("statistics"), std::string::npos) << refused.status();
}

// A tiny training config for the real tool; returns its path.
std::string WriteToolConfig(const std::string& root, const std::string& ds, int frames, int steps,
                            int checkpoint_every, int seed) {
  const std::string path = root + "/train.json";
  std::ofstream cfg(path);
  cfg << "{\"model\": {\"preset\": \"tiny\", \"max_frames\": " << frames << "}, \"dataset\": \"" << ds
      << "\", \"batch_size\": 3, \"steps\": " << steps << ", \"checkpoint_every\": " << checkpoint_every
      << ", \"log_every\": 1, \"seed\": " << seed << ", \"ema\": 0.9, \"lr\": 0.001}";
  return path;
}

// Starts `motionedit-train train` on `cfg` into `out` as a child process.
// The out folder is made first (the tool takes an empty one), so that a test
// can watch it from the start. stderr_fd: when set, the child's stderr goes
// to a pipe whose read end it receives.
pid_t StartTrainTool(const std::string& bin, const std::string& cfg, const std::string& out, int* stderr_fd = nullptr) {
  fs::create_directories(out);
  int fds[2] = {-1, -1};
  if (stderr_fd && pipe(fds) != 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    if (stderr_fd) {
      dup2(fds[1], STDERR_FILENO);
      close(fds[0]);
      close(fds[1]);
    }
    execl(bin.c_str(), bin.c_str(), "train", "--config", cfg.c_str(), "--threads", "1", "--progress=false", "--out",
          out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  if (stderr_fd) {
    close(fds[1]);
    *stderr_fd = fds[0];
  }
  return pid;
}

// Two finished runs of `steps` steps logged the same losses and saved the
// same weights.
void ExpectSameRun(const std::string& a, const std::string& b, size_t steps) {
  const std::vector<double> la = LogLosses(a + "/train_log.jsonl"), lb = LogLosses(b + "/train_log.jsonl");
  ASSERT_EQ(la.size(), steps);
  ASSERT_EQ(lb.size(), steps);
  for (size_t i = 0; i < la.size(); ++i) EXPECT_NEAR(la[i], lb[i], 1e-5) << "step " << i + 1;
  auto ca = nn::LoadCheckpoint(a + "/checkpoint"), cb = nn::LoadCheckpoint(b + "/checkpoint");
  ASSERT_TRUE(ca.ok()) << ca.status();
  ASSERT_TRUE(cb.ok()) << cb.status();
  EXPECT_EQ(cb->metadata["step"], std::to_string(steps));
  auto ta = nn::CheckpointTensors(ca->model), tb = nn::CheckpointTensors(cb->model);
  for (const auto& [name, tensor] : ta) EXPECT_LT((tensor - tb.at(name)).abs().max().item<double>(), 1e-5) << name;
}

// The real tool, killed with SIGKILL after its first checkpoint, then resumed:
// the log and the final weights match an uninterrupted run.
TEST(TrainToolTest, SigkillAndResumeMatchesUninterruptedRun) {
  const std::string bin = testing::BinaryPath("motionedit-train");
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  int frames = 0;
  const std::string ds = MakeDataset("train-kill", &frames);
  const std::string root = testing::MakeTempDir("train-kill-out");
  const std::string cfg = WriteToolConfig(root, ds, frames, 24, 4, 9), out_b = root + "/b";
  const std::string base = bin + " train --config " + cfg + " --threads 1 --progress=false --out ";
  std::string output;
  ASSERT_EQ(testing::RunCommand(base + root + "/a", &output), 0) << output;

  const pid_t pid = StartTrainTool(bin, cfg, out_b);
  ASSERT_GE(pid, 0);
  testing::WaitForDirectoryEvent(out_b, [&] { return fs::exists(out_b + "/latest"); }, std::chrono::seconds(60));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status)) << "the run finished before it was killed";
  ASSERT_TRUE(fs::exists(out_b + "/latest"));
  ASSERT_EQ(testing::RunCommand(base + out_b + " --resume", &output), 0) << output;
  ExpectSameRun(root + "/a", out_b, 24);
}

// The real tool on a 200-step run of a fresh tiny dataset (no periodic
// checkpoint due), started and waited on until it has logged `steps` steps;
// its stderr is the pipe `stderr_fd` (closed by the destructor).
struct RunningTool {
  pid_t pid = -1;
  int stderr_fd = -1;
  std::string root, cfg, out;
  RunningTool() = default;
  RunningTool(const RunningTool&) = delete;
  RunningTool& operator=(const RunningTool&) = delete;
  ~RunningTool() {
    if (stderr_fd >= 0) close(stderr_fd);
  }
};
void StartLongRun(const std::string& bin, const std::string& name, size_t steps, RunningTool* t) {
  int frames = 0;
  const std::string ds = MakeDataset(name, &frames);
  t->root = testing::MakeTempDir(name + "-out");
  t->cfg = WriteToolConfig(t->root, ds, frames, 200, 1000, 4);
  t->out = t->root + "/b";
  t->pid = StartTrainTool(bin, t->cfg, t->out, &t->stderr_fd);
  if (t->pid < 0) return;
  testing::WaitForDirectoryEvent(
      t->out, [&] { return LogLosses(t->out + "/train_log.jsonl").size() >= steps; }, std::chrono::seconds(60));
}

// SIGTERM stops the real tool after the step in flight with a checkpoint of
// that step (exit 143, no step lost, although no periodic checkpoint was
// due); resuming finishes the run exactly as an uninterrupted one.
TEST(TrainToolTest, SigtermCheckpointsTheCurrentStepAndResumes) {
  const std::string bin = testing::BinaryPath("motionedit-train");
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  RunningTool run;
  StartLongRun(bin, "train-term", 3, &run);
  ASSERT_GE(run.pid, 0);
  const pid_t pid = run.pid;
  const std::string &root = run.root, &cfg = run.cfg, &out_b = run.out;
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "killed instead of stopping";
  EXPECT_EQ(WEXITSTATUS(status), 143);
  const size_t logged = LogLosses(out_b + "/train_log.jsonl").size();
  ASSERT_GE(logged, 3u);
  ASSERT_LT(logged, 16u) << "the signal came too late for this test";
  auto stopped = nn::LoadCheckpoint(out_b + "/checkpoint");
  ASSERT_TRUE(stopped.ok()) << stopped.status();
  EXPECT_EQ(stopped->metadata["step"], std::to_string(logged)) << "the checkpoint is of the last step trained";
  EXPECT_TRUE(fs::exists(out_b + "/loss.png"));

  // Both runs finish at step 16 (so the test stays short); the resumed one
  // must repeat the uninterrupted one's losses and weights.
  const std::string base = bin + " train --config " + cfg + " --steps 16 --threads 1 --progress=false --out ";
  std::string output;
  ASSERT_EQ(testing::RunCommand(base + root + "/a", &output), 0) << output;
  ASSERT_EQ(testing::RunCommand(base + out_b + " --resume", &output), 0) << output;
  EXPECT_NE(output.find("resuming at step " + std::to_string(logged)), std::string::npos) << output;
  ExpectSameRun(root + "/a", out_b, 16);
}

// timeout(1) signals the child and then its process group, so the tool gets
// SIGTERM twice at once: the repeat must not kill it before it checkpoints.
TEST(TrainToolTest, ARepeatedSigtermStillCheckpoints) {
  const std::string bin = testing::BinaryPath("motionedit-train");
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  RunningTool run;
  StartLongRun(bin, "train-term2", 2, &run);
  ASSERT_GE(run.pid, 0);
  const pid_t pid = run.pid;
  const std::string& out = run.out;
  kill(pid, SIGTERM);
  // The tool says at once that it took the request: the first signal has
  // been handled, so the second is a separate one.
  std::string said;
  EXPECT_TRUE(testing::ReadUntil(run.stderr_fd, "SIGTERM: stopping after the current step", &said,
                                 std::chrono::seconds(60)))
      << said;
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "the repeated signal killed it (signal " << WTERMSIG(status) << ")";
  EXPECT_EQ(WEXITSTATUS(status), 143);
  const size_t logged = LogLosses(out + "/train_log.jsonl").size();
  auto stopped = nn::LoadCheckpoint(out + "/checkpoint");
  ASSERT_TRUE(stopped.ok()) << stopped.status();
  EXPECT_EQ(stopped->metadata["step"], std::to_string(logged)) << "the checkpoint is of the last step trained";
}

}  // namespace
}  // namespace motionedit::train
