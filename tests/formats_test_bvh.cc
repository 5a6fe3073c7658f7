// BVH: Euler decomposition, export -> import round trip, axes, import errors.
#include <array>
#include <cmath>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_replace.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/motion/bvh.h"
#include "model/motion/kinematics.h"
#include "model/io/npy.h"
#include "tests/formats_test_helpers.h"
#include "tests/test_util.h"

namespace motionedit::motion {
namespace {

using ::motionedit::testing::MakeTempDir;
using ::motionedit::testing::MaxRotationDiff;
using ::motionedit::testing::MaxTranslationDiff;
using ::motionedit::testing::WavyMotion;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST(BvhEulerTest, ReproducesRandomAndGimbalLockedMatrices) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 2000; ++i) {
    const Mat3 r = AxisAngleToMatrix({u(rng), u(rng), u(rng)});
    EXPECT_LT(MatrixFromEulerZXY(EulerZXYFromMatrix(r)).MaxAbsDiff(r), 1e-12);
  }
  for (double x : {kPi / 2, -kPi / 2, kPi / 2 - 1e-9, -kPi / 2 + 1e-12})
    for (double z : {0.0, 0.3, -2.0})
      for (double y : {0.0, 1.1, -0.4}) {
        const Mat3 r = MatrixFromEulerZXY({x, y, z});
        const Vec3 e = EulerZXYFromMatrix(r);
        EXPECT_LT(MatrixFromEulerZXY(e).MaxAbsDiff(r), 1e-9) << x << " " << y << " " << z;
        EXPECT_TRUE(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.z));
      }
}

TEST(BvhTest, ExportLayout) {
  const Motion m = WavyMotion(3, 30);
  auto text = FormatBvh(m, Skeleton::Default());
  ASSERT_TRUE(text.ok()) << text.status();
  EXPECT_THAT(*text, ::testing::StartsWith("HIERARCHY\nROOT pelvis\n"));
  for (int j = 1; j < kNumJoints; ++j)
    EXPECT_THAT(*text, HasSubstr(std::string("JOINT ") + kJointNames[j] + "\n"));
  EXPECT_EQ(Count(*text, "End Site"), 5u);  // head, wrists, feet
  EXPECT_THAT(*text, HasSubstr("CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"));
  EXPECT_EQ(Count(*text, "CHANNELS 3 Zrotation Xrotation Yrotation"), 21u);
  EXPECT_THAT(*text, HasSubstr("MOTION\nFrames: 3\nFrame Time: 0.0333333333\n"));
}

TEST(BvhTest, WorldZUpBecomesBvhYUp) {
  // An upright body (root Rx(+90 deg)) standing at world (1, 2, 0.9).
  Motion m = Motion::Zeros(1, 30);
  m.SetRotation(0, 0, {kPi / 2, 0, 0});
  m.SetTranslation(0, {1, 2, 0.9});
  auto text = FormatBvh(m, Skeleton::Default());
  ASSERT_TRUE(text.ok());
  // BVH position = (x, z, -y); root rotation C * Rx(90) = identity.
  EXPECT_THAT(*text, HasSubstr("\n1.000000 0.900000 -2.000000 0.000000 0.000000 0.000000 "));
}

TEST(BvhTest, RoundTripRestoresRotationsTranslationAndSkeleton) {
  const Motion m = WavyMotion(50, 60, /*seed=*/11, /*amplitude=*/2.5);
  std::array<Vec3, kNumJoints> offsets = Skeleton::Default().offsets();
  offsets[0] = {0.01, -0.02, 0.03};  // a non-zero pelvis offset travels too
  offsets[7] = offsets[7] * 1.2;
  auto skeleton = Skeleton::FromOffsets(offsets, "custom");
  ASSERT_TRUE(skeleton.ok());
  const std::string dir = MakeTempDir("bvh_roundtrip");
  ASSERT_TRUE(WriteBvh(dir + "/m.bvh", m, *skeleton).ok());
  auto back = ReadBvh(dir + "/m.bvh");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->motion.num_frames, 50);
  EXPECT_EQ(back->motion.fps, 60);
  EXPECT_LT(MaxRotationDiff(m, back->motion), 1e-5);
  EXPECT_LT(MaxTranslationDiff(m, back->motion), 1e-5);
  for (int j = 0; j < kNumJoints; ++j) {
    const Vec3 d = back->skeleton.offset(j) - offsets[j];
    EXPECT_LT(d.Norm(), 1e-6) << kJointNames[j];
  }
}

TEST(BvhTest, RoundTripNearGimbalLock) {
  Motion m = Motion::Zeros(4, 24);
  for (int f = 0; f < 4; ++f)
    for (int j = 0; j < kNumJoints; ++j)
      m.SetRotation(f, j, MatrixToAxisAngle(MatrixFromEulerZXY({kPi / 2 - f * 1e-7, 0.3 * j, -0.2 * f})));
  auto text = FormatBvh(m, Skeleton::Default());
  ASSERT_TRUE(text.ok());
  auto back = ParseBvh(*text);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_LT(MaxRotationDiff(m, back->motion), 1e-5);
}

// A BVH of the SMPL hierarchy written by hand with custom channels on one joint.
std::string CustomBvh(const std::string& elbow_channels, const std::string& elbow_values) {
  std::string out = "HIERARCHY\n";
  std::string values = "0 0.9 0 0 0 0";  // root: position, then Z X Y
  std::function<void(int, int)> joint = [&](int j, int depth) {
    const std::string pad(depth, ' ');
    out += pad + (j == 0 ? "ROOT " : "JOINT ") + kJointNames[j] + "\n" + pad + "{\n";
    const Vec3 o = Skeleton::Default().offset(j);
    out += pad + " OFFSET " + std::to_string(o.x) + " " + std::to_string(o.y) + " " +
           std::to_string(o.z) + "\n";
    if (j == 0) {
      out += pad + " CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    } else if (std::string(kJointNames[j]) == "left_elbow") {
      out += pad + " CHANNELS " + elbow_channels + "\n";
      values += " " + elbow_values;
    } else {
      out += pad + " CHANNELS 3 Xrotation Yrotation Zrotation\n";
      values += " 0 0 0";
    }
    bool leaf = true;
    for (int c = 0; c < kNumJoints; ++c)
      if (kJointParents[c] == j) {
        joint(c, depth + 1);
        leaf = false;
      }
    if (leaf) out += pad + " End Site\n" + pad + " {\n" + pad + "  OFFSET 0 0.1 0\n" + pad + " }\n";
    out += pad + "}\n";
  };
  joint(0, 0);
  return out + "MOTION\nFrames: 1\nFrame Time: 0.04\n" + values + "\n";
}

TEST(BvhTest, ImportAppliesChannelsInTheListedOrder) {
  auto a = ParseBvh(CustomBvh("3 Yrotation Xrotation Zrotation", "30 40 50"));
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->motion.fps, 25);
  const double d = kPi / 180;
  const Mat3 want = RotY(30 * d) * RotX(40 * d) * RotZ(50 * d);
  const int elbow = *JointIndex("left_elbow");
  EXPECT_LT(AxisAngleToMatrix(a->motion.Rotation(0, elbow)).MaxAbsDiff(want), 1e-12);
  auto b = ParseBvh(CustomBvh("2 Xrotation Yrotation", "10 20"));
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_LT(AxisAngleToMatrix(b->motion.Rotation(0, elbow)).MaxAbsDiff(RotX(10 * d) * RotY(20 * d)),
            1e-12);
  // The root stood at BVH (0, 0.9, 0): world trans (0, 0, 0.9).
  EXPECT_NEAR(a->motion.Translation(0).z, 0.9, 1e-12);
  EXPECT_NEAR(a->motion.Translation(0).y, 0.0, 1e-12);
}

TEST(BvhTest, ImportErrorsNameTheProblem) {
  const std::string good = *FormatBvh(WavyMotion(2, 30), Skeleton::Default());
  auto unknown = ParseBvh(absl::StrReplaceAll(good, {{"JOINT left_knee\n", "JOINT LeftKnee\n"}}), "x.bvh");
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(unknown.status().message(), HasSubstr("'LeftKnee'"));
  EXPECT_THAT(unknown.status().message(), HasSubstr("x.bvh:"));

  // Swapping two names keeps them SMPL joints but breaks the topology.
  auto topo = ParseBvh(absl::StrReplaceAll(
      good, {{"JOINT left_knee\n", "JOINT left_ankle\n"}, {"JOINT left_ankle\n", "JOINT left_knee\n"}}));
  ASSERT_FALSE(topo.ok());
  EXPECT_THAT(topo.status().message(), HasSubstr("SMPL topology"));

  auto few_values = ParseBvh(good.substr(0, good.size() - 12));
  ASSERT_FALSE(few_values.ok());
  EXPECT_THAT(few_values.status().message(), HasSubstr("expected 2 frames x 69 channels"));

  auto truncated = ParseBvh(good.substr(0, good.find("MOTION") / 2));
  ASSERT_FALSE(truncated.ok());

  auto not_number = ParseBvh(absl::StrReplaceAll(good, {{"Frame Time: 0.0333333333", "Frame Time: fast"}}));
  ASSERT_FALSE(not_number.ok());
  EXPECT_THAT(not_number.status().message(), HasSubstr("'fast'"));

  auto pos_on_joint = ParseBvh(CustomBvh("3 Xposition Yposition Zposition", "0 0 0"));
  ASSERT_FALSE(pos_on_joint.ok());
  EXPECT_THAT(pos_on_joint.status().message(), HasSubstr("only the root may translate"));

  EXPECT_FALSE(ParseBvh("").ok());
  EXPECT_FALSE(ReadBvh("/nonexistent/x.bvh").ok());
}

// An independent BVH reader in Python (standard semantics: local transform =
// translate(OFFSET) * rotations in the listed order, root position channels
// absolute as in Blender) must place the joints where our forward kinematics
// puts them, mapped to y-up by C.
TEST(BvhTest, PythonForwardKinematicsMatchesOurJoints) {
  if (!::motionedit::testing::HavePythonNumpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy not available";
  const std::string dir = MakeTempDir("bvh_python");
  const Motion m = WavyMotion(6, 30, /*seed=*/4, /*amplitude=*/1.5);
  ASSERT_TRUE(WriteBvh(dir + "/m.bvh", m, Skeleton::Default()).ok());
  const std::string script = R"PY(
import numpy as np
tok = open(')PY" + dir + R"PY(/m.bvh').read().split()
i = 0
joints = []  # (name, parent, offset, channels)
stack = []
while tok[i] != 'MOTION':
    t = tok[i]
    if t in ('ROOT', 'JOINT'):
        joints.append([tok[i + 1], stack[-1] if stack else -1, None, []]); i += 2
    elif t == 'End':
        joints.append(['end', stack[-1], None, []]); i += 2
    elif t == '{':
        stack.append(len(joints) - 1); i += 1
    elif t == '}':
        stack.pop(); i += 1
    elif t == 'OFFSET':
        joints[stack[-1]][2] = np.array([float(x) for x in tok[i + 1:i + 4]]); i += 4
    elif t == 'CHANNELS':
        n = int(tok[i + 1]); joints[stack[-1]][3] = tok[i + 2:i + 2 + n]; i += 2 + n
    else:
        i += 1
frames = int(tok[i + 2]); vals = np.array([float(x) for x in tok[i + 6:]]).reshape(frames, -1)
def rot(axis, deg):
    a = np.radians(deg); c, s = np.cos(a), np.sin(a)
    return {'X': np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            'Y': np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            'Z': np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]
out = []
for f in range(frames):
    k = 0; world = []
    for name, parent, off, chans in joints:
        R = np.eye(3); pos = off.copy()
        for ch in chans:
            v = vals[f, k]; k += 1
            if ch.endswith('position'): pos['XYZ'.index(ch[0])] = v
            else: R = R @ rot(ch[0], v)
        if parent < 0: world.append((R, pos))
        else:
            PR, Pp = world[parent]; world.append((PR @ R, Pp + PR @ pos))
    out.append([p for (n, _, _, _), (_, p) in zip(joints, world) if n != 'end'])
names = [n for n, _, _, _ in joints if n != 'end']
np.save(')PY" + dir + R"PY(/pos.npy', np.array(out))
open(')PY" + dir + R"PY(/names.txt', 'w').write(' '.join(names))
)PY";
  std::string out;
  ASSERT_EQ(::motionedit::testing::RunPython(dir, "fk", script, &out), 0) << out;
  auto pos = io::ReadNpyFile(dir + "/pos.npy");
  ASSERT_TRUE(pos.ok()) << pos.status();
  ASSERT_EQ(pos->data.size(), 6u * kNumJoints * 3);
  std::ifstream names_in(dir + "/names.txt");
  std::vector<std::string> names;
  for (std::string n; names_in >> n;) names.push_back(n);
  ASSERT_EQ(names.size(), static_cast<size_t>(kNumJoints));
  const Mat3 c = WorldToBvhAxes();
  for (int f = 0; f < 6; ++f) {
    const FramePose fp = ForwardKinematicsFrame(Skeleton::Default(), &m.poses[f * kPoseDims], m.Translation(f));
    for (int k = 0; k < kNumJoints; ++k) {
      const int j = *JointIndex(names[k]);
      const Vec3 want = c * fp.position[j];
      const double* got = &pos->data[(f * kNumJoints + k) * 3];
      EXPECT_NEAR(got[0], want.x, 2e-5) << names[k];
      EXPECT_NEAR(got[1], want.y, 2e-5) << names[k];
      EXPECT_NEAR(got[2], want.z, 2e-5) << names[k];
    }
  }
}

}  // namespace
}  // namespace motionedit::motion
