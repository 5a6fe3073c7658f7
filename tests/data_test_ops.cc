// Edit operators (model/data/ops): each family as an operation on any motion.
// Sources here come from the procedural actions only because they are at
// hand; the operators never see their parameters.
#include <algorithm>
#include <cmath>
#include <set>

#include "gtest/gtest.h"
#include "model/data/actions.h"
#include "model/data/edits.h"
#include "model/data/ground_truth.h"
#include "model/data/ops/edit_operator.h"
#include "model/data/ops/foot_lock.h"
#include "model/data/ops/posed.h"
#include "model/motion/features.h"

namespace motionedit::data {
namespace {

using motion::Motion;
using motion::Skeleton;
using ops::OperatorInput;
using ops::PosedMotion;

Motion Generate(Action action, uint64_t seed, void (*tweak)(ActionParams&) = nullptr) {
  Rng rng(seed);
  ActionParams p = RandomParams(action, rng);
  if (tweak) tweak(p);
  const Style style = Style::Random(rng);
  auto m = Synthesize(p, style, Skeleton::Default(), 30);
  EXPECT_TRUE(m.ok()) << m.status();
  return *m;
}

absl::StatusOr<ops::OperatorResult> Apply(const std::string& family, const Motion& clip, uint64_t seed,
                                          int frames = 0, bool lower_to_hang = false) {
  OperatorInput in;
  in.clip = &clip;
  in.frames = frames;
  in.lower_to_hang = lower_to_hang;
  Rng rng(seed);
  return ops::ApplyOperator(family, in, rng);
}

double Q75(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(0.75 * (v.size() - 1))];
}

std::vector<double> WristHeights(const Motion& m, int wrist) {
  const PosedMotion p(m, Skeleton::Default());
  std::vector<double> h;
  for (int f = 0; f < p.num_frames(); ++f) h.push_back(p.P(f, wrist).z - p.P(f, 0).z);
  return h;
}

double PathLength(const Motion& m) {
  double len = 0;
  for (int f = 1; f < m.num_frames; ++f)
    len += std::hypot(m.trans[f * 3] - m.trans[f * 3 - 3], m.trans[f * 3 + 1] - m.trans[f * 3 - 2]);
  return len;
}

double HeadingChangeDeg(const Motion& m) {
  double total = 0, prev = motion::HeadingOf(motion::AxisAngleToMatrix(m.Rotation(0, 0)));
  for (int f = 1; f < m.num_frames; ++f) {
    const double h = motion::HeadingOf(motion::AxisAngleToMatrix(m.Rotation(f, 0)));
    total += std::remainder(h - prev, 2 * M_PI);
    prev = h;
  }
  return total * 180 / M_PI;
}

double MinPelvis(const Motion& m) {
  double lo = 1e9;
  for (int f = 0; f < m.num_frames; ++f) lo = std::min(lo, m.trans[f * 3 + 2]);
  return lo;
}

TEST(EditOperatorTest, EveryFamilyHasAnOperator) {
  std::set<std::string> families, ops_names(ops::OperatorFamilies().begin(), ops::OperatorFamilies().end());
  for (const EditFamily& f : AllEditFamilies()) families.insert(f.name);
  EXPECT_EQ(families, ops_names);
}

// Every family applies to some motion, and its result labels as an edit.
TEST(EditOperatorTest, EveryFamilyAppliesAndLabels) {
  for (const EditFamily& family : AllEditFamilies()) {
    int made = 0;
    for (Action a : family.actions) {
      for (uint64_t seed = 1; seed <= 4 && made == 0; ++seed) {
        const Motion clip = Generate(a, seed * 31 + static_cast<uint64_t>(a));
        auto r = Apply(family.name, clip, seed);
        if (!r.ok()) {
          EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition) << family.name << ": " << r.status();
          EXPECT_NE(r.status().message().find(family.name), std::string::npos) << r.status();
          continue;
        }
        auto s = motion::EncodeFeatures(r->source, Skeleton::Default());
        auto t = motion::EncodeFeatures(r->target, Skeleton::Default());
        ASSERT_TRUE(s.ok() && t.ok());
        auto labels = LabelEdit(*s, *t, family.timing);
        ASSERT_TRUE(labels.ok()) << labels.status();
        int changed = 0;
        for (uint8_t c : labels->changed_joints) changed += c;
        EXPECT_GT(changed, 0) << family.name << " on " << ActionName(a) << " changed no joint";
        ++made;
      }
    }
    EXPECT_GT(made, 0) << family.name << " applied to none of its actions";
  }
}

TEST(EditOperatorTest, RaiseArmLiftsThatWristAndLeavesTheOther) {
  const Motion stand = Generate(Action::kStand, 3);
  int checked = 0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    auto r = Apply("raise_arm", stand, seed);
    ASSERT_TRUE(r.ok()) << r.status();
    const int wrist = r->side == 0 ? 20 : 21, other = r->side == 0 ? 21 : 20;
    EXPECT_GE(Q75(WristHeights(r->target, wrist)) - Q75(WristHeights(r->source, wrist)), 0.2) << "seed " << seed;
    const auto a = WristHeights(r->source, other), b = WristHeights(r->target, other);
    for (size_t f = 0; f < a.size(); ++f) ASSERT_NEAR(a[f], b[f], 1e-6);
    auto lower = Apply("lower_arm", stand, seed);
    ASSERT_TRUE(lower.ok()) << lower.status();
    const int lw = lower->side == 0 ? 20 : 21;
    EXPECT_LE(Q75(WristHeights(lower->target, lw)) - Q75(WristHeights(lower->source, lw)), -0.15);
    ++checked;
  }
  EXPECT_EQ(checked, 6);
}

// Lowering brings an arm towards a hang: a hand held at chest height by a
// bent elbow, upper arm hanging, is lowered in place (the clip itself is the
// source, not a raised copy) and its elbow straightens, with lower_to_hang.
// Without it such an arm is only ever raised first and the raise undone.
TEST(EditOperatorTest, LowerArmStraightensABentArmWhoseUpperArmHangs) {
  const Motion stand = Generate(Action::kStand, 3);
  Motion bent = stand;
  for (int f = 0; f < bent.num_frames; ++f) {
    bent.SetRotation(f, 18, {0, -2.0, 0});  // left elbow: forearm forward and up
    bent.SetRotation(f, 19, {0, 2.0, 0});   // right elbow
  }
  for (int wrist : {20, 21})
    ASSERT_GE(Q75(WristHeights(bent, wrist)) - Q75(WristHeights(stand, wrist)), 0.25) << "the test's pose";
  int lowered = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    auto r = Apply("lower_arm", bent, seed, 0, /*lower_to_hang=*/true);
    if (!r.ok()) {  // a draw whose lowering would move the wrist under 0.15 m
      EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition) << r.status();
      continue;
    }
    if (r->source.poses != bent.poses) {  // a draw too brief to move the wrist in place: a raise undone
      EXPECT_EQ(r->target.poses, bent.poses) << "seed " << seed;
      continue;
    }
    const int wrist = r->side == 0 ? 20 : 21, elbow = r->side == 0 ? 18 : 19;
    EXPECT_LE(Q75(WristHeights(r->target, wrist)) - Q75(WristHeights(r->source, wrist)), -0.15) << "seed " << seed;
    double before = 0, after = 0;
    for (int f = 0; f < bent.num_frames; ++f) {
      before += r->source.Rotation(f, elbow).Norm();
      after += r->target.Rotation(f, elbow).Norm();
    }
    EXPECT_LT(after, 0.7 * before) << "seed " << seed << ": the elbow straightens";
    ++lowered;
  }
  EXPECT_GE(lowered, 6) << "of 10 draws lowered in place";
  // A straight hanging arm has nothing to lower: its lowering is a raise undone.
  auto hang = Apply("lower_arm", stand, 1, 0, true);
  ASSERT_TRUE(hang.ok()) << hang.status();
  EXPECT_NE(hang->source.poses, stand.poses);
  EXPECT_EQ(hang->target.poses, stand.poses);
  // Without the option (datasets made before it), the bent arm is raised
  // first every time.
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    auto r = Apply("lower_arm", bent, seed);
    if (!r.ok()) continue;
    EXPECT_NE(r->source.poses, bent.poses) << "seed " << seed;
    EXPECT_EQ(r->target.poses, bent.poses) << "seed " << seed;
  }
}

// Side pairs: one source, each arm's edit, the other arm untouched.
TEST(EditOperatorTest, SidePairsEditEachArmFromOneSource) {
  const Motion stand = Generate(Action::kStand, 3);
  for (const std::string family : {"raise_arm", "lower_arm"}) {
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      OperatorInput in;
      in.clip = &stand;
      Rng rng(seed);
      auto pair = ops::ApplySidePair(family, in, rng);
      ASSERT_TRUE(pair.ok()) << family << " seed " << seed << ": " << pair.status();
      const auto& [left, right] = *pair;
      EXPECT_EQ(left.side, 0);
      EXPECT_EQ(right.side, 1);
      EXPECT_EQ(left.source.poses, right.source.poses) << family << ": the two sides share one source";
      EXPECT_EQ(left.source.trans, right.source.trans);
      for (const ops::OperatorResult* r : {&left, &right}) {
        const int wrist = r->side == 0 ? 20 : 21, other = r->side == 0 ? 21 : 20;
        const double rise = Q75(WristHeights(r->target, wrist)) - Q75(WristHeights(r->source, wrist));
        if (family == "raise_arm") {
          EXPECT_GE(rise, 0.15) << family << " side " << r->side << " seed " << seed;
        } else {
          EXPECT_LE(rise, -0.15) << family << " side " << r->side << " seed " << seed;
        }
        const auto a = WristHeights(r->source, other), b = WristHeights(r->target, other);
        for (size_t f = 0; f < a.size(); ++f) ASSERT_NEAR(a[f], b[f], 1e-6) << family << " moved the other arm";
      }
      if (family == "lower_arm") {
        // The standing clip's arms hang: the source has both raised.
        for (int wrist : {20, 21})
          EXPECT_GE(Q75(WristHeights(left.source, wrist)) - Q75(WristHeights(stand, wrist)), 0.15) << wrist;
      }
    }
  }
  OperatorInput in;
  in.clip = &stand;
  Rng rng(1);
  auto turn = ops::ApplySidePair("turn_left", in, rng);
  EXPECT_EQ(turn.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(turn.status().message().find("turn_left"), std::string::npos) << turn.status();
  in.start = stand.num_frames - 4;
  auto bad = ops::ApplySidePair("raise_arm", in, rng);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("window"), std::string::npos) << bad.status();
}

TEST(EditOperatorTest, ContrastFamiliesArePairedBothWays) {
  int with_opposite = 0;
  for (const EditFamily& f : AllEditFamilies()) {
    const std::string other = ops::ContrastFamily(f.name);
    if (other.empty()) continue;
    ++with_opposite;
    EXPECT_TRUE(EditFamilyIndex(other).ok()) << other;
    EXPECT_EQ(ops::ContrastFamily(other), f.name);
  }
  EXPECT_EQ(with_opposite, 12);
  EXPECT_EQ(ops::ContrastFamily("raise_arm"), "") << "arms have side pairs instead";
  EXPECT_EQ(ops::ContrastFamily("moonwalk"), "");
}

TEST(EditOperatorTest, TempoChangesDurationOrDistance) {
  const Motion walk = Generate(Action::kWalk, 5, [](ActionParams& p) { p.cycles = 10; });
  const int window = std::min(120, walk.num_frames / 2);
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    for (bool faster : {true, false}) {
      auto r = Apply(faster ? "faster" : "slower", walk, seed, window);
      ASSERT_TRUE(r.ok()) << r.status();
      const double duration = static_cast<double>(r->target.num_frames) / r->source.num_frames;
      const double distance = PathLength(r->target) / PathLength(r->source);
      // Faster: the same path in <= 0.83 of the time, or >= 1.2x the path in the same time.
      const double speedup = distance / duration;
      if (faster) EXPECT_GE(speedup, 1.2) << "duration x" << duration << " distance x" << distance;
      else EXPECT_LE(speedup, 0.83) << "duration x" << duration << " distance x" << distance;
    }
  }
}

// same_length_tempo: every tempo edit keeps the window's frames; a walk
// covers more (less) ground in them, a wave plays more (less) of its clip.
// (A window that reaches the clip's end: data_test_loop.cc.)
TEST(EditOperatorTest, SameLengthTempoKeepsTheFrames) {
  const Motion walk = Generate(Action::kWalk, 5, [](ActionParams& p) { p.cycles = 10; });
  const Motion wave = Generate(Action::kWave, 3);
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    for (bool faster : {true, false}) {
      for (const Motion* clip : {&walk, &wave}) {
        OperatorInput in;
        in.clip = clip;
        in.frames = clip->num_frames / 3;
        in.same_length_tempo = true;
        Rng rng(seed);
        auto r = ops::ApplyOperator(faster ? "faster" : "slower", in, rng);
        ASSERT_TRUE(r.ok()) << r.status();
        EXPECT_EQ(r->target.num_frames, r->source.num_frames);
        if (clip == &walk) {
          const double distance = PathLength(r->target) / PathLength(r->source);
          if (faster) EXPECT_GE(distance, 1.2);
          else EXPECT_LE(distance, 0.83);
        } else {
          EXPECT_NE(r->target.poses, r->source.poses);
        }
      }
    }
  }
}

TEST(EditOperatorTest, TurnsBendThePathWithoutSkating) {
  const Motion walk = Generate(Action::kWalk, 7, [](ActionParams& p) { p.cycles = 6; p.turn = 0; });
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    for (bool left : {true, false}) {
      auto r = Apply(left ? "turn_left" : "turn_right", walk, seed);
      ASSERT_TRUE(r.ok()) << r.status();
      const double turn = HeadingChangeDeg(r->target) - HeadingChangeDeg(r->source);
      if (left) EXPECT_GE(turn, 30);
      else EXPECT_LE(turn, -30);
      EXPECT_NEAR(PathLength(r->target), PathLength(r->source), 0.05 * PathLength(r->source));
      const PosedMotion s(r->source, Skeleton::Default()), t(r->target, Skeleton::Default());
      EXPECT_LE(ops::MaxPlantedSlide(t, ops::FindContacts(s)), 0.035);
    }
  }
}

TEST(EditOperatorTest, StepsScaleTheGroundCoveredWithFeetPlanted) {
  const Motion walk = Generate(Action::kWalk, 9, [](ActionParams& p) { p.cycles = 6; p.turn = 0; });
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    auto big = Apply("bigger_steps", walk, seed), small = Apply("smaller_steps", walk, seed);
    ASSERT_TRUE(big.ok()) << big.status();
    ASSERT_TRUE(small.ok()) << small.status();
    EXPECT_GE(PathLength(big->target) / PathLength(big->source), 1.25);
    EXPECT_LE(PathLength(small->target) / PathLength(small->source), 0.8);
    const PosedMotion s(big->source, Skeleton::Default()), t(big->target, Skeleton::Default());
    EXPECT_LE(ops::MaxPlantedSlide(t, ops::FindContacts(s)), 0.035);
  }
}

TEST(EditOperatorTest, SquatDeeperGoesLowerWithTheFeetWhereTheyWere) {
  const Motion squat = Generate(Action::kSquat, 11, [](ActionParams& p) { p.squat_depth = 1.2; });
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    auto r = Apply("squat_deeper", squat, seed);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_GE(MinPelvis(r->source) - MinPelvis(r->target), 0.05);
    const PosedMotion s(r->source, Skeleton::Default()), t(r->target, Skeleton::Default());
    for (int f = 0; f < s.num_frames(); ++f)
      for (int ankle : {7, 8}) ASSERT_LE((s.P(f, ankle) - t.P(f, ankle)).Norm(), 0.03) << "frame " << f;
    auto shallow = Apply("squat_shallower", squat, seed);
    ASSERT_TRUE(shallow.ok()) << shallow.status();
    EXPECT_LE(MinPelvis(shallow->source) - MinPelvis(shallow->target), -0.05);
  }
  // A walk has no squat to deepen: said, not faked.
  const Motion walk = Generate(Action::kWalk, 2);
  auto r = Apply("squat_deeper", walk, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("no squat"), std::string::npos) << r.status();
}

TEST(EditOperatorTest, JumpHigherRaisesTheFlight) {
  const Motion jump = Generate(Action::kJump, 13);
  auto r = Apply("jump_higher", jump, 1);
  ASSERT_TRUE(r.ok()) << r.status();
  double s = -1e9, t = -1e9;
  for (int f = 0; f < jump.num_frames; ++f) s = std::max(s, r->source.trans[f * 3 + 2]), t = std::max(t, r->target.trans[f * 3 + 2]);
  EXPECT_GE(t - s, 0.05);
}

TEST(EditOperatorTest, OtherSideHandsTheActionOver) {
  const Motion wave = Generate(Action::kWave, 17, [](ActionParams& p) { p.side = Side::kRight; });
  auto r = Apply("other_side", wave, 1);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->side, 0);  // the instruction names the left arm
  EXPECT_GT(Q75(WristHeights(r->target, 20)), Q75(WristHeights(r->source, 20)) + 0.2);
  EXPECT_LT(Q75(WristHeights(r->target, 21)), Q75(WristHeights(r->source, 21)) - 0.2);
}

TEST(EditOperatorTest, DeterministicAndChecksItsInput) {
  const Motion stand = Generate(Action::kStand, 3);
  auto a = Apply("lean_forward", stand, 5), b = Apply("lean_forward", stand, 5);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->target.poses, b->target.poses);
  OperatorInput in;
  in.clip = &stand;
  in.start = stand.num_frames - 4;
  Rng rng(1);
  auto bad = ops::ApplyOperator("lean_forward", in, rng);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("window"), std::string::npos);
  in.start = 0;
  auto unknown = ops::ApplyOperator("moonwalk", in, rng);
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.status().message().find("moonwalk"), std::string::npos);
}

}  // namespace
}  // namespace motionedit::data
