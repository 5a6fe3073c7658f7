// Tests of the inference engine: end-to-end edits with random-weight models of
// the three architectures, continuous batching determinism, locks, edit
// strength, previews, cancellation and input validation.
#include <torch/torch.h>

#include <algorithm>

#include "absl/strings/str_format.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include <fstream>

#include "model/data/retime_source.h"
#include "model/data/synth.h"
#include "model/engine/engine.h"
#include "model/nn/checkpoint.h"
#include "model/motion/floor_contact.h"
#include "model/motion/amass_npz.h"
#include "model/motion/resample.h"
#include "nlohmann/json.hpp"
#include "tests/nn_test_fake_text.h"
#include "tests/test_util.h"

namespace motionedit::engine {
namespace {

using ::testing::HasSubstr;

// Engine::Create on the test device (testing::TestDevice) unless the options
// name another device.
absl::StatusOr<std::unique_ptr<Engine>> CreateEngine(nn::Checkpoint checkpoint, EngineOptions options = {}) {
  if (options.device == "cpu") options.device = testing::TestDevice();
  return Engine::Create(std::move(checkpoint), options);
}

// word_attention: with the DiT's word attention, its outputs perturbed as the
// rest; source_input: with the source on the target's time axis fed to the
// denoiser (and retime_source, which it needs), its projection perturbed too.
nn::Checkpoint TinyCheckpoint(const std::string& arch, uint64_t seed = 3, const std::string& prediction = "epsilon",
                              int max_frames = 64, bool word_attention = false, bool source_input = false) {
  nn::ModelConfig c = *nn::PresetConfig("tiny");
  c.prediction = *diffusion::ParsePrediction(prediction);
  c.architecture = *nn::ParseArchitecture(arch);
  c.joint_head = arch == "fusion";
  c.similarity_head = arch != "tmed";
  c.max_frames = max_frames;
  c.timesteps = 50;
  c.word_attention = word_attention;
  c.source_input = c.retime_source = source_input;
  torch::manual_seed(seed);
  auto model = nn::MakeEditModel(c, std::make_shared<testing::FakeTextEncoder>());
  EXPECT_TRUE(model.ok());
  torch::NoGradGuard g;
  for (auto& p : (*model)->named_parameters())
    if (p.key().find("ada") != std::string::npos || p.key().rfind("out.", 0) == 0 ||
        (p.key().rfind("word_attn.", 0) == 0 && p.key().find(".out.") != std::string::npos) ||
        p.key().rfind("source_in.", 0) == 0)
      p.value().normal_(0, 0.02);
  nn::Checkpoint ck;
  ck.config = c;
  ck.model = *model;
  for (int d = 0; d < motion::kFeatureDims; ++d) ck.stats.mean[d] = 0, ck.stats.std[d] = 0.5, ck.stats.raw_std[d] = 0.5;
  return ck;
}

// Engine options with the given CPU chunking (each member named, so that the
// options' other members keep their defaults without a designated initializer).
EngineOptions Chunks(int chunk_rows, int cpu_workers) {
  EngineOptions o;
  o.chunk_rows = chunk_rows;
  o.cpu_workers = cpu_workers;
  return o;
}

motion::Features Source(int index, int max_frames = 60) {
  data::SynthOptions opt;
  opt.compute_softdtw = false;
  auto t = data::GenerateTriplet(opt, index);
  EXPECT_TRUE(t.ok());
  motion::Features f = t->source;
  if (f.num_frames > max_frames) {
    f.num_frames = max_frames;
    f.data.resize(static_cast<size_t>(max_frames) * motion::kFeatureDims);
  }
  return f;
}

EditRequest Request(int index, const std::string& sampler = "ddim", int steps = 8, uint64_t seed = 7) {
  EditRequest r;
  r.id = "r" + std::to_string(index);
  r.source = Source(index, 30 + 5 * index);
  r.instruction = "raise your left arm higher";
  r.sampler = sampler;
  r.steps = steps;
  r.seed = seed;
  return r;
}

std::unique_ptr<Engine> MakeEngine(const std::string& arch = "fusion", const std::string& prediction = "epsilon") {
  auto e = CreateEngine(TinyCheckpoint(arch, 3, prediction), {});
  EXPECT_TRUE(e.ok()) << e.status();
  return *std::move(e);
}

// Runs until every slot has finished; returns results by request id.
std::map<std::string, EditResult> Drain(Engine& e, std::map<std::string, int>* progress = nullptr) {
  std::map<std::string, EditResult> done;
  for (int guard = 0; e.active() > 0 && guard < 10000; ++guard)
    for (auto& ev : e.Step()) {
      EXPECT_TRUE(ev.error.ok()) << ev.error;
      if (progress) (*progress)[ev.id] = std::max((*progress)[ev.id], ev.step);
      if (ev.result) done[ev.id] = *ev.result;
    }
  return done;
}

class EngineArchTest : public ::testing::TestWithParam<std::string> {};

TEST_P(EngineArchTest, EditsAMotionEndToEnd) {
  auto e = MakeEngine(GetParam());
  EditRequest r = Request(1, "ddpm", 0);
  r.target_frames = 40;
  ASSERT_TRUE(e->Add(r).ok());
  std::map<std::string, int> progress;
  auto done = Drain(*e, &progress);
  ASSERT_EQ(done.count("r1"), 1u);
  const EditResult& res = done["r1"];
  EXPECT_EQ(progress["r1"], 50);  // DDPM default: all T = 50 steps of this tiny schedule
  EXPECT_EQ(res.features.num_frames, 40);
  EXPECT_EQ(res.motion.num_frames, 40);
  EXPECT_EQ(res.joints.size(), 40u * 22 * 3);
  for (float v : res.features.data) ASSERT_TRUE(std::isfinite(v));
  if (GetParam() == "fusion") EXPECT_EQ(res.joint_change.size(), 21u);
  else EXPECT_TRUE(res.joint_change.empty());
  if (GetParam() != "tmed") {
    ASSERT_EQ(res.frame_similarity.size(), static_cast<size_t>(r.source.num_frames));
    for (float s : res.frame_similarity) EXPECT_TRUE(s >= 0 && s <= 1);
  }
  EXPECT_EQ(e->active(), 0);
}

INSTANTIATE_TEST_SUITE_P(All, EngineArchTest, ::testing::Values("fusion", "simmotionedit", "tmed"));

// A random-weight epsilon model's x0 estimates blow up (values in the
// thousands), so the comparison uses an x0-predicting model, whose outputs stay
// at the scale of real features; the epsilon path is compared relatively.
class BatchingTest : public ::testing::TestWithParam<std::string> {};

TEST_P(BatchingTest, SameResultAloneOrBatchedWithOthers) {
  const std::string prediction = GetParam();
  auto MakeEngine = [&] { return ::motionedit::engine::MakeEngine("fusion", prediction); };
  const EditRequest a = Request(2, "dpmpp2m", 10, 42);
  std::map<std::string, EditResult> alone;
  {
    auto e = MakeEngine();
    ASSERT_TRUE(e->Add(a).ok());
    alone = Drain(*e);
  }
  auto e = MakeEngine();
  // Another request starts first with another sampler, length and guidance
  // (1:1, only its tm row); a third (2:1, no u row) joins later.
  EditRequest b = Request(5, "ddpm", 12, 1);
  b.target_frames = 50;
  b.guidance_text = b.guidance_motion = 1.0;
  ASSERT_TRUE(e->Add(b).ok());
  for (int i = 0; i < 3; ++i) e->Step();
  ASSERT_TRUE(e->Add(a).ok());
  std::map<std::string, EditResult> batched;
  for (int i = 0; e->active() > 0; ++i) {
    if (i == 2) {
      EditRequest c = Request(3, "ddim", 6, 9);
      c.strength = 0.5;
      c.guidance_motion = 1.0;
      ASSERT_TRUE(e->Add(c).ok());
    }
    for (auto& ev : e->Step())
      if (ev.result) batched[ev.id] = *ev.result;
  }
  ASSERT_TRUE(batched.count("r2") && alone.count("r2"));
  const auto& x = alone["r2"].features.data;
  const auto& y = batched["r2"].features.data;
  ASSERT_EQ(x.size(), y.size());
  double worst = 0, peak = 0;
  for (size_t i = 0; i < x.size(); ++i) worst = std::max(worst, double(std::abs(x[i] - y[i])));
  for (float v : x) peak = std::max(peak, double(std::abs(v)));
  if (prediction == "x0") {
    EXPECT_LT(peak, 50.0);
    EXPECT_LT(worst, 1e-4) << "largest value " << peak;
  } else {
    EXPECT_LT(worst, 1e-4 * std::max(1.0, peak)) << "largest value " << peak;
  }
  // The seed matters.
  auto e2 = MakeEngine();
  EditRequest other = a;
  other.seed = 43;
  ASSERT_TRUE(e2->Add(other).ok());
  auto diff = Drain(*e2);
  double d = 0;
  for (size_t i = 0; i < x.size(); ++i) d = std::max(d, double(std::abs(x[i] - diff["r2"].features.data[i])));
  EXPECT_GT(d, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Predictions, BatchingTest, ::testing::Values("x0", "epsilon"));

class LockTest : public ::testing::TestWithParam<bool> {};

// With first-frame statistics (frame 0's translation slot normalised on its
// own) and without: locked values come back exactly, so normalising and
// de-normalising agree on every frame.
TEST_P(LockTest, LocksKeepJointsAndFramesEqualToTheSource) {
  nn::Checkpoint ck = TinyCheckpoint("fusion");
  if (GetParam()) {
    ck.stats.first_frame = true;
    ck.stats.first_mean = {0.0, 0.0, 0.9};
    ck.stats.first_std = {1.0, 1.0, 0.05};
  }
  auto created = CreateEngine(std::move(ck), {});
  ASSERT_TRUE(created.ok()) << created.status();
  auto& e = *created;
  EditRequest r = Request(4, "ddim", 6);
  const int elbow = *motion::JointIndex("left_elbow");
  r.locked_joints = {elbow, 0};
  r.locked_frames = {0, 1, 2};
  ASSERT_TRUE(e->Add(r).ok());
  auto res = Drain(*e)["r4"];
  const auto& src = r.source;
  ASSERT_EQ(res.features.num_frames, src.num_frames);
  double locked = 0, free = 0;
  for (int f = 0; f < src.num_frames; ++f) {
    for (int k = 0; k < 6; ++k) {
      const int c = motion::RotationChannel(elbow, k);
      locked = std::max(locked, double(std::abs(res.features.Frame(f)[c] - src.Frame(f)[c])));
    }
    for (int c = 0; c < 15; ++c) locked = std::max(locked, double(std::abs(res.features.Frame(f)[c] - src.Frame(f)[c])));
    const int knee = motion::RotationChannel(*motion::JointIndex("right_knee"), 0);
    if (f >= 3) free = std::max(free, double(std::abs(res.features.Frame(f)[knee] - src.Frame(f)[knee])));
  }
  for (int f = 0; f < 3; ++f)
    for (int c = 0; c < motion::kFeatureDims; ++c)
      locked = std::max(locked, double(std::abs(res.features.Frame(f)[c] - src.Frame(f)[c])));
  EXPECT_LT(locked, 1e-5);
  EXPECT_GT(free, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Statistics, LockTest, ::testing::Values(false, true));

// retime_source: an edit of another length sees the source retimed to it, the
// same edit as of a source retimed beforehand; the frame similarity stays per
// frame of the request's source.
TEST(EngineTest, RetimeSourceEditsOnTheTargetsTimeAxis) {
  nn::Checkpoint on = TinyCheckpoint("fusion");
  on.config.retime_source = true;
  auto a = CreateEngine(std::move(on), {});
  auto b = CreateEngine(TinyCheckpoint("fusion"), {});
  ASSERT_TRUE(a.ok() && b.ok());
  EditRequest r = Request(3, "ddim", 5);
  const int from = r.source.num_frames, to = from * 2 / 3;
  r.target_frames = to;
  EditRequest pre = r;
  auto retimed = motion::RetimeFeatures(r.source, to, motion::Skeleton::Default());
  ASSERT_TRUE(retimed.ok()) << retimed.status();
  pre.source = *retimed;
  ASSERT_TRUE((*a)->Add(r).ok());
  ASSERT_TRUE((*b)->Add(pre).ok());
  const EditResult ra = Drain(**a)["r3"], rb = Drain(**b)["r3"];
  ASSERT_EQ(ra.features.num_frames, to);
  EXPECT_EQ(ra.features.data, rb.features.data);
  ASSERT_EQ(ra.frame_similarity.size(), static_cast<size_t>(from));
  ASSERT_EQ(rb.frame_similarity.size(), static_cast<size_t>(to));
  for (int i = 0; i < from; ++i)
    EXPECT_EQ(ra.frame_similarity[i], rb.frame_similarity[data::RetimedSourceFrame(i, to, from)]) << i;
  // Without it the same request edits another source: the results differ.
  auto c = CreateEngine(TinyCheckpoint("fusion"), {});
  ASSERT_TRUE(c.ok() && (*c)->Add(r).ok());
  EXPECT_NE(Drain(**c)["r3"].features.data, ra.features.data);
}

// source_residual: the diffusion variable is target − source, so with the
// same weights and seed the result is the plain model's plus the source (the
// test statistics have mean 0, so in raw features too); a lock holds the
// source through the residual's zero. A config without retime_source is
// refused.
TEST(EngineTest, SourceResidualAddsTheSourceBack) {
  EngineOptions eo;
  eo.anchor_to_floor = false;  // compare the raw decoded features
  auto make = [&](bool residual) {
    nn::Checkpoint ck = TinyCheckpoint("fusion", 3, "x0");
    ck.config.retime_source = true;
    ck.config.source_residual = residual;
    auto e = CreateEngine(std::move(ck), eo);
    EXPECT_TRUE(e.ok()) << e.status();
    return *std::move(e);
  };
  auto plain = make(false), residual = make(true);
  EditRequest r = Request(2, "ddim", 6);
  ASSERT_TRUE(plain->Add(r).ok());
  ASSERT_TRUE(residual->Add(r).ok());
  const EditResult a = Drain(*plain)["r2"], b = Drain(*residual)["r2"];
  ASSERT_EQ(b.features.data.size(), r.source.data.size());
  double worst = 0, moved = 0;
  for (size_t i = 0; i < r.source.data.size(); ++i) {
    worst = std::max(worst, double(std::abs(b.features.data[i] - a.features.data[i] - r.source.data[i])));
    moved = std::max(moved, double(std::abs(a.features.data[i])));
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(moved, 1e-2);  // the plain result is not the zero the sum would hide
  // A locked joint keeps the source's channels through the residual's zero.
  EditRequest locked = r;
  const int elbow = *motion::JointIndex("left_elbow");
  locked.locked_joints = {elbow};
  ASSERT_TRUE(residual->Add(locked).ok());
  const EditResult l = Drain(*residual)["r2"];
  for (int f = 0; f < r.source.num_frames; ++f)
    for (int k = 0; k < 6; ++k) {
      const int c = motion::RotationChannel(elbow, k);
      EXPECT_NEAR(l.features.Frame(f)[c], r.source.Frame(f)[c], 1e-5);
    }
  nn::ModelConfig bad = *nn::PresetConfig("tiny");
  bad.source_residual = true;
  bad.retime_source = false;
  const absl::Status s = nn::ValidateModelConfig(bad);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(std::string(s.message()), HasSubstr("retime_source"));
  bad.retime_source = true;
  auto round = nn::ParseModelConfig(nn::ModelConfigToJson(bad));
  ASSERT_TRUE(round.ok()) << round.status();
  EXPECT_TRUE(round->source_residual);
}

// A slot runs only the guidance branches its scales weigh (u unless s_m = 1,
// m unless s_m = s_t), with the same result as running all three.
TEST(EngineTest, GuidanceRunsOnlyTheBranchesItWeighs) {
  struct Case {
    double text, motion;
    int rows_per_step;
  };
  for (const Case& c : {Case{2, 2, 2}, Case{2, 1, 2}, Case{1, 1, 1}, Case{3, 1.5, 3}}) {
    std::vector<float> results[2];
    for (bool skip : {true, false}) {
      EngineOptions o;
      o.skip_unused_branches = skip;
      auto e = CreateEngine(TinyCheckpoint("fusion", 3, "x0"), o);
      ASSERT_TRUE(e.ok()) << e.status();
      EditRequest r = Request(2, "dpmpp2m", 6, 5);
      r.guidance_text = c.text;
      r.guidance_motion = c.motion;
      ASSERT_TRUE((*e)->Add(r).ok());
      auto done = Drain(**e);
      ASSERT_EQ(done.count("r2"), 1u);
      EXPECT_EQ((*e)->rows_denoised(), 6 * (skip ? c.rows_per_step : 3)) << c.text << ":" << c.motion;
      results[skip] = done["r2"].features.data;
    }
    ASSERT_EQ(results[0].size(), results[1].size());
    double worst = 0;
    for (size_t i = 0; i < results[0].size(); ++i)
      worst = std::max(worst, double(std::abs(results[0][i] - results[1][i])));
    EXPECT_LT(worst, 1e-4) << c.text << ":" << c.motion;
  }
}

// The bundled model's edits of the hand-written samples (not made by the
// generator), with and without re-anchoring: the anchored edit is the other
// one passed through AnchorToFloor at the source's floor, its planted feet
// stand on that floor, and its decoded motion follows the anchored features.
// A root lock turns it off. The walk's edit is a stride change, which moves
// the root and keeps the feet planted on 71 of 120 frames (the source: 70):
// the bundled r2's tempo edits slide the feet (21 of 120 planted for "walk
// faster", docs/model-card.md "Limitations"), which leaves too few planted
// frames to check the anchoring on.
TEST(EngineSamplesTest, EditsStandOnTheSourcesFloor) {
  const std::string root = std::string(MOTIONEDIT_SOURCE_DIR) + "/assets";
  for (const char* file : {"squat.npz", "walk.npz"}) {
    auto m = motion::ReadAmassNpz(root + "/samples/" + file);
    ASSERT_TRUE(m.ok()) << m.status();
    auto at30 = motion::Resample(*m, kModelFps);
    ASSERT_TRUE(at30.ok());
    EditRequest r;
    r.id = file;
    r.source = *motion::EncodeFeatures(*at30, motion::Skeleton::Default());
    r.placement = motion::PlacementOf(*at30);
    r.instruction = std::string(file) == "squat.npz" ? "squat deeper" : "take bigger steps";
    r.sampler = "dpmpp2m";
    r.steps = 10;
    auto floor = motion::FloorHeight(r.source);
    ASSERT_TRUE(floor.ok() && floor->has_value());
    for (bool lock_root : {false, true}) {
      SCOPED_TRACE(std::string(file) + (lock_root ? " root locked" : ""));
      r.locked_joints.clear();
      if (lock_root) r.locked_joints = {0};
      EditResult results[2];
      for (bool anchor : {false, true}) {
        auto ck = nn::LoadCheckpoint(root + "/models/default");
        ASSERT_TRUE(ck.ok()) << ck.status();
        EngineOptions o;
        o.anchor_to_floor = anchor;
        auto e = CreateEngine(*std::move(ck), o);
        ASSERT_TRUE(e.ok()) << e.status();
        ASSERT_TRUE((*e)->Add(r).ok());
        results[anchor] = Drain(**e)[r.id];
      }
      if (lock_root) {
        EXPECT_EQ(results[1].features.data, results[0].features.data);
        continue;
      }
      motion::Features expected = results[0].features;
      ASSERT_TRUE(motion::AnchorToFloor(&expected, **floor).ok());
      ASSERT_EQ(results[1].features.data.size(), expected.data.size());
      for (size_t i = 0; i < expected.data.size(); ++i) ASSERT_NEAR(results[1].features.data[i], expected.data[i], 1e-6) << i;
      auto contacts = motion::FindFootContacts(results[1].features);
      ASSERT_TRUE(contacts.ok());
      ASSERT_GT(contacts->num_planted(), results[1].features.num_frames / 4);
      // Planted feet on the floor: typically within 2 cm (the error is
      // smoothed over 0.3 s, so single frames may be a few cm off).
      std::vector<double> off;
      for (int f = 0; f < results[1].features.num_frames; ++f)
        if (contacts->planted[f]) off.push_back(std::abs(contacts->height[f] - **floor));
      std::sort(off.begin(), off.end());
      EXPECT_LT(off[off.size() / 2], 0.02);
      EXPECT_LT(off.back(), 0.08);
      auto decoded = motion::DecodeFeatures(results[1].features, r.placement);
      ASSERT_TRUE(decoded.ok());
      for (int f = 0; f < decoded->num_frames; ++f)
        ASSERT_NEAR(results[1].motion.trans[3 * f + 2], decoded->trans[3 * f + 2], 1e-9) << f;
    }
  }
}

TEST(EngineTest, LowStrengthStaysNearTheSource) {
  auto distance = [](double strength) {
    auto e = MakeEngine();
    EditRequest r = Request(6, "ddim", 20);
    r.strength = strength;
    EXPECT_TRUE(e->Add(r).ok());
    std::map<std::string, int> progress;
    auto res = Drain(*e, &progress)["r6"];
    double s = 0;
    for (size_t i = 0; i < res.features.data.size(); ++i) s += std::abs(res.features.data[i] - r.source.data[i]);
    return std::make_pair(s / res.features.data.size(), progress["r6"]);
  };
  auto [low, low_steps] = distance(0.1);
  auto [full, full_steps] = distance(1.0);
  EXPECT_EQ(full_steps, 20);
  EXPECT_EQ(low_steps, 2);  // proportionally fewer steps
  EXPECT_LT(low, 0.5 * full);
}

TEST(EngineTest, PreviewsCancelAndValidation) {
  auto e = MakeEngine();
  EditRequest r = Request(1, "ddim", 9);
  r.preview_every = 3;
  auto id = e->Add(r);
  ASSERT_TRUE(id.ok());
  int previews = 0;
  while (e->active() > 0)
    for (auto& ev : e->Step())
      if (ev.preview) {
        ++previews;
        EXPECT_EQ(ev.preview->num_frames, r.source.num_frames);
      }
  EXPECT_EQ(previews, 2);  // after steps 3 and 6 (step 9 is the result)
  auto id2 = e->Add(r);
  ASSERT_TRUE(id2.ok());
  EXPECT_EQ(e->active(), 1);
  EXPECT_TRUE(e->Cancel(*id2));
  EXPECT_FALSE(e->Cancel(*id2));
  EXPECT_EQ(e->active(), 0);

  auto expect_error = [&](EditRequest bad, const std::string& text) {
    auto s = e->Add(bad);
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(s.status().message()), HasSubstr(text));
  };
  EditRequest bad = r;
  bad.source.data.pop_back();
  expect_error(bad, "expected");
  bad = r;
  bad.source.data[17] = NAN;
  expect_error(bad, "non-finite");
  bad = r;
  bad.source.num_frames = 0;
  bad.source.data.clear();
  expect_error(bad, "0 frames");
  bad = r;
  bad.source = Source(7, 200);
  expect_error(bad, "at most 64");
  bad = r;
  bad.instruction = "   ";
  expect_error(bad, "instruction is empty");
  bad = r;
  bad.sampler = "euler";
  expect_error(bad, "euler");
  bad = r;
  bad.steps = 51;
  expect_error(bad, "steps 51");
  bad = r;
  bad.source.fps = 60;
  expect_error(bad, "resample");
  bad = r;
  bad.locked_joints = {22};
  expect_error(bad, "locked_joints: joint 22");
  bad = r;
  bad.locked_frames = {1000};
  expect_error(bad, "locked_frames: frame 1000");
  bad = r;
  bad.strength = 0;
  expect_error(bad, "strength");
  bad = r;
  bad.strength = 0.5;
  bad.target_frames = 10;
  expect_error(bad, "target_frames equal");
  EXPECT_EQ(e->active(), 0);
  EngineOptions tpu;
  tpu.device = "tpu";
  EXPECT_FALSE(CreateEngine(TinyCheckpoint("fusion"), tpu).ok());
}

// The hand-written samples of assets/samples (not made by the generator) load,
// resample to the model's rate, and edit with every suggested instruction,
// the result placed where the source stands.
TEST(EngineSamplesTest, HandWrittenSamplesEdit) {
  const std::string dir = std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/samples";
  std::ifstream index(dir + "/samples.json");
  ASSERT_TRUE(index) << dir;
  const auto j = nlohmann::json::parse(index);
  ASSERT_GE(j["samples"].size(), 2u);
  auto e = CreateEngine(TinyCheckpoint("fusion", 3, "epsilon", 128), {});
  ASSERT_TRUE(e.ok()) << e.status();
  std::map<std::string, motion::Placement> placements;
  for (const auto& sample : j["samples"]) {
    auto m = motion::ReadAmassNpz(dir + "/" + sample["file"].get<std::string>());
    ASSERT_TRUE(m.ok()) << m.status();
    EXPECT_EQ(m->num_frames, sample["frames"].get<int>());
    auto at30 = motion::Resample(*m, kModelFps);
    ASSERT_TRUE(at30.ok()) << at30.status();
    EXPECT_EQ(at30->num_frames, 120);  // 4 s
    auto f = motion::EncodeFeatures(*at30, motion::Skeleton::Default());
    ASSERT_TRUE(f.ok()) << f.status();
    const motion::Placement place = motion::PlacementOf(*at30);
    for (const auto& instruction : sample["instructions"]) {
      EditRequest r;
      r.id = sample["file"].get<std::string>() + ": " + instruction.get<std::string>();
      r.source = *f;
      r.placement = place;
      r.instruction = instruction.get<std::string>();
      r.sampler = "ddim";
      r.steps = 3;
      placements[r.id] = place;
      ASSERT_TRUE((*e)->Add(r).ok()) << r.id;
    }
  }
  auto done = Drain(**e);
  EXPECT_EQ(done.size(), 8u);
  for (const auto& [id, res] : done) {
    EXPECT_EQ(res.motion.num_frames, 120) << id;
    EXPECT_EQ(res.joints.size(), 120u * 22 * 3) << id;
    EXPECT_NEAR(res.motion.trans[0], placements[id].x, 1e-6) << id;
    EXPECT_NEAR(res.motion.trans[1], placements[id].y, 1e-6) << id;
  }
}

}  // namespace
}  // namespace motionedit::engine

namespace motionedit::engine {
namespace {

// A busy scenario: requests of different lengths, samplers, guidance and
// strength, joining at different steps; the results by request id.
std::map<std::string, EditResult> BusyRun(const EngineOptions& options, bool word_attention = false,
                                          bool source_input = false) {
  auto created = CreateEngine(TinyCheckpoint("fusion", 3, "x0", 64, word_attention, source_input), options);
  EXPECT_TRUE(created.ok()) << created.status();
  Engine& e = **created;
  EditRequest b = Request(5, "ddpm", 12, 1);
  b.target_frames = 50;
  b.guidance_text = b.guidance_motion = 1.0;
  EXPECT_TRUE(e.Add(b).ok());
  EXPECT_TRUE(e.Add(Request(1, "dpmpp2m", 9, 4)).ok());
  std::map<std::string, EditResult> done;
  for (int i = 0; e.active() > 0 && i < 1000; ++i) {
    if (i == 2) {
      EXPECT_TRUE(e.Add(Request(2, "dpmpp2m", 10, 42)).ok());
    }
    if (i == 3) {
      EditRequest c = Request(3, "ddim", 6, 9);
      c.strength = 0.5;
      c.guidance_motion = 1.0;
      EXPECT_TRUE(e.Add(c).ok());
      EXPECT_TRUE(e.Add(Request(4, "ddim", 7, 11)).ok());
    }
    for (auto& ev : e.Step()) {
      EXPECT_TRUE(ev.error.ok()) << ev.error;
      if (ev.result) done[ev.id] = *ev.result;
    }
  }
  return done;
}

TEST(ChunkingTest, CpuResultsAreBitIdenticalWhateverTheChunksAndThreads) {
  const std::map<std::string, EditResult> want = BusyRun(Chunks(1, 1));
  ASSERT_EQ(want.size(), 5u);
  for (auto [rows, workers] : std::vector<std::pair<int, int>>{{0, 0}, {1, 2}, {2, 2}, {3, 1}, {64, 1}, {64, 3}}) {
    SCOPED_TRACE(absl::StrFormat("chunk_rows %d, cpu_workers %d", rows, workers));
    EngineOptions o;
    o.chunk_rows = rows;
    o.cpu_workers = workers;
    const std::map<std::string, EditResult> got = BusyRun(o);
    ASSERT_EQ(got.size(), want.size());
    for (const auto& [id, r] : want) {
      ASSERT_TRUE(got.count(id)) << id;
      EXPECT_EQ(got.at(id).features.data, r.features.data) << id;  // exactly, not nearly
      EXPECT_EQ(got.at(id).motion.poses, r.motion.poses) << id;
    }
  }
  // A request alone gives exactly what it gives among the others.
  auto alone = CreateEngine(TinyCheckpoint("fusion", 3, "x0"), Chunks(2, 2));
  ASSERT_TRUE(alone.ok());
  ASSERT_TRUE((*alone)->Add(Request(2, "dpmpp2m", 10, 42)).ok());
  const auto one = Drain(**alone);
  EXPECT_EQ(one.at("r2").features.data, want.at("r2").features.data);
  EXPECT_FALSE(CreateEngine(TinyCheckpoint("fusion"), Chunks(-1, 0)).ok());
  EXPECT_FALSE(CreateEngine(TinyCheckpoint("fusion"), Chunks(0, -2)).ok());
}

// A word-attention model serves the same busy scenario, bit for bit whatever
// the CPU chunks, and its results differ from the model's without the words.
TEST(ChunkingTest, WordAttentionResultsAreBitIdenticalWhateverTheChunks) {
  const std::map<std::string, EditResult> want = BusyRun(Chunks(1, 1), true);
  ASSERT_EQ(want.size(), 5u);
  for (auto [rows, workers] : std::vector<std::pair<int, int>>{{0, 0}, {2, 2}, {64, 1}}) {
    SCOPED_TRACE(absl::StrFormat("chunk_rows %d, cpu_workers %d", rows, workers));
    const std::map<std::string, EditResult> got = BusyRun(Chunks(rows, workers), true);
    ASSERT_EQ(got.size(), want.size());
    for (const auto& [id, r] : want) EXPECT_EQ(got.at(id).features.data, r.features.data) << id;
  }
  const std::map<std::string, EditResult> plain = BusyRun(Chunks(1, 1), false);
  EXPECT_NE(plain.at("r1").features.data, want.at("r1").features.data);
}

// A source-input model (each request's source on its target's time axis, of
// different lengths in one batch) serves the busy scenario bit for bit
// whatever the CPU chunks.
TEST(ChunkingTest, SourceInputResultsAreBitIdenticalWhateverTheChunks) {
  const std::map<std::string, EditResult> want = BusyRun(Chunks(1, 1), false, true);
  ASSERT_EQ(want.size(), 5u);
  for (auto [rows, workers] : std::vector<std::pair<int, int>>{{0, 0}, {2, 2}, {64, 1}}) {
    SCOPED_TRACE(absl::StrFormat("chunk_rows %d, cpu_workers %d", rows, workers));
    const std::map<std::string, EditResult> got = BusyRun(Chunks(rows, workers), false, true);
    ASSERT_EQ(got.size(), want.size());
    for (const auto& [id, r] : want) EXPECT_EQ(got.at(id).features.data, r.features.data) << id;
  }
}

}  // namespace
}  // namespace motionedit::engine
