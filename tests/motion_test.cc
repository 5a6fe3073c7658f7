// Tests of the plain motion library: rotations, skeleton, FK, the 207-dim
// feature round trip and resampling.
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/motion/features.h"
#include "model/motion/kinematics.h"
#include "model/motion/resample.h"
#include "model/motion/rotation.h"
#include "model/motion/skeleton.h"
#include "absl/strings/str_format.h"

namespace motionedit::motion {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = 3.14159265358979323846;

Vec3 RandomAxisAngle(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0, max_angle);
  Vec3 axis{n(rng), n(rng), n(rng)};
  return axis * (u(rng) / axis.Norm());
}

TEST(RotationTest, AxisAngleMatrixRoundTrip) {
  std::mt19937 rng(1);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 aa = RandomAxisAngle(rng, kPi * 0.999);
    const Mat3 r = AxisAngleToMatrix(aa);
    const Vec3 back = MatrixToAxisAngle(r);
    EXPECT_LT(AxisAngleToMatrix(back).MaxAbsDiff(r), 1e-12);
    EXPECT_NEAR((back - aa).Norm(), 0, 1e-9) << i;
  }
}

TEST(RotationTest, RobustNearZeroAndPi) {
  for (double angle : {0.0, 1e-12, 1e-7, 1e-5, kPi - 1e-9, kPi}) {
    const Vec3 aa = Vec3{0.3, -0.5, 0.81} * (angle / Vec3{0.3, -0.5, 0.81}.Norm());
    const Mat3 r = AxisAngleToMatrix(aa);
    // Orthonormal
    EXPECT_LT((r * r.Transpose()).MaxAbsDiff(Mat3::Identity()), 1e-12) << angle;
    const Vec3 back = MatrixToAxisAngle(r);
    EXPECT_TRUE(std::isfinite(back.x) && std::isfinite(back.y) && std::isfinite(back.z));
    EXPECT_LT(AxisAngleToMatrix(back).MaxAbsDiff(r), 1e-9) << angle;
    EXPECT_NEAR(back.Norm(), angle, 1e-7) << angle;
  }
}

TEST(RotationTest, SixDRoundTripAndOrthonormalises) {
  std::mt19937 rng(2);
  for (int i = 0; i < 500; ++i) {
    const Mat3 r = AxisAngleToMatrix(RandomAxisAngle(rng, kPi));
    auto six = MatrixTo6D(r);
    auto back = SixDToMatrix(six.data());
    ASSERT_TRUE(back.ok());
    EXPECT_LT(back->MaxAbsDiff(r), 1e-12);
    // Perturbed 6D still gives a proper rotation close to r.
    for (auto& v : six) v *= 1.3;
    six[4] += 0.01;
    back = SixDToMatrix(six.data());
    ASSERT_TRUE(back.ok());
    EXPECT_LT((*back * back->Transpose()).MaxAbsDiff(Mat3::Identity()), 1e-12);
    EXPECT_LT(RotationAngleBetween(*back, r), 0.02);
  }
}

TEST(RotationTest, SixDErrors) {
  const double zero[6] = {0, 0, 0, 0, 1, 0};
  EXPECT_THAT(std::string(SixDToMatrix(zero).status().message()), HasSubstr("zero first row"));
  const double parallel[6] = {1, 0, 0, 2, 0, 0};
  EXPECT_THAT(std::string(SixDToMatrix(parallel).status().message()), HasSubstr("parallel"));
  const double nan[6] = {1, 0, NAN, 0, 1, 0};
  EXPECT_THAT(std::string(SixDToMatrix(nan).status().message()), HasSubstr("non-finite"));
}

TEST(RotationTest, QuaternionsAndSlerp) {
  std::mt19937 rng(3);
  for (int i = 0; i < 500; ++i) {
    const Vec3 a = RandomAxisAngle(rng, kPi), b = RandomAxisAngle(rng, kPi);
    const Quat qa = AxisAngleToQuat(a), qb = AxisAngleToQuat(b);
    EXPECT_TRUE(ValidateUnitQuat(qa).ok());
    EXPECT_LT(QuatToMatrix(qa).MaxAbsDiff(AxisAngleToMatrix(a)), 1e-12);
    EXPECT_LT(QuatToMatrix(MatrixToQuat(AxisAngleToMatrix(a))).MaxAbsDiff(AxisAngleToMatrix(a)), 1e-12);
    // Product of quaternions == product of matrices.
    EXPECT_LT(QuatToMatrix(QuatMul(qa, qb)).MaxAbsDiff(AxisAngleToMatrix(a) * AxisAngleToMatrix(b)), 1e-12);
    // Slerp endpoints, and the midpoint is equidistant along the geodesic.
    const Mat3 ra = AxisAngleToMatrix(a), rb = AxisAngleToMatrix(b);
    EXPECT_LT(QuatToMatrix(Slerp(qa, qb, 0)).MaxAbsDiff(ra), 1e-9);
    EXPECT_LT(QuatToMatrix(Slerp(qa, qb, 1)).MaxAbsDiff(rb), 1e-9);
    const Mat3 mid = QuatToMatrix(Slerp(qa, qb, 0.5));
    const double total = RotationAngleBetween(ra, rb);
    EXPECT_NEAR(RotationAngleBetween(ra, mid), total / 2, 1e-7);
    EXPECT_NEAR(RotationAngleBetween(mid, rb), total / 2, 1e-7);
  }
}

TEST(RotationTest, SlerpTakesTheShorterArc) {
  const Quat a = AxisAngleToQuat({0, 0, 0.1});
  Quat b = AxisAngleToQuat({0, 0, 0.3});
  b = {-b.w, -b.x, -b.y, -b.z};  // same rotation, other hemisphere
  const Vec3 mid = QuatToAxisAngle(Slerp(a, b, 0.5));
  EXPECT_NEAR(mid.z, 0.2, 1e-9);
}

TEST(RotationTest, NonUnitQuaternionIsAnError) {
  EXPECT_THAT(std::string(ValidateUnitQuat({2, 0, 0, 0}).message()), HasSubstr("not unit"));
  EXPECT_THAT(std::string(ValidateUnitQuat({NAN, 0, 0, 0}).message()), HasSubstr("non-finite"));
  EXPECT_TRUE(ValidateUnitQuat({0, 1, 0, 0}).ok());
}

TEST(SkeletonTest, DefaultMatchesTheDataFileAndHumanProportions) {
  std::ifstream in(std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/skeleton/default.json");
  std::stringstream ss;
  ss << in.rdbuf();
  auto file = Skeleton::FromJson(ss.str());
  ASSERT_TRUE(file.ok()) << file.status();
  const Skeleton& def = Skeleton::Default();
  for (int j = 0; j < kNumJoints; ++j) EXPECT_NEAR((file->offset(j) - def.offset(j)).Norm(), 0, 0);
  // T-pose: left side is +x, legs go down (-y), arms along +-x.
  EXPECT_GT(def.offset(*JointIndex("left_hip")).x, 0);
  EXPECT_LT(def.offset(*JointIndex("left_knee")).y, -0.3);
  EXPECT_GT(def.offset(*JointIndex("left_elbow")).x, 0.2);
  EXPECT_LT(def.offset(*JointIndex("right_elbow")).x, -0.2);
  // Standing pelvis height of an adult.
  EXPECT_GT(def.StandingPelvisHeight(), 0.85);
  EXPECT_LT(def.StandingPelvisHeight(), 1.1);
}

TEST(SkeletonTest, JsonRoundTripAndErrors) {
  auto back = Skeleton::FromJson(Skeleton::Default().ToJson());
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_NEAR((back->offset(5) - Skeleton::Default().offset(5)).Norm(), 0, 1e-12);

  EXPECT_THAT(std::string(JointIndex("left_thumb").status().message()), HasSubstr("left_thumb"));
  auto bad = Skeleton::FromJson(R"({"joints":[{"name":"tail","offset":[0,0,0]}]})");
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr("unknown joint name 'tail'"));
  bad = Skeleton::FromJson(R"({"joints":[{"name":"pelvis","offset":[0,0,0]}]})");
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr("missing joint 'left_hip'"));
  bad = Skeleton::FromJson(R"({"joints":[{"name":"left_knee","parent":"pelvis","offset":[0,0,0]}]})");
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr("SMPL topology needs 'left_hip'"));
  bad = Skeleton::FromJson("{not json");
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr("not valid JSON"));
  EXPECT_THAT(std::string(Skeleton::Load("/nonexistent/skel.json").status().message()),
              HasSubstr("/nonexistent/skel.json"));
  // Units are honoured: the same skeleton written in centimetres.
  std::string cm = R"({"units":"cm","joints":[)";
  for (int j = 0; j < kNumJoints; ++j) {
    const Vec3 o = Skeleton::Default().offset(j) * 100.0;
    cm += absl::StrFormat(R"(%s{"name":"%s","offset":[%.9f,%.9f,%.9f]})", j ? "," : "",
                          kJointNames[j], o.x, o.y, o.z);
  }
  cm += "]}";
  auto in_cm = Skeleton::FromJson(cm);
  ASSERT_TRUE(in_cm.ok()) << in_cm.status();
  EXPECT_NEAR((in_cm->offset(18) - Skeleton::Default().offset(18)).Norm(), 0, 1e-9);
}

// A random but plausible motion: smooth rotations with every joint moving,
// a wandering, turning root.
Motion RandomMotion(int frames, uint32_t seed, double fps = 30.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Motion m = Motion::Zeros(frames, fps);
  std::array<Vec3, kNumJoints> phase, amp;
  for (int j = 0; j < kNumJoints; ++j) {
    phase[j] = {u(rng) * 3, u(rng) * 3, u(rng) * 3};
    amp[j] = {u(rng), u(rng), u(rng)};
  }
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    for (int j = 1; j < kNumJoints; ++j)
      m.SetRotation(f, j, {amp[j].x * std::sin(2 * t + phase[j].x),
                           amp[j].y * std::sin(3 * t + phase[j].y),
                           amp[j].z * std::sin(1.5 * t + phase[j].z)});
    // Upright body turning steadily, with some tilt.
    const Mat3 root = RotZ(0.7 + 1.3 * t) * RotX(kPi / 2 + 0.2 * std::sin(t)) * RotZ(0.1 * std::sin(2 * t));
    m.SetRotation(f, 0, MatrixToAxisAngle(root));
    m.SetTranslation(f, {1.5 + std::sin(t), -2.0 + 0.5 * t, 0.95 + 0.05 * std::sin(4 * t)});
  }
  return m;
}

TEST(KinematicsTest, RestPoseIsTheSumOfOffsets) {
  Motion m = Motion::Zeros(1, 30);
  m.SetTranslation(0, {1, 2, 3});
  auto joints = ForwardKinematics(Skeleton::Default(), m);
  ASSERT_TRUE(joints.ok());
  const int wrist = *JointIndex("left_wrist");
  Vec3 expect{1, 2, 3};
  for (int j = wrist; j >= 0; j = kJointParents[j]) expect = expect + Skeleton::Default().offset(j);
  EXPECT_NEAR((*joints)[wrist * 3 + 0], expect.x, 1e-12);
  EXPECT_NEAR((*joints)[wrist * 3 + 1], expect.y, 1e-12);
  EXPECT_NEAR((*joints)[wrist * 3 + 2], expect.z, 1e-12);
}

TEST(KinematicsTest, ShoulderRotationLiftsTheArmAndRootTurnsBodyUpright) {
  Motion m = Motion::Zeros(1, 30);
  // Root Rx(+90 deg): body y (up) -> world z (up).
  m.SetRotation(0, 0, {kPi / 2, 0, 0});
  // Left shoulder +90 deg about body z: the arm (+x) turns to point up (+y body).
  m.SetRotation(0, *JointIndex("left_shoulder"), {0, 0, kPi / 2});
  auto joints = ForwardKinematics(Skeleton::Default(), m);
  ASSERT_TRUE(joints.ok());
  auto pos = [&](const char* name) {
    const int j = *JointIndex(name);
    return Vec3{(*joints)[j * 3], (*joints)[j * 3 + 1], (*joints)[j * 3 + 2]};
  };
  EXPECT_GT(pos("head").z, pos("pelvis").z + 0.4);            // world z-up
  EXPECT_LT(pos("left_ankle").z, pos("pelvis").z - 0.7);
  EXPECT_NEAR(pos("left_wrist").z - pos("left_shoulder").z, 0.51, 1e-9);  // arm straight up
  EXPECT_NEAR(pos("right_wrist").z, pos("right_shoulder").z, 0.02);       // right arm level
  EXPECT_GT(pos("left_hip").x, 0);  // left side stays +x
}

TEST(KinematicsTest, InvalidMotionIsAnError) {
  Motion m = Motion::Zeros(2, 30);
  m.poses[70] = NAN;
  EXPECT_THAT(std::string(ForwardKinematics(Skeleton::Default(), m).status().message()),
              HasSubstr("non-finite value at frame 1, joint 'left_hip'"));
  m = Motion::Zeros(0, 30);
  EXPECT_THAT(std::string(ValidateMotion(m).message()), HasSubstr("0 frames"));
  m = Motion::Zeros(2, 30);
  m.trans.pop_back();
  EXPECT_THAT(std::string(ValidateMotion(m).message()), HasSubstr("trans has 5 values"));
  m = Motion::Zeros(2, 0);
  EXPECT_THAT(std::string(ValidateMotion(m).message()), HasSubstr("frame rate"));
}

TEST(FeaturesTest, HeadingOfUprightBody) {
  EXPECT_NEAR(HeadingOf(RotX(kPi / 2)), 0, 1e-12);
  EXPECT_NEAR(HeadingOf(RotZ(0.8) * RotX(kPi / 2)), 0.8, 1e-12);
  EXPECT_NEAR(HeadingOf(RotZ(-2.5) * RotX(kPi / 2) * RotX(0.3)), -2.5, 1e-12);  // bowing keeps heading
}

TEST(FeaturesTest, DecodeOfEncodeRestoresRotationsAndTrajectory) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const Motion m = RandomMotion(300, seed);
    auto feats = EncodeFeatures(m, Skeleton::Default());
    ASSERT_TRUE(feats.ok()) << feats.status();
    ASSERT_EQ(feats->data.size(), 300u * 207u);
    auto back = DecodeFeatures(*feats, PlacementOf(m));
    ASSERT_TRUE(back.ok()) << back.status();
    double max_rot = 0, max_trans = 0;
    for (int f = 0; f < m.num_frames; ++f) {
      for (int j = 0; j < kNumJoints; ++j)
        max_rot = std::max(max_rot, AxisAngleToMatrix(m.Rotation(f, j))
                                        .MaxAbsDiff(AxisAngleToMatrix(back->Rotation(f, j))));
      max_trans = std::max(max_trans, (m.Translation(f) - back->Translation(f)).Norm());
    }
    EXPECT_LT(max_rot, 1e-4) << seed;
    EXPECT_LT(max_trans, 1e-4) << seed;
  }
}

TEST(FeaturesTest, SlicesHaveTheDocumentedMeaning) {
  const Motion m = RandomMotion(10, 7);
  auto feats = EncodeFeatures(m, Skeleton::Default());
  ASSERT_TRUE(feats.ok());
  const float* f0 = feats->Frame(0);
  // Frame 0: no planar motion, the height, and an identity heading change.
  EXPECT_EQ(f0[0], 0.0f);
  EXPECT_EQ(f0[1], 0.0f);
  EXPECT_NEAR(f0[2], m.Translation(0).z, 1e-6);
  const float ident[6] = {1, 0, 0, 0, 1, 0};
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(f0[kHeadingDeltaOffset + k], ident[k], 1e-7);
  // Pelvis position relative to itself is zero; head is above the pelvis.
  for (int k = 0; k < 3; ++k) EXPECT_EQ(f0[kJointPosOffset + k], 0.0f);
  // Frame 3: the delta is the world displacement turned into the previous heading frame.
  const float* f3 = feats->Frame(3);
  const double h2 = HeadingOf(AxisAngleToMatrix(m.Rotation(2, 0)));
  const Vec3 d = RotZ(-h2) * (m.Translation(3) - m.Translation(2));
  EXPECT_NEAR(f3[0], d.x, 1e-6);
  EXPECT_NEAR(f3[1], d.y, 1e-6);
  EXPECT_NEAR(f3[2], d.z, 1e-6);
  // A local rotation channel is the 6D of that joint.
  const int elbow = *JointIndex("left_elbow");
  const auto six = MatrixTo6D(AxisAngleToMatrix(m.Rotation(3, elbow)));
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(f3[RotationChannel(elbow, k)], six[k], 1e-6);
}

TEST(FeaturesTest, FeaturesAreInvariantToStartPlacementAndDecodeHonoursIt) {
  const Motion m = RandomMotion(60, 11);
  Motion moved = m;
  const Mat3 turn = RotZ(1.1);
  for (int f = 0; f < m.num_frames; ++f) {
    moved.SetRotation(f, 0, MatrixToAxisAngle(turn * AxisAngleToMatrix(m.Rotation(f, 0))));
    const Vec3 t = m.Translation(f);
    moved.SetTranslation(f, turn * Vec3{t.x, t.y, 0} + Vec3{5, -3, t.z});
  }
  auto a = EncodeFeatures(m, Skeleton::Default());
  auto b = EncodeFeatures(moved, Skeleton::Default());
  ASSERT_TRUE(a.ok() && b.ok());
  for (size_t i = 0; i < a->data.size(); ++i) ASSERT_NEAR(a->data[i], b->data[i], 2e-5) << i;
  // Decoding the canonical features at the moved placement reproduces `moved`.
  auto back = DecodeFeatures(*a, PlacementOf(moved));
  ASSERT_TRUE(back.ok());
  for (int f = 0; f < m.num_frames; ++f)
    EXPECT_LT((back->Translation(f) - moved.Translation(f)).Norm(), 1e-4) << f;
  // The default placement starts at the origin, heading 0.
  auto canon = DecodeFeatures(*a);
  ASSERT_TRUE(canon.ok());
  EXPECT_NEAR(canon->Translation(0).x, 0, 1e-12);
  EXPECT_NEAR(canon->Translation(0).y, 0, 1e-12);
  EXPECT_NEAR(HeadingOf(AxisAngleToMatrix(canon->Rotation(0, 0))), 0, 1e-5);
}

TEST(FeaturesTest, BadFeaturesAreErrors) {
  Features f;
  f.num_frames = 2;
  f.data.assign(2 * 207, 0.0f);
  // All-zero 6D is degenerate; the message names frame and slice.
  EXPECT_THAT(std::string(DecodeFeatures(f).status().message()), HasSubstr("frame 0"));
  f.data.resize(100);
  EXPECT_THAT(std::string(DecodeFeatures(f).status().message()), HasSubstr("expected 2 frames x 207"));
  auto good = EncodeFeatures(RandomMotion(3, 1), Skeleton::Default());
  ASSERT_TRUE(good.ok());
  good->data[207 + 20] = INFINITY;
  EXPECT_THAT(std::string(DecodeFeatures(*good).status().message()),
              HasSubstr("non-finite value at frame 1, dimension 20"));
}

TEST(ResampleTest, HalvesTheFrameCountAndKeepsEveryOtherFrame) {
  const Motion m = RandomMotion(121, 5, 60.0);
  auto r = Resample(m, 30.0);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->num_frames, 61);
  EXPECT_EQ(r->fps, 30.0);
  for (int k = 0; k < r->num_frames; ++k) {
    EXPECT_LT((r->Translation(k) - m.Translation(2 * k)).Norm(), 1e-12);
    for (int j = 0; j < kNumJoints; ++j)
      EXPECT_LT(AxisAngleToMatrix(r->Rotation(k, j)).MaxAbsDiff(AxisAngleToMatrix(m.Rotation(2 * k, j))), 1e-9);
  }
}

TEST(ResampleTest, UpsamplingSlerpsBetweenFrames) {
  Motion m = Motion::Zeros(2, 10);
  m.SetRotation(0, 18, {0, 0, 0.2});
  m.SetRotation(1, 18, {0, 0, 1.0});
  m.SetTranslation(1, {1, 0, 0});
  auto r = Resample(m, 40);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->num_frames, 5);
  EXPECT_NEAR(r->Rotation(2, 18).z, 0.6, 1e-9);
  EXPECT_NEAR(r->Translation(1).x, 0.25, 1e-12);
  EXPECT_NEAR(r->Rotation(4, 18).z, 1.0, 1e-9);
  EXPECT_THAT(std::string(Resample(m, -1).status().message()), HasSubstr("target frame rate"));
}

TEST(RetimeTest, PlaysTheMotionInAnotherFrameCountKeepingBothEnds) {
  Motion m = Motion::Zeros(11, 30);
  for (int f = 0; f < 11; ++f) {
    m.SetRotation(f, 18, {0, 0, 0.1 * f});
    m.SetTranslation(f, {0.2 * f, 0, 0.9});
  }
  auto fast = Retime(m, 6);  // twice as fast: every other frame
  ASSERT_TRUE(fast.ok()) << fast.status();
  ASSERT_EQ(fast->num_frames, 6);
  EXPECT_EQ(fast->fps, 30.0);
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(fast->Translation(k).x, 0.4 * k, 1e-12) << k;
    EXPECT_NEAR(fast->Rotation(k, 18).z, 0.2 * k, 1e-9) << k;
  }
  auto slow = Retime(m, 21);  // twice as slow: half-way frames slerped
  ASSERT_TRUE(slow.ok());
  ASSERT_EQ(slow->num_frames, 21);
  EXPECT_NEAR(slow->Translation(3).x, 0.3, 1e-12);
  EXPECT_NEAR(slow->Rotation(3, 18).z, 0.15, 1e-9);
  EXPECT_NEAR(slow->Translation(20).x, 2.0, 1e-12);
  auto one = Retime(m, 1);
  ASSERT_TRUE(one.ok());
  EXPECT_NEAR(one->Translation(0).x, 0.0, 1e-12);
  EXPECT_THAT(std::string(Retime(m, 0).status().message()), HasSubstr("frame count 0"));
}

TEST(RetimeTest, RetimedFeaturesDecodeToTheRetimedMotion) {
  const Motion m = RandomMotion(40, 9);
  auto f = EncodeFeatures(m, Skeleton::Default());
  ASSERT_TRUE(f.ok());
  auto same = RetimeFeatures(*f, 40, Skeleton::Default());
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->data, f->data);
  auto r = RetimeFeatures(*f, 27, Skeleton::Default());
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->num_frames, 27);
  auto decoded = DecodeFeatures(*f);
  ASSERT_TRUE(decoded.ok());
  auto expect = Retime(*decoded, 27);
  auto got = DecodeFeatures(*r);
  ASSERT_TRUE(expect.ok() && got.ok());
  for (int k = 0; k < 27; ++k) {
    EXPECT_LT((got->Translation(k) - expect->Translation(k)).Norm(), 1e-4) << k;
    for (int j = 0; j < kNumJoints; ++j)
      EXPECT_LT(AxisAngleToMatrix(got->Rotation(k, j)).MaxAbsDiff(AxisAngleToMatrix(expect->Rotation(k, j))), 1e-4)
          << k << " " << j;
  }
}

}  // namespace
}  // namespace motionedit::motion
