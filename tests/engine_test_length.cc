// The length of an edit (engine/length_policy.h): a request with
// target_frames 0 gets the length a model's length head asks for when that
// differs enough from the source's, and the pair's tempo reaches a model
// with tempo_input (ModelConfig::tempo_input) only when the length changes.
#include <torch/torch.h>

#include <cmath>
#include <limits>
#include <memory>

#include "gtest/gtest.h"
#include "model/data/synth.h"
#include "model/engine/engine.h"
#include "model/engine/length_policy.h"
#include "model/nn/checkpoint.h"
#include "tests/nn_test_fake_text.h"
#include "tests/test_util.h"

namespace motionedit::engine {
namespace {

TEST(LengthPolicyTest, KeepsTheSourcesLengthUnlessTheRatioIsFarFromOne) {
  EXPECT_EQ(PolicyTargetFrames(0.0, 120, 300), 120);
  EXPECT_EQ(PolicyTargetFrames(std::log(1.1), 120, 300), 120);
  EXPECT_EQ(PolicyTargetFrames(std::log(1 / 1.1), 120, 300), 120);
  EXPECT_EQ(PolicyTargetFrames(std::log(0.6), 120, 300), 72);
  EXPECT_EQ(PolicyTargetFrames(std::log(1.5), 120, 300), 180);
  EXPECT_EQ(PolicyTargetFrames(std::log(3.0), 120, 300), 300) << "at most max_frames";
  EXPECT_EQ(PolicyTargetFrames(std::log(0.01), 120, 300), kLengthPolicyMinFrames);
  EXPECT_EQ(PolicyTargetFrames(std::log(0.5), 8, 300), 8) << "a clip shorter than the floor keeps its length";
  EXPECT_EQ(PolicyTargetFrames(std::numeric_limits<double>::quiet_NaN(), 120, 300), 120);
  EXPECT_EQ(PolicyTargetFrames(std::numeric_limits<double>::infinity(), 120, 300), 120);
}

// A tiny x0 residual model (its output layers perturbed so that edits move).
nn::Checkpoint Tiny(bool tempo_input, double lambda_length) {
  nn::ModelConfig c = *nn::PresetConfig("tiny");
  c.prediction = diffusion::Prediction::kX0;
  c.max_frames = 64;
  c.timesteps = 50;
  c.retime_source = c.source_residual = true;
  c.tempo_input = tempo_input;
  c.lambda_length = lambda_length;
  torch::manual_seed(5);
  auto model = nn::MakeEditModel(c, std::make_shared<testing::FakeTextEncoder>());
  EXPECT_TRUE(model.ok()) << model.status();
  torch::NoGradGuard g;
  for (auto& p : (*model)->named_parameters())
    if (p.key().find("ada") != std::string::npos || p.key().rfind("out.", 0) == 0) p.value().normal_(0, 0.02);
  nn::Checkpoint ck;
  ck.config = c;
  ck.model = *model;
  for (int d = 0; d < motion::kFeatureDims; ++d) ck.stats.mean[d] = 0, ck.stats.std[d] = 0.5, ck.stats.raw_std[d] = 0.5;
  return ck;
}

std::unique_ptr<Engine> MakeEngine(nn::Checkpoint ck) {
  EngineOptions o;
  o.device = testing::TestDevice();
  o.anchor_to_floor = false;
  auto e = Engine::Create(std::move(ck), o);
  EXPECT_TRUE(e.ok()) << e.status();
  return e.ok() ? *std::move(e) : nullptr;
}

EditRequest Request(int frames) {
  data::SynthOptions opt;
  opt.compute_softdtw = false;
  auto t = data::GenerateTriplet(opt, 2);
  EXPECT_TRUE(t.ok()) << t.status();
  EditRequest r;
  r.id = "len";
  r.source = t->source;
  r.source.num_frames = std::min(frames, r.source.num_frames);
  r.source.data.resize(static_cast<size_t>(r.source.num_frames) * motion::kFeatureDims);
  r.instruction = "walk faster";
  r.sampler = "ddim";
  r.steps = 4;
  r.seed = 9;
  return r;
}

EditResult EditOnce(Engine& e, const EditRequest& r) {
  EXPECT_TRUE(e.Add(r).ok());
  std::optional<EditResult> out;
  for (int guard = 0; e.active() > 0 && guard < 1000; ++guard)
    for (auto& ev : e.Step()) {
      EXPECT_TRUE(ev.error.ok()) << ev.error;
      if (ev.result) out = *ev.result;
    }
  EXPECT_TRUE(out.has_value());
  return out.value_or(EditResult{});
}

TEST(LengthPolicyTest, TheLengthHeadPicksTheLengthWhenTheRequestLeavesItOpen) {
  nn::Checkpoint ck = Tiny(false, 0.1);
  {  // a head that asks for 0.6 of the source's frames whatever the words
    torch::NoGradGuard g;
    auto tensors = nn::CheckpointTensors(ck.model);
    tensors.at("text_length.weight").zero_();
    tensors.at("text_length.bias").fill_(std::log(0.6));
  }
  auto e = MakeEngine(ck);
  ASSERT_TRUE(e);
  EditRequest r = Request(50);
  ASSERT_EQ(r.source.num_frames, 50);
  EXPECT_EQ(EditOnce(*e, r).features.num_frames, 30);
  EditRequest asked = r;
  asked.target_frames = 44;  // the request's own length wins
  EXPECT_EQ(EditOnce(*e, asked).features.num_frames, 44);
  EditRequest locked = r;  // locks and strength < 1 stay on the source's frames
  locked.locked_joints = {0};
  EXPECT_EQ(EditOnce(*e, locked).features.num_frames, 50);
  EditRequest partial = r;
  partial.strength = 0.5;
  EXPECT_EQ(EditOnce(*e, partial).features.num_frames, 50);
  // A model without the head keeps the source's length.
  auto plain = MakeEngine(Tiny(false, 0.0));
  ASSERT_TRUE(plain);
  EXPECT_EQ(EditOnce(*plain, r).features.num_frames, 50);
}

TEST(LengthPolicyTest, TheTempoReachesTheModelOnlyWhenTheLengthChanges) {
  nn::Checkpoint base = Tiny(false, 0.0), with = Tiny(true, 0.0);
  {  // the same weights; a trained tempo MLP without biases (tempo 0 adds nothing)
    torch::NoGradGuard g;
    const auto have = nn::CheckpointTensors(base.model);
    auto into = nn::CheckpointTensors(with.model);
    for (auto& [name, t] : into)
      if (have.count(name)) t.copy_(have.at(name));
    into.at("tempo_in.weight").normal_(0, 1);
    into.at("tempo_in.bias").zero_();
    into.at("tempo_out.weight").normal_(0, 0.5);
    into.at("tempo_out.bias").zero_();
  }
  auto a = MakeEngine(base), b = MakeEngine(with);
  ASSERT_TRUE(a && b);
  const auto max_diff = [](const EditResult& x, const EditResult& y) {
    EXPECT_EQ(x.features.data.size(), y.features.data.size());
    double worst = 0;
    for (size_t i = 0; i < std::min(x.features.data.size(), y.features.data.size()); ++i)
      worst = std::max(worst, double(std::abs(x.features.data[i] - y.features.data[i])));
    return worst;
  };
  EditRequest same = Request(50);
  EXPECT_LT(max_diff(EditOnce(*a, same), EditOnce(*b, same)), 1e-5) << "the same length: a tempo of 0";
  EditRequest shorter = same;
  shorter.target_frames = 30;
  EXPECT_GT(max_diff(EditOnce(*a, shorter), EditOnce(*b, shorter)), 1e-3) << "fewer frames: the tempo log(50/30) moves the edit";
}

}  // namespace
}  // namespace motionedit::engine
