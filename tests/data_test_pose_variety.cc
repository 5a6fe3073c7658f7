// Tests of the generator's pose and gait variety (SynthOptions::pose_variety,
// gait_variety): at 0 they change nothing; at 1 they move the joint axes that
// the original generator never moved and vary how walks are carried, keep the
// bodies plausible, and leave the labels to the edit.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/data/actions.h"
#include "model/data/body_pose.h"
#include "model/data/dataset.h"
#include "model/data/edits.h"
#include "model/data/synth.h"
#include "model/motion/features.h"
#include "model/motion/kinematics.h"
#include "tests/test_util.h"

namespace motionedit::data {
namespace {

using ::testing::HasSubstr;
using motion::JointIndex;
using motion::Skeleton;

motion::Motion Make(Action action, uint64_t seed, double variety) {
  Rng rng(seed);
  const ActionParams p = RandomParams(action, rng);
  Style style = Style::Random(rng);
  style.AddPoseVariety(variety, rng);
  auto m = Synthesize(p, style, Skeleton::Default(), 30);
  EXPECT_TRUE(m.ok()) << m.status();
  return *m;
}

TEST(PoseVarietyTest, ZeroChangesNothingAndDrawsNothing) {
  Rng a(3), b(3);
  const Style plain = Style::Random(a);
  Style zero = Style::Random(b);
  zero.AddPoseVariety(0.0, b);
  zero.AddGaitVariety(0.0, b);
  EXPECT_EQ(a.Uniform(), b.Uniform()) << "no random draws at variety 0";
  const ActionParams p = RandomParams(Action::kSquat, a);
  auto m1 = Synthesize(p, plain, Skeleton::Default(), 30);
  auto m2 = Synthesize(p, zero, Skeleton::Default(), 30);
  ASSERT_TRUE(m1.ok() && m2.ok());
  EXPECT_EQ(m1->poses, m2->poses);
  EXPECT_EQ(m1->trans, m2->trans);

  SynthOptions opt;
  opt.compute_softdtw = false;
  auto before = GenerateTriplet(opt, 5);
  opt.pose_variety = 1.0;
  auto varied = GenerateTriplet(opt, 5);
  ASSERT_TRUE(before.ok() && varied.ok());
  EXPECT_NE(before->source.data, varied->source.data);
}

TEST(PoseVarietyTest, SetArmTwistsAboutTheBoneAndSetSpineSharesTheBend) {
  const Skeleton& sk = Skeleton::Default();
  auto elbow_and_wrist = [&sk](const BodyPose& pose) {
    std::vector<double> pose66(66, 0.0);
    for (int j = 1; j < motion::kNumJoints; ++j) {
      const motion::Vec3 aa = motion::MatrixToAxisAngle(pose.local[j]);
      pose66[3 * j] = aa.x, pose66[3 * j + 1] = aa.y, pose66[3 * j + 2] = aa.z;
    }
    const motion::FramePose fp = motion::ForwardKinematicsFrame(sk, pose66.data(), {0, 0, 0});
    return std::make_pair(fp.position[*JointIndex("left_elbow")], fp.position[*JointIndex("left_wrist")]);
  };
  // A constant twist turns the forearm about the upper arm: the elbow stays
  // (within the centimetre by which the default elbow sits off the bone's axis).
  BodyPose plain, twisted;
  plain.SetArm(Side::kLeft, 0.3, 0.4, 0.8);
  twisted.arm_twist = {0.5, 0.0};
  twisted.SetArm(Side::kLeft, 0.3, 0.4, 0.8);
  const auto [e0, w0] = elbow_and_wrist(plain);
  const auto [e1, w1] = elbow_and_wrist(twisted);
  EXPECT_LT((e1 - e0).Norm(), 0.01);
  EXPECT_GT((w1 - w0).Norm(), 0.05);
  // A swing done half as a twist swings the bone forward by half as much.
  BodyPose mixed, half;
  mixed.swing_twist_mix = 0.5;
  mixed.SetArm(Side::kLeft, 0.3, 0.4, 0.8);
  half.SetArm(Side::kLeft, 0.3, 0.2, 0.8);
  EXPECT_LT((elbow_and_wrist(mixed).first - elbow_and_wrist(half).first).Norm(), 0.01);
  // The rotation channel the original generator kept at 0 now moves.
  const motion::Mat3 r = mixed.local[*JointIndex("left_shoulder")];
  EXPECT_GT(std::fabs(r.m[0][2]), 0.05);
  EXPECT_LT(std::fabs(plain.local[*JointIndex("left_shoulder")].m[0][2]), 1e-12);

  BodyPose even, one;
  even.SetSpine(0.6);
  one.spine_share = {3.0, 0.0, 0.0};
  one.SetSpine(0.6);
  EXPECT_NEAR(motion::MatrixToAxisAngle(even.local[*JointIndex("spine2")]).Norm(), 0.2, 1e-9);
  EXPECT_NEAR(motion::MatrixToAxisAngle(one.local[*JointIndex("spine1")]).Norm(), 0.6, 1e-9);
  EXPECT_NEAR(motion::MatrixToAxisAngle(one.local[*JointIndex("spine2")]).Norm(), 0.0, 1e-9);
}

TEST(PoseVarietyTest, DrawsSpreadEveryCarriage) {
  double min_share = 3, max_share = 0, min_mix = 1, max_mix = -1, min_pitch = 1, max_twist = 0;
  for (uint64_t seed = 0; seed < 60; ++seed) {
    Rng rng(seed);
    Style s = Style::Random(rng);
    s.AddPoseVariety(1.0, rng);
    EXPECT_NEAR(s.spine_share[0] + s.spine_share[1] + s.spine_share[2], 3.0, 1e-9);
    for (double w : s.spine_share) min_share = std::min(min_share, w), max_share = std::max(max_share, w);
    min_mix = std::min(min_mix, s.swing_twist_mix), max_mix = std::max(max_mix, s.swing_twist_mix);
    min_pitch = std::min(min_pitch, s.squat_pitch_share);
    for (double t : s.arm_twist) max_twist = std::max(max_twist, std::fabs(t));
  }
  EXPECT_LT(min_share, 0.3);
  EXPECT_GT(max_share, 2.0) << "some bodies bend mostly at one spine joint";
  EXPECT_LT(min_mix, 0.0);
  EXPECT_GT(max_mix, 0.5);
  EXPECT_LT(min_pitch, 0.2) << "some squats lean with the spine, not the pelvis";
  EXPECT_GT(max_twist, 0.4);
}

// The spread of one feature channel over the frames of 40 generated motions.
double ChannelStd(double variety, int channel) {
  double sum = 0, sq = 0;
  int64_t n = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    const motion::Motion m = Make(seed % 2 ? Action::kWalk : Action::kSquat, seed, variety);
    auto f = motion::EncodeFeatures(m, Skeleton::Default());
    EXPECT_TRUE(f.ok());
    for (int t = 0; t < f->num_frames; ++t) {
      const double x = f->Frame(t)[channel];
      sum += x, sq += x * x, ++n;
    }
  }
  const double mean = sum / n;
  return std::sqrt(std::max(0.0, sq / n - mean * mean));
}

TEST(PoseVarietyTest, MovesTheShoulderAxisTheGeneratorLeftStill) {
  // 6D component 2 of the shoulder is R[0][2]: only the wobble moved it.
  const int channel = motion::RotationChannel(*JointIndex("left_shoulder"), 2);
  const double without = ChannelStd(0.0, channel), with = ChannelStd(1.0, channel);
  EXPECT_LT(without, 0.03);
  EXPECT_GT(with, 0.15);
}

TEST(PoseVarietyTest, GaitVarietyScalesTheKneeAndSurgesThePelvis) {
  Rng rng(4);
  ActionParams p = RandomParams(Action::kWalk, rng);
  p.heading = 0;
  const Style plain = Style::Random(rng);
  const int knee = *JointIndex("left_knee");
  // Per frame: the left knee's bend and the pelvis's ground speed.
  auto walk = [&](const Style& s, double* max_knee, double* min_speed, double* max_speed, double* path) {
    auto m = Synthesize(p, s, Skeleton::Default(), 30);
    ASSERT_TRUE(m.ok());
    *max_knee = 0, *min_speed = 1e9, *max_speed = 0, *path = 0;
    for (int f = 0; f < m->num_frames; ++f) {
      *max_knee = std::max(*max_knee, m->Rotation(f, knee).Norm());
      if (f == 0) continue;
      const double d = std::hypot(m->Translation(f).x - m->Translation(f - 1).x,
                                  m->Translation(f).y - m->Translation(f - 1).y);
      *min_speed = std::min(*min_speed, d * 30), *max_speed = std::max(*max_speed, d * 30), *path += d;
    }
  };
  double k0, lo0, hi0, path0;
  walk(plain, &k0, &lo0, &hi0, &path0);
  EXPECT_LT(hi0 / lo0, 1.01) << "the original walk glides at one speed";
  Style stiff = plain;
  stiff.knee_swing = 0.5;
  stiff.step_surge = 0.5;
  double k1, lo1, hi1, path1;
  walk(stiff, &k1, &lo1, &hi1, &path1);
  EXPECT_LT(k1, 0.7 * k0);
  EXPECT_GT(hi1 / lo1, 2.0) << "the pelvis surges over each stance foot";
  EXPECT_NEAR(path1, path0, 0.05 * path0) << "the same ground in the same time";
  double lo_share = 1, hi_share = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    Rng r(seed);
    Style s = Style::Random(r);
    s.AddGaitVariety(1.0, r);
    lo_share = std::min(lo_share, s.knee_swing), hi_share = std::max(hi_share, s.step_surge);
  }
  EXPECT_LT(lo_share, 0.6) << "some walkers barely bend the swing knee";
  EXPECT_GT(hi_share, 0.5);
}

TEST(PoseVarietyTest, EveryActionStaysPlausible) {
  for (Action a : AllActions()) {
    for (uint64_t seed = 0; seed < 3; ++seed) {
      const motion::Motion m = Make(a, seed * 31 + static_cast<int>(a), 1.0);
      ASSERT_TRUE(motion::ValidateMotion(m).ok());
      auto xyz = motion::ForwardKinematics(Skeleton::Default(), m);
      ASSERT_TRUE(xyz.ok());
      const int head = *JointIndex("head");
      double lowest = 1e9;
      for (int f = 0; f < m.num_frames; ++f) {
        const double* p = &(*xyz)[static_cast<size_t>(f) * 66];
        for (int k = 0; k < 22; ++k) lowest = std::min(lowest, p[3 * k + 2]);
        EXPECT_GT(p[3 * head + 2], p[2] + 0.15) << ActionName(a) << " frame " << f << ": upright";
      }
      EXPECT_NEAR(lowest, 0.02, 0.03) << ActionName(a) << ": feet on the floor";
    }
  }
}

TEST(PoseVarietyTest, LabelsFollowTheEditAndTheManifestKeepsTheVariety) {
  SynthOptions opt;
  opt.compute_softdtw = false;
  opt.pose_variety = 1.0;
  opt.gait_variety = 1.0;
  const int family = *EditFamilyIndex("raise_arm");
  const int families = static_cast<int>(AllEditFamilies().size());
  for (int k = 0; k < 3; ++k) {
    auto t = GenerateTriplet(opt, family + k * families);
    ASSERT_TRUE(t.ok());
    ASSERT_EQ(t->info.family, "raise_arm");
    const bool left = t->info.instruction.find("left") != std::string::npos;
    EXPECT_EQ(t->changed_joints[*JointIndex(left ? "left_shoulder" : "right_shoulder")], 1) << t->info.instruction;
    EXPECT_EQ(t->changed_joints[*JointIndex("left_knee")], 0) << t->info.instruction;
    EXPECT_EQ(t->changed_joints[*JointIndex("right_knee")], 0) << t->info.instruction;
  }
  opt.pairs = 4;
  auto all = GenerateTriplets(opt);
  ASSERT_TRUE(all.ok());
  const std::string dir = testing::MakeTempDir("variety") + "/ds";
  DatasetMeta meta;
  meta.pose_variety = 0.5;
  meta.gait_variety = 0.25;
  meta.variety_share = 0.75;
  ASSERT_TRUE(WriteDataset(dir, *all, meta).ok());
  auto ds = Dataset::Load(dir);
  ASSERT_TRUE(ds.ok()) << ds.status();
  EXPECT_EQ(ds->meta().pose_variety, 0.5);
  EXPECT_EQ(ds->meta().gait_variety, 0.25);
  EXPECT_EQ(ds->meta().variety_share, 0.75);
}

TEST(PoseVarietyTest, VariedTripletsKeepThePlainSplitAndShareLeavesTheRestPlain) {
  SynthOptions plain, all, half;
  plain.compute_softdtw = all.compute_softdtw = half.compute_softdtw = false;
  all.pose_variety = all.gait_variety = half.pose_variety = half.gait_variety = 1.0;
  half.variety_share = 0.5;
  const int n = 60;
  int varied = 0;
  for (int i = 0; i < n; ++i) {
    auto p = GenerateTriplet(plain, i), a = GenerateTriplet(all, i), h = GenerateTriplet(half, i);
    ASSERT_TRUE(p.ok() && a.ok() && h.ok());
    // Each triplet is either the plain generator's or the fully varied one's.
    const bool is_plain = h->source.data == p->source.data;
    const bool is_varied = h->source.data == a->source.data;
    ASSERT_NE(is_plain, is_varied) << "sample " << i;
    EXPECT_EQ(h->target.data, is_plain ? p->target.data : a->target.data) << "sample " << i;
    // A varied triplet is the plain sample carried differently: the same edit,
    // instruction and split, so no edit of the plain test split is trained on.
    EXPECT_EQ(a->info.split, p->info.split) << "sample " << i;
    EXPECT_EQ(a->info.instruction, p->info.instruction) << "sample " << i;
    EXPECT_EQ(h->info.split, p->info.split) << "sample " << i;
    varied += is_varied;
  }
  EXPECT_GT(varied, n / 4);
  EXPECT_LT(varied, 3 * n / 4);
  half.variety_share = 0.0;
  for (int i = 0; i < 5; ++i) EXPECT_EQ(GenerateTriplet(half, i)->source.data, GenerateTriplet(plain, i)->source.data);
}

TEST(PoseVarietyTest, OutOfRangeIsAnErrorNamingTheFlag) {
  SynthOptions opt;
  opt.pairs = 2;
  for (double bad : {1.5, -0.1, std::numeric_limits<double>::quiet_NaN()}) {
    opt.pose_variety = bad;
    auto r = GenerateTriplets(opt);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(r.status().message()), HasSubstr("--pose_variety"));
  }
  opt.pose_variety = 0;
  opt.gait_variety = 1.5;
  EXPECT_THAT(std::string(GenerateTriplets(opt).status().message()), HasSubstr("--gait_variety"));
  opt.gait_variety = 0;
  opt.variety_share = 1.01;
  EXPECT_THAT(std::string(GenerateTriplets(opt).status().message()), HasSubstr("--variety_share"));
  const std::string tool = testing::BinaryPath("motionedit-train");
  const std::string dir = testing::MakeTempDir("variety-tool");
  std::string out;
  EXPECT_EQ(testing::RunCommand(tool + " data synth --out " + dir + "/x --pairs 2 --pose_variety 2 --progress=false",
                                &out),
            2);  // a usage error
  EXPECT_THAT(out, HasSubstr("must be between 0 and 1, got 2"));
  ASSERT_EQ(testing::RunCommand(tool + " data synth --out " + dir + "/y --pairs 4 --pose_variety 1 --progress=false",
                                &out),
            0)
      << out;
  std::ifstream in(dir + "/y/manifest.json");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_THAT(ss.str(), HasSubstr("\"pose_variety\": 1.0"));
  EXPECT_THAT(ss.str(), HasSubstr("\"variety_share\": 1.0"));
}

}  // namespace
}  // namespace motionedit::data
