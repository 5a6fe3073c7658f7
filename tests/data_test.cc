// Tests of the synthetic edit dataset: determinism, coverage, plausibility of
// the motions, that each edit family does what its instruction says, the
// ground-truth labels, the on-disk format and the normalisation statistics.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "gmock/gmock.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "gtest/gtest.h"
#include "model/data/actions.h"
#include "model/data/dataset.h"
#include "model/data/edits.h"
#include "model/data/ground_truth.h"
#include "model/data/ops/posed.h"
#include "model/data/retime_source.h"
#include "model/data/source_distance.h"
#include "model/data/stats.h"
#include "model/data/synth.h"
#include "model/motion/features.h"
#include "model/motion/kinematics.h"
#include "tests/test_util.h"

namespace motionedit::data {
namespace {

using ::testing::HasSubstr;
using motion::JointIndex;
using motion::Motion;
using motion::Skeleton;

struct Joints {
  int frames;
  std::vector<double> xyz;  // frames x 22 x 3, world
  motion::Vec3 At(int f, const char* joint) const {
    const int j = *JointIndex(joint);
    const double* p = &xyz[(static_cast<size_t>(f) * 22 + j) * 3];
    return {p[0], p[1], p[2]};
  }
};

Joints Fk(const Motion& m) {
  auto j = motion::ForwardKinematics(Skeleton::Default(), m);
  EXPECT_TRUE(j.ok());
  return {m.num_frames, *j};
}

std::pair<Motion, Motion> Perform(const EditInstance& e, uint64_t seed = 5) {
  Rng rng(seed);
  const Style style = Style::Random(rng);
  auto s = Synthesize(e.source, style, Skeleton::Default(), 30);
  auto t = Synthesize(e.target, style, Skeleton::Default(), 30);
  EXPECT_TRUE(s.ok() && t.ok());
  return {*s, *t};
}

double MinOver(const Joints& j, const char* joint, int axis) {
  double best = 1e9;
  for (int f = 0; f < j.frames; ++f) {
    const auto p = j.At(f, joint);
    best = std::min(best, axis == 0 ? p.x : axis == 1 ? p.y : p.z);
  }
  return best;
}

// Draws edits of a family until one on `action` comes up.
EditInstance EditOn(const std::string& family, Action action, uint64_t seed = 1) {
  const int f = *EditFamilyIndex(family);
  for (uint64_t k = 0; k < 2000; ++k) {
    Rng rng = Rng::For(seed, 7, k);
    EditInstance e = MakeEdit(f, false, rng);
    if (e.source.action == action) return e;
  }
  ADD_FAILURE() << "no " << family << " edit on " << ActionName(action);
  return {};
}

double MaxOver(const Joints& j, const char* joint, int axis) {
  double best = -1e9;
  for (int f = 0; f < j.frames; ++f) {
    const auto p = j.At(f, joint);
    best = std::max(best, axis == 0 ? p.x : axis == 1 ? p.y : p.z);
  }
  return best;
}

// Content words of a phrasing: lower-case words split at spaces and commas,
// less the fillers that say nothing about the edit.
TEST(SynthTest, NoTrainingPhrasingNearlyMatchesAHeldOutOneOfAnyFamily) {
  // Held-out wording must stay unseen across families too: no training
  // phrasing contains a held-out one, and none of three or more content
  // words shares 60 % or more of them with one (the rule the session-8
  // phrasings were filtered by; two-word basics such as "lean forward" are
  // the families' own words, not near-copies).
  for (const auto& f : AllEditFamilies())
    for (const std::string& p : f.phrasings) {
      std::string held;
      EXPECT_FALSE(NearlyMatchesHeldOut(p, &held)) << f.name << ": '" << p << "' nearly matches held-out '" << held << "'";
    }
  // The rule itself, on made-up wordings against the table's held-out ones.
  const std::string h = AllEditFamilies()[0].held_out_phrasings[0];
  EXPECT_TRUE(NearlyMatchesHeldOut("now " + h + " please"));        // contains it
  EXPECT_TRUE(NearlyMatchesHeldOut("please " + h));                  // the same content words
  EXPECT_FALSE(NearlyMatchesHeldOut("wiggle the toes of both feet"));  // nothing shared
}

TEST(SynthTest, CoversTheRequiredActionsAndFamilies) {
  EXPECT_GE(AllActions().size(), 10u);
  const auto& families = AllEditFamilies();
  EXPECT_GE(families.size(), 12u);
  std::set<std::string> names;
  for (const auto& f : families) {
    names.insert(f.name);
    EXPECT_GE(f.phrasings.size(), 4u) << f.name;
    EXPECT_GE(f.held_out_phrasings.size(), 2u) << f.name;
    EXPECT_FALSE(f.actions.empty()) << f.name;
    // The held-out phrasings test wording the model never saw: none is a
    // seen phrasing or a part of one, and no phrasing is listed twice.
    std::set<std::string> seen(f.phrasings.begin(), f.phrasings.end());
    EXPECT_EQ(seen.size(), f.phrasings.size()) << f.name << ": a seen phrasing is listed twice";
    for (const std::string& h : f.held_out_phrasings)
      for (const std::string& p : f.phrasings)
        EXPECT_EQ(p.find(h), std::string::npos) << f.name << ": held-out '" << h << "' inside seen '" << p << "'";
  }
  for (const char* want : {"raise_arm", "lower_arm", "other_side", "faster", "slower", "bigger_steps",
                           "smaller_steps", "squat_deeper", "squat_shallower", "jump_higher", "turn_left",
                           "turn_right", "lean_forward", "stand_straighter", "kick_higher", "arms_wider",
                           "earlier", "later", "keep_arms_still"})
    EXPECT_TRUE(names.count(want)) << want;
}

TEST(SynthTest, DeterministicBySeedAndIndependentOfThreads) {
  SynthOptions opt;
  opt.pairs = 24;
  opt.seed = 9;
  opt.num_threads = 1;
  auto a = GenerateTriplets(opt);
  opt.num_threads = 2;
  auto b = GenerateTriplets(opt);
  ASSERT_TRUE(a.ok() && b.ok());
  for (size_t i = 0; i < a->size(); ++i) {
    EXPECT_EQ((*a)[i].info.instruction, (*b)[i].info.instruction);
    EXPECT_EQ((*a)[i].source.data, (*b)[i].source.data);
    EXPECT_EQ((*a)[i].target.data, (*b)[i].target.data);
    EXPECT_EQ((*a)[i].sdtw_divergence, (*b)[i].sdtw_divergence);
  }
  // A single sample is the same as in the batch; another seed differs.
  auto one = GenerateTriplet(opt, 5);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->source.data, (*a)[5].source.data);
  opt.seed = 10;
  auto c = GenerateTriplet(opt, 5);
  ASSERT_TRUE(c.ok());
  EXPECT_NE(c->source.data, (*a)[5].source.data);
}

TEST(SynthTest, SplitsAndHeldOutPhrasings) {
  SynthOptions opt;
  opt.pairs = 400;
  opt.compute_softdtw = false;
  opt.held_out_share = 0.1;
  auto all = GenerateTriplets(opt);
  ASSERT_TRUE(all.ok());
  std::map<std::string, int> splits;
  std::set<std::string> train_text, held_text;
  for (const auto& t : *all) {
    ++splits[t.info.split];
    if (t.info.held_out_phrasing) {
      EXPECT_EQ(t.info.split, "test") << t.info.instruction;
      held_text.insert(t.info.instruction);
    }
    if (t.info.split == "train") train_text.insert(t.info.instruction);
  }
  EXPECT_GT(splits["train"], 240);
  EXPECT_GT(splits["val"], 15);
  EXPECT_GT(splits["test"], 40);
  for (const auto& t : *all) {
    EXPECT_LE(t.source.num_frames, opt.max_frames);
    EXPECT_LE(t.target.num_frames, opt.max_frames);
  }
  EXPECT_FALSE(held_text.empty());
  for (const auto& h : held_text) EXPECT_FALSE(train_text.count(h)) << h;
}

TEST(SynthTest, EveryActionIsPhysicallyPlausible) {
  for (Action a : AllActions()) {
    for (uint64_t seed = 0; seed < 3; ++seed) {
      Rng rng(seed * 31 + static_cast<int>(a));
      const ActionParams p = RandomParams(a, rng);
      const Style style = Style::Random(rng);
      auto m = Synthesize(p, style, Skeleton::Default(), 30);
      ASSERT_TRUE(m.ok()) << ActionName(a);
      ASSERT_TRUE(motion::ValidateMotion(*m).ok());
      const Joints j = Fk(*m);
      double lowest = 1e9, max_speed = 0;
      for (int f = 0; f < j.frames; ++f) {
        for (int k = 0; k < 22; ++k) lowest = std::min(lowest, j.xyz[(f * 22 + k) * 3 + 2]);
        // Upright: the head stays above the pelvis.
        EXPECT_GT(j.At(f, "head").z, j.At(f, "pelvis").z + 0.15) << ActionName(a) << " frame " << f;
        if (f > 0)
          for (int k = 0; k < 22; ++k) {
            const double* p0 = &j.xyz[((f - 1) * 22 + k) * 3];
            const double* p1 = &j.xyz[(f * 22 + k) * 3];
            const double d = std::sqrt((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]) +
                                       (p1[2] - p0[2]) * (p1[2] - p0[2]));
            max_speed = std::max(max_speed, d * 30);
          }
      }
      EXPECT_NEAR(lowest, 0.02, 0.03) << ActionName(a) << ": feet on the floor";
      EXPECT_LT(max_speed, 12.0) << ActionName(a) << ": no joint teleports";
      EXPECT_GT(j.frames, 30) << ActionName(a);
    }
  }
}

TEST(EditTest, ArmEditsMoveTheNamedArm) {
  for (Action action : {Action::kWave, Action::kRaiseArms, Action::kStand, Action::kWalk, Action::kJog}) {
    const EditInstance up = EditOn("raise_arm", action);
    const auto [s, t] = Perform(up);
    const char* wrist = up.source.raise_side == Side::kLeft ? "left_wrist" : "right_wrist";
    EXPECT_THAT(absl::AsciiStrToLower(up.instruction), HasSubstr(SideName(up.source.raise_side)));  // may be capitalised
    EXPECT_GT(MaxOver(Fk(t), wrist, 2), MaxOver(Fk(s), wrist, 2) + 0.05) << ActionName(action);
    const EditInstance down = EditOn("lower_arm", action);
    const auto [s2, t2] = Perform(down);
    const char* wrist2 = down.source.raise_side == Side::kLeft ? "left_wrist" : "right_wrist";
    EXPECT_LT(MaxOver(Fk(t2), wrist2, 2), MaxOver(Fk(s2), wrist2, 2) - 0.05) << ActionName(action);
  }
}

// --min_arm_rise: the generator's arm edits that move the wrist less are drawn
// again; every other triplet is the one drawn without the rule.
TEST(SynthTest, MinArmRiseRedrawsArmEditsThatBarelyMoveTheWrist) {
  SynthOptions plain;
  plain.compute_softdtw = false;
  SynthOptions strict = plain;
  strict.min_arm_rise = 0.15;
  const auto& families = AllEditFamilies();
  const auto rise = [](const Triplet& t, bool raise) {
    const motion::Skeleton& sk = motion::Skeleton::Default();
    const ops::PosedMotion s(*motion::DecodeFeatures(t.source), sk), g(*motion::DecodeFeatures(t.target), sk);
    const int side = absl::StrContains(absl::AsciiStrToLower(t.info.instruction), "left") ? 0 : 1;
    return raise ? ops::WristRise(s, g, side) : ops::WristRise(g, s, side);
  };
  int arm = 0, small_before = 0;
  for (int i = 0; i < 190; ++i) {
    const std::string family = families[GeneratorFamily(i)].name;
    auto a = GenerateTriplet(plain, i), b = GenerateTriplet(strict, i);
    ASSERT_TRUE(a.ok() && b.ok()) << i;
    if (family != "raise_arm" && family != "lower_arm") {
      EXPECT_EQ(a->target.data, b->target.data) << i << " " << family;
      continue;
    }
    ++arm;
    const bool raise = family == "raise_arm";
    if (rise(*a, raise) < 0.15) ++small_before;
    EXPECT_GE(rise(*b, raise), 0.15) << i << " " << family << ": " << b->info.instruction;
    EXPECT_EQ(b->info.family, family);
  }
  EXPECT_EQ(arm, 20);
  std::printf("%d of %d generator arm edits move the wrist less than 0.15 m without the rule\n", small_before, arm);
  EXPECT_GT(small_before, 0) << "without the rule some arm edits move the wrist less than 0.15 m";
}

TEST(EditTest, OtherSideSwapsTheWavingHand) {
  const EditInstance e = EditOn("other_side", Action::kWave);
  const auto [s, t] = Perform(e);
  const bool left = e.source.side == Side::kLeft;
  const Joints js = Fk(s), jt = Fk(t);
  EXPECT_GT(MaxOver(js, left ? "left_wrist" : "right_wrist", 2), MaxOver(js, left ? "right_wrist" : "left_wrist", 2) + 0.3);
  EXPECT_GT(MaxOver(jt, left ? "right_wrist" : "left_wrist", 2), MaxOver(jt, left ? "left_wrist" : "right_wrist", 2) + 0.3);
}

// "swap {limb}s" on a kick reads "swap feet"; no instruction says "foots".
TEST(EditTest, PluralLimbsAreSpelledRight) {
  const int f = *EditFamilyIndex("other_side");
  int feet = 0, legs = 0;
  for (uint64_t k = 0; k < 4000; ++k) {
    Rng rng = Rng::For(3, 7, k);
    const EditInstance e = MakeEdit(f, false, rng);
    const std::string text = absl::AsciiStrToLower(e.instruction);
    EXPECT_EQ(text.find("foots"), std::string::npos) << e.instruction;
    EXPECT_EQ(text.find("{"), std::string::npos) << e.instruction;
    if (text.find("feet") != std::string::npos) ++feet;
    if (text.find("legs") != std::string::npos) ++legs;
  }
  EXPECT_GT(feet, 0);
  EXPECT_GT(legs, 0);
}

TEST(EditTest, TempoEditsChangeTheLength) {
  for (Action a : {Action::kWalk, Action::kWave, Action::kSquat}) {
    const auto [s, t] = Perform(EditOn("faster", a));
    EXPECT_LT(t.num_frames, s.num_frames * 0.8) << ActionName(a);
    const auto [s2, t2] = Perform(EditOn("slower", a));
    EXPECT_GT(t2.num_frames, s2.num_frames * 1.3) << ActionName(a);
  }
}

// A generated triplet of `family` on `action` (the first such index).
Triplet FindTriplet(const std::string& family, const std::string& action) {
  SynthOptions opt;
  opt.compute_softdtw = false;
  for (int i = 0; i < 5000; ++i) {
    auto t = GenerateTriplet(opt, i);
    EXPECT_TRUE(t.ok()) << t.status();
    if (t.ok() && t->info.family == family && t->info.action == action) return *t;
  }
  ADD_FAILURE() << "no " << family << " " << action;
  return {};
}

// Mean absolute difference of the joint-position channels, frame by frame over the shorter.
double PositionGap(const motion::Features& a, const motion::Features& b) {
  double sum = 0;
  const int n = std::min(a.num_frames, b.num_frames);
  for (int f = 0; f < n; ++f)
    for (int c = motion::kJointPosOffset; c < motion::kFeatureDims; ++c) sum += std::abs(a.Frame(f)[c] - b.Frame(f)[c]);
  return sum / (n * 66.0);
}

TEST(RetimeSourceTest, PutsATempoEditsSourceOnTheTargetsFrames) {
  for (const char* family : {"faster", "slower"}) {
    const Triplet t = FindTriplet(family, "walk");
    ASSERT_NE(t.source.num_frames, t.target.num_frames);
    Triplet r = t;
    ASSERT_TRUE(RetimeSourceToTarget(r).ok());
    const int from = t.source.num_frames, to = t.target.num_frames;
    ASSERT_EQ(r.source.num_frames, to);
    EXPECT_EQ(t.source_frames_before_retime, 0);
    EXPECT_EQ(r.source_frames_before_retime, from) << "the tempo input reads the length it had";
    ASSERT_EQ(r.frame_similarity.size(), static_cast<size_t>(to));
    ASSERT_EQ(r.source_frame_changed.size(), static_cast<size_t>(to));
    for (int k = 0; k < to; ++k) EXPECT_EQ(r.frame_similarity[k], t.frame_similarity[RetimedSourceFrame(k, from, to)]);
    // A tempo edit's target is its source played in another time: retimed,
    // the source lies on the target pose for pose; as it was, it does not.
    EXPECT_LT(PositionGap(r.source, t.target), 0.02) << family;
    EXPECT_GT(PositionGap(t.source, t.target), 2 * PositionGap(r.source, t.target)) << family;
  }
  EXPECT_EQ(RetimedSourceFrame(0, 40, 30), 0);
  EXPECT_EQ(RetimedSourceFrame(29, 40, 30), 39);
  EXPECT_EQ(RetimedSourceFrame(5, 7, 1), 0);
  Triplet same = FindTriplet("raise_arm", "walk");
  const std::vector<float> before = same.source.data;
  ASSERT_TRUE(RetimeSourceToTarget(same).ok());
  EXPECT_EQ(same.source.data, before);
  EXPECT_EQ(same.source_frames_before_retime, 0);
  EXPECT_DOUBLE_EQ(TempoLogRatio(50, 30), std::log(50.0 / 30.0));
  EXPECT_EQ(TempoLogRatio(40, 40), 0.0);
  EXPECT_EQ(TempoLogRatio(0, 30), 0.0);
}

// The joint head's targets follow the retimed source: recomputed on the pair
// the model sees, and a tempo edit's retimed source scores near zero.
TEST(RetimeSourceTest, SoftDtwTargetsAreThoseOfTheRetimedPair) {
  Triplet t = FindTriplet("slower", "walk");
  auto stored = ComputeSoftDtwTargets({&t.source}, {&t.target}, 10.0, 1);
  ASSERT_TRUE(stored.ok());
  t.sdtw_raw = stored->raw[0];
  t.sdtw_divergence = stored->divergence[0];
  t.sdtw_debiased = stored->debiased[0];
  t.has_softdtw = true;
  Triplet r = t;
  ASSERT_TRUE(RetimeSourceToTarget(r, 10.0).ok());
  auto fresh = ComputeSoftDtwTargets({&r.source}, {&r.target}, 10.0, 1);
  ASSERT_TRUE(fresh.ok());
  EXPECT_EQ(r.sdtw_raw, fresh->raw[0]);
  EXPECT_EQ(r.sdtw_divergence, fresh->divergence[0]);
  EXPECT_EQ(r.sdtw_debiased, fresh->debiased[0]);
  double before = 0, after = 0;
  for (int c = 0; c < motion::kNumRotationChannels; ++c) before += t.sdtw_divergence[c], after += r.sdtw_divergence[c];
  EXPECT_LT(after, before);
}

// The joint head's standardisation follows the same pairs: with
// retime_source, the statistics of the retimed pairs' targets.
TEST(RetimeSourceTest, TargetStatisticsOfTheRetimedPairs) {
  std::vector<Triplet> ts = {FindTriplet("slower", "walk"), FindTriplet("faster", "jog")};
  ASSERT_TRUE(AddSoftDtwTargets(&ts, 10.0, 1).ok());
  for (Triplet& t : ts) t.info.split = "train";
  const std::string dir = testing::MakeTempDir("retime-stats") + "/ds";
  DatasetMeta meta;
  meta.softdtw_gamma = 10.0;
  ASSERT_TRUE(WriteDataset(dir, ts, meta).ok());
  auto ds = Dataset::Load(dir);
  ASSERT_TRUE(ds.ok()) << ds.status();
  auto plain = ComputeTargetStats(*ds, "divergence", "train");
  auto retimed = ComputeTargetStats(*ds, "divergence", "train", /*retime_source=*/true);
  ASSERT_TRUE(plain.ok() && retimed.ok());
  Triplet a = ds->Get(0), b = ds->Get(1);
  ASSERT_TRUE(RetimeSourceToTarget(a, 10.0).ok() && RetimeSourceToTarget(b, 10.0).ok());
  for (int c = 0; c < motion::kNumRotationChannels; ++c)
    EXPECT_NEAR(retimed->mean[c], 0.5 * (a.sdtw_divergence[c] + b.sdtw_divergence[c]), 1e-4) << c;
  EXPECT_NE(plain->mean, retimed->mean);
}

double PathLength(const Motion& m) {
  double d = 0;
  for (int f = 1; f < m.num_frames; ++f) {
    const auto a = m.Translation(f - 1), b = m.Translation(f);
    d += std::hypot(b.x - a.x, b.y - a.y);
  }
  return d;
}

TEST(EditTest, LocomotionEdits) {
  const auto [s, t] = Perform(EditOn("bigger_steps", Action::kWalk));
  EXPECT_GT(PathLength(t), PathLength(s) * 1.25);
  const auto [s2, t2] = Perform(EditOn("smaller_steps", Action::kWalk));
  EXPECT_LT(PathLength(t2), PathLength(s2) * 0.8);
  for (const char* fam : {"turn_left", "turn_right"}) {
    const auto [s3, t3] = Perform(EditOn(fam, Action::kWalk));
    const auto heading = [](const Motion& m, int f) { return motion::HeadingOf(motion::AxisAngleToMatrix(m.Rotation(f, 0))); };
    const double turn = std::remainder(heading(t3, t3.num_frames - 1) - heading(t3, 0), 2 * M_PI);
    const double src_turn = std::remainder(heading(s3, s3.num_frames - 1) - heading(s3, 0), 2 * M_PI);
    EXPECT_NEAR(src_turn, 0, 0.2);
    if (std::string(fam) == "turn_left") EXPECT_GT(turn, 0.8);  // + = counter-clockwise = left
    else EXPECT_LT(turn, -0.8);
  }
}

// Squats cover the depths people squat to: the hand-written squat of
// assets/samples (lowest pelvis 0.575 m) lies inside the range of the
// generated ones, for plain squats and for both ends of the depth edits.
TEST(EditTest, SquatDepthsCoverADeepHandWrittenSquat) {
  double plain = 9, deeper_target = 9, shallower_source = 9, shallowest = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    Rng rng(seed);
    const ActionParams p = RandomParams(Action::kSquat, rng);
    const Style style = Style::Random(rng);
    auto m = Synthesize(p, style, Skeleton::Default(), 30);
    ASSERT_TRUE(m.ok());
    const double lo = MinOver(Fk(*m), "pelvis", 2);
    plain = std::min(plain, lo);
    shallowest = std::max(shallowest, lo);
    const auto [s, t] = Perform(EditOn("squat_deeper", Action::kSquat, seed), seed);
    deeper_target = std::min(deeper_target, MinOver(Fk(t), "pelvis", 2));
    const auto [s2, t2] = Perform(EditOn("squat_shallower", Action::kSquat, seed), seed);
    shallower_source = std::min(shallower_source, MinOver(Fk(s2), "pelvis", 2));
  }
  std::printf("lowest pelvis: plain %.3f (shallowest %.3f), deeper targets %.3f, shallower sources %.3f\n", plain,
              shallowest, deeper_target, shallower_source);
  EXPECT_LT(plain, 0.56);
  EXPECT_LT(deeper_target, 0.55) << "a deeper squat than the hand-written one";
  EXPECT_LT(shallower_source, 0.56);
}

TEST(EditTest, BodyEdits) {
  {
    const auto [s, t] = Perform(EditOn("squat_deeper", Action::kSquat));
    EXPECT_LT(MinOver(Fk(t), "pelvis", 2), MinOver(Fk(s), "pelvis", 2) - 0.08);
  }
  {
    const auto [s, t] = Perform(EditOn("jump_higher", Action::kJump));
    EXPECT_GT(MaxOver(Fk(t), "pelvis", 2), MaxOver(Fk(s), "pelvis", 2) + 0.1);
  }
  {
    const EditInstance e = EditOn("kick_higher", Action::kKick);
    const auto [s, t] = Perform(e);
    const char* foot = e.source.side == Side::kLeft ? "left_ankle" : "right_ankle";
    EXPECT_GT(MaxOver(Fk(t), foot, 2), MaxOver(Fk(s), foot, 2) + 0.1);
  }
  {
    const auto [s, t] = Perform(EditOn("keep_arms_still", Action::kWalk));
    auto swing = [](const Motion& m) {
      double lo = 1e9, hi = -1e9;
      for (int f = 0; f < m.num_frames; ++f) {
        const double v = m.Rotation(f, *JointIndex("left_shoulder")).x;
        lo = std::min(lo, v), hi = std::max(hi, v);
      }
      return hi - lo;
    };
    EXPECT_LT(swing(t), 0.5 * swing(s));
  }
}

TEST(EditTest, LeanAndTimingEdits) {
  // Lean forward: the head moves ahead of the pelvis (in the facing direction).
  auto ahead = [](const Motion& m) {
    const Joints j = Fk(m);
    double sum = 0;
    for (int f = 0; f < j.frames; ++f) {
      const auto fwd = motion::RotZ(motion::HeadingOf(motion::AxisAngleToMatrix(m.Rotation(f, 0)))) * motion::Vec3{0, -1, 0};
      sum += (j.At(f, "head") - j.At(f, "pelvis")).Dot(fwd);
    }
    return sum / j.frames;
  };
  const auto [s, t] = Perform(EditOn("lean_forward", Action::kStand));
  EXPECT_GT(ahead(t), ahead(s) + 0.1);
  const auto [s2, t2] = Perform(EditOn("stand_straighter", Action::kStand));
  EXPECT_LT(ahead(t2), ahead(s2) - 0.1);
  // Earlier / later: the wave's peak comes sooner / later.
  for (const char* fam : {"earlier", "later"}) {
    const EditInstance e = EditOn(fam, Action::kWave);
    const auto [s3, t3] = Perform(e);
    const char* wrist = e.source.side == Side::kLeft ? "left_wrist" : "right_wrist";
    auto first_up = [&](const Motion& m) {
      const Joints j = Fk(m);
      for (int f = 0; f < j.frames; ++f)
        if (j.At(f, wrist).z > j.At(f, "head").z) return f;
      return j.frames;
    };
    if (std::string(fam) == "earlier") EXPECT_LT(first_up(t3), first_up(s3) - 10);
    else EXPECT_GT(first_up(t3), first_up(s3) + 10);
  }
}

TEST(LabelTest, IdentityHasNoChangesAndRaiseArmLabelsThatArm) {
  SynthOptions opt;
  opt.compute_softdtw = false;
  auto t = GenerateTriplet(opt, *EditFamilyIndex("raise_arm"));  // index == family: a raise_arm sample
  ASSERT_TRUE(t.ok());
  ASSERT_EQ(t->info.family, "raise_arm");
  auto same = LabelEdit(t->source, t->source, false);
  ASSERT_TRUE(same.ok());
  for (auto v : same->changed_joints) EXPECT_EQ(v, 0);
  for (auto v : same->source_frame_changed) EXPECT_EQ(v, 0);
  for (auto v : same->frame_similarity) EXPECT_EQ(v, 0);
  const bool left = t->info.instruction.find("left") != std::string::npos;
  EXPECT_EQ(t->changed_joints[*JointIndex(left ? "left_shoulder" : "right_shoulder")], 1) << t->info.instruction;
  EXPECT_EQ(t->changed_joints[*JointIndex(left ? "right_shoulder" : "left_shoulder")], 0) << t->info.instruction;
  EXPECT_EQ(t->changed_joints[*JointIndex("left_knee")], 0);
  int changed = 0, dissimilar = 0;
  for (auto v : t->source_frame_changed) changed += v;
  for (auto v : t->frame_similarity) dissimilar += v > 0;
  EXPECT_GT(changed, 0);
  EXPECT_LT(changed, t->source.num_frames);  // the raise has a window
  EXPECT_GT(dissimilar, 0);
  // Timing edits mark every frame.
  auto timing = LabelEdit(t->source, t->target, true);
  ASSERT_TRUE(timing.ok());
  for (auto v : timing->source_frame_changed) EXPECT_EQ(v, 1);
}

TEST(LabelTest, DtwPathIsMonotoneAndAbsorbsARepeatedFrame) {
  const std::vector<double> x = {0, 1, 2, 3}, y = {0, 1, 1, 2, 3};
  const auto path = DtwPath(x, 4, y, 5, 1);
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.front(), std::make_pair(0, 0));
  EXPECT_EQ(path.back(), std::make_pair(3, 4));
  for (size_t k = 1; k < path.size(); ++k) {
    EXPECT_GE(path[k].first, path[k - 1].first);
    EXPECT_GE(path[k].second, path[k - 1].second);
    EXPECT_EQ(x[path[k].first], y[path[k].second]);  // zero-cost alignment exists
  }
}

TEST(LabelTest, SoftDtwTargetsModes) {
  SynthOptions opt;
  opt.pairs = 3;
  auto all = GenerateTriplets(opt);
  ASSERT_TRUE(all.ok());
  const auto& t = (*all)[0];
  ASSERT_TRUE(t.has_softdtw);
  std::vector<const motion::Features*> a = {&t.source}, b = {&t.source};
  auto self = ComputeSoftDtwTargets(a, b, 10.0, 1);
  ASSERT_TRUE(self.ok());
  for (double v : self->divergence[0]) EXPECT_NEAR(v, 0, 1e-6);
  // Raw is dominated by the length term; debiased and divergence are not.
  double raw = 0, deb = 0;
  for (int c = 0; c < 126; ++c) raw += std::abs(t.sdtw_raw[c]), deb += std::abs(t.sdtw_debiased[c]);
  EXPECT_GT(raw / 126, 100.0);
  EXPECT_LT(deb / 126, raw / 126 / 5);
}

TEST(DatasetTest, WriteLoadRoundTripAndErrors) {
  SynthOptions opt;
  opt.pairs = 6;
  auto all = GenerateTriplets(opt);
  ASSERT_TRUE(all.ok());
  const std::string dir = testing::MakeTempDir("dataset") + "/ds";
  DatasetMeta meta;
  meta.seed = 1;
  ASSERT_TRUE(WriteDataset(dir, *all, meta).ok());
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(dir).parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "temporary left behind";
  auto ds = Dataset::Load(dir);
  ASSERT_TRUE(ds.ok()) << ds.status();
  ASSERT_EQ(ds->size(), 6u);
  EXPECT_TRUE(ds->has_labels());
  EXPECT_TRUE(ds->has_softdtw());
  for (size_t i = 0; i < 6; ++i) {
    const Triplet t = ds->Get(i);
    EXPECT_EQ(t.info.instruction, (*all)[i].info.instruction);
    EXPECT_EQ(t.source.data, (*all)[i].source.data);
    EXPECT_EQ(t.target.data, (*all)[i].target.data);
    EXPECT_EQ(t.changed_joints, (*all)[i].changed_joints);
    EXPECT_EQ(t.frame_similarity, (*all)[i].frame_similarity);
    EXPECT_EQ(t.sdtw_debiased, (*all)[i].sdtw_debiased);
  }
  EXPECT_THAT(std::string(Dataset::Load(dir + "/nope").status().message()), HasSubstr("no manifest.json"));
  // A manifest pointing past the features is an error, not a crash.
  std::ifstream in(dir + "/manifest.json");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto pos = text.find("\"frames\": ");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 10, "\"frames\": 99999");
  std::ofstream(dir + "/manifest.json") << text;
  EXPECT_THAT(std::string(Dataset::Load(dir).status().message()), HasSubstr("shorter than the manifest"));
}

TEST(StatsTest, ConstantDimensionsPassThroughAndSmallOnesAreFloored) {
  SynthOptions opt;
  opt.pairs = 20;
  opt.compute_softdtw = false;
  auto all = GenerateTriplets(opt);
  ASSERT_TRUE(all.ok());
  const std::string dir = testing::MakeTempDir("stats") + "/ds";
  ASSERT_TRUE(WriteDataset(dir, *all, {}).ok());
  auto ds = Dataset::Load(dir);
  ASSERT_TRUE(ds.ok());
  auto st = ComputeFeatureStats(*ds, "");
  ASSERT_TRUE(st.ok());
  // The pelvis position relative to itself is always 0: passed through.
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(st->raw_std[motion::kJointPosOffset + k], 0.0);
    EXPECT_EQ(st->std[motion::kJointPosOffset + k], 1.0);
  }
  // Floors: the dimensions decoding integrates (translation delta, heading
  // change) at kMinIntegratedStd, the others at kMinStd.
  for (int d = 0; d < motion::kFeatureDims; ++d) {
    const bool integrated = d < 3 || (d >= motion::kHeadingDeltaOffset && d < motion::kHeadingDeltaOffset + 6);
    EXPECT_GE(st->std[d], integrated ? kMinIntegratedStd : kMinStd) << d;
  }
  // Frame 0's translation slot (0, 0, root height) has its own statistics:
  // mean height about a standing pelvis, and the per-frame deltas of [0:3]
  // are measured without it (their mean is a step, not a height).
  ASSERT_TRUE(st->first_frame);
  EXPECT_EQ(st->first_mean[0], 0.0);
  EXPECT_EQ(st->first_std[0], 1.0);  // constant: passed through
  EXPECT_GT(st->first_mean[2], 0.5);
  EXPECT_LT(st->first_mean[2], 1.5);
  EXPECT_LT(std::abs(st->mean[2]), 0.01);
  EXPECT_LT(st->std[2], 0.05);
  // Normalise then denormalise restores the features; frame 0's height
  // normalises to a value of order 1, not hundreds of standard deviations.
  {
    motion::Features g = (*all)[0].source;
    st->Normalise(&g);
    EXPECT_LT(std::abs(g.Frame(0)[2]), 10.0);
  }
  motion::Features f = (*all)[0].source;
  st->Normalise(&f);
  st->Denormalise(&f);
  for (size_t i = 0; i < f.data.size(); ++i) ASSERT_NEAR(f.data[i], (*all)[0].source.data[i], 1e-5);
  const std::string path = dir + "/stats.safetensors";
  ASSERT_TRUE(WriteFeatureStats(path, *st).ok());
  auto back = ReadFeatureStats(path);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->mean, st->mean);
  EXPECT_EQ(back->frames, st->frames);
  EXPECT_TRUE(back->first_frame);
  EXPECT_EQ(back->first_mean, st->first_mean);
  EXPECT_EQ(back->first_std, st->first_std);
  // A first-version file (no first-frame tensors) normalises frame 0 like the rest.
  io::TensorMap v1 = FeatureStatsTensors(*st);
  v1.erase("first_mean");
  v1.erase("first_std");
  ASSERT_TRUE(io::WriteSafeTensors(dir + "/v1.safetensors", v1, {}).ok());
  auto old = ReadFeatureStats(dir + "/v1.safetensors");
  ASSERT_TRUE(old.ok()) << old.status();
  EXPECT_FALSE(old->first_frame);
  EXPECT_EQ(old->Mean(0, 2), old->mean[2]);
  v1.erase("std");
  v1["first_mean"] = FeatureStatsTensors(*st)["first_mean"];
  ASSERT_TRUE(io::WriteSafeTensors(dir + "/bad.safetensors", v1, {}).ok());
  EXPECT_FALSE(ReadFeatureStats(dir + "/bad.safetensors").ok());
}

TEST(DataToolTest, SynthInspectStatsFromTheCommandLine) {
  const std::string dir = testing::MakeTempDir("tool");
  const std::string tool = testing::BinaryPath("motionedit-train");
  std::string out;
  ASSERT_EQ(testing::RunCommand(tool + " data synth --out " + dir + "/a --pairs 8 --seed 4 --progress=false", &out), 0) << out;
  ASSERT_EQ(testing::RunCommand(tool + " data synth --out " + dir + "/b --pairs 8 --seed 4 --progress=false", &out), 0) << out;
  auto bytes = [](const std::string& p) { std::ifstream in(p, std::ios::binary); std::stringstream ss; ss << in.rdbuf(); return ss.str(); };
  EXPECT_EQ(bytes(dir + "/a/data.safetensors"), bytes(dir + "/b/data.safetensors")) << "same seed, same bytes";
  EXPECT_EQ(bytes(dir + "/a/manifest.json"), bytes(dir + "/b/manifest.json"));

  ASSERT_EQ(testing::RunCommand(tool + " data inspect " + dir + "/a --index 3 --json --mode divergence", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("\"instruction\""));
  EXPECT_THAT(out, HasSubstr("\"mode\":\"divergence\""));
  EXPECT_THAT(out, HasSubstr("\"gamma\":10"));
  EXPECT_THAT(out, HasSubstr("\"changed_joints\""));
  EXPECT_THAT(out, HasSubstr("\"source_features\":[["));

  ASSERT_EQ(testing::RunCommand(tool + " data stats " + dir + "/a --out " + dir + "/stats.safetensors", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("8 triplets"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/stats.safetensors"));

  // The source distance's distribution over a split, against those statistics.
  ASSERT_EQ(testing::RunCommand(tool + " data distance " + dir + "/a --split all --stats " + dir + "/stats.safetensors", &out), 0)
      << out;
  EXPECT_THAT(out, HasSubstr("all split: 8 sources"));
  {
    std::istringstream lines(out);
    std::string line;
    int rows = 0;
    while (std::getline(lines, line)) {
      std::istringstream row(line);
      std::string name;
      double p50, p90, p99, max;
      if (!(row >> name >> p50 >> p90 >> p99 >> max)) continue;
      ++rows;
      EXPECT_LE(p50, p90) << line;
      EXPECT_LE(p90, p99) << line;
      EXPECT_LE(p99, max) << line;
      EXPECT_GT(p50, 0) << line;
    }
    EXPECT_EQ(rows, kNumJointGroups + 1) << out;  // every group and the worst
  }
  EXPECT_THAT(out, HasSubstr("above the warning threshold 3.0: "));
  EXPECT_EQ(testing::RunCommand(tool + " data distance " + dir + "/a", &out), 2);
  EXPECT_THAT(out, HasSubstr("needs --stats"));
  EXPECT_EQ(testing::RunCommand(tool + " data distance " + dir + "/a --split nosuch --stats " + dir + "/stats.safetensors", &out), 1);
  EXPECT_THAT(out, HasSubstr("no 'nosuch' samples"));

  EXPECT_EQ(testing::RunCommand(tool + " data inspect " + dir + "/a --index 99", &out), 1);
  EXPECT_THAT(out, HasSubstr("out of range"));
  EXPECT_EQ(testing::RunCommand(tool + " data synth", &out), 2);
  EXPECT_THAT(out, HasSubstr("needs --out"));
  EXPECT_EQ(testing::RunCommand(tool + " data frobnicate", &out), 2);
  EXPECT_EQ(testing::RunCommand(tool + " data inspect " + dir + "/missing", &out), 1);
  EXPECT_THAT(out, HasSubstr("no manifest.json"));
}

}  // namespace
}  // namespace motionedit::data

namespace motionedit::data {
namespace {

// The source distance: small for a source like the statistics' data, large
// and in the right group for one far from it.
TEST(SourceDistanceTest, NearForTheTrainingDataFarAndAttributedOtherwise) {
  SynthOptions opt;
  opt.pairs = 40;
  opt.compute_softdtw = false;
  opt.num_threads = 1;
  auto ts = GenerateTriplets(opt);
  ASSERT_TRUE(ts.ok());
  const std::string dir = testing::MakeTempDir("distance") + "/ds";
  ASSERT_TRUE(WriteDataset(dir, *ts, DatasetMeta{}).ok());
  auto ds = Dataset::Load(dir);
  ASSERT_TRUE(ds.ok());
  auto stats = ComputeFeatureStats(*ds, "");
  ASSERT_TRUE(stats.ok());
  const SourceDistance near = ComputeSourceDistance(*stats, (*ts)[3].source);
  EXPECT_LT(near.overall, 2.0);
  EXPECT_LT(near.group[near.worst()], kSourceDistanceWarn);
  // The left arm turned inside out: the left arm's group, far out.
  motion::Motion m = *motion::DecodeFeatures((*ts)[3].source);
  for (int f = 0; f < m.num_frames; ++f) m.SetRotation(f, 16, {0, 2.8, 0}), m.SetRotation(f, 18, {2.5, 0, 0});
  auto bent = motion::EncodeFeatures(m, motion::Skeleton::Default());
  ASSERT_TRUE(bent.ok());
  const SourceDistance far = ComputeSourceDistance(*stats, *bent);
  EXPECT_EQ(std::string(JointGroupNames()[far.worst()]), "left_arm");
  EXPECT_GT(far.group[far.worst()], kSourceDistanceWarn);
  EXPECT_NEAR(far.group[4], near.group[4], 1e-6);  // the left leg untouched
  EXPECT_GT(far.overall, near.overall);
}

}  // namespace
}  // namespace motionedit::data
