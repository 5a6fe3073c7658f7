// BVH from any humanoid rig (retarget.h): rigs the test writes from a real walk
// in the Mixamo, CMU and Unity naming schemes, each with extra joints (fingers,
// twist bones, an extra root, a CMU hip joint and second neck), rest frames
// rotated away from the world's with bones along local x, in centimetres or
// metres and at another body size. The retargeted motion must follow the
// rig's own forward kinematics: bone directions within 3 degrees, the pelvis
// path within 1 cm, left and right kept, the subject facing where it walks.
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/io/npy.h"
#include "model/motion/amass_npz.h"
#include "model/motion/bvh.h"
#include "model/motion/bvh_rig.h"
#include "model/motion/kinematics.h"
#include "model/motion/motion_file.h"
#include "model/motion/retarget.h"
#include "tests/test_util.h"

namespace motionedit::motion {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// One joint of a test rig: it follows SMPL joint `driver`'s world rotation
// (times a per-frame twist about `twist_axis`, body frame), rests at the lerp
// of two SMPL rest positions, and has a fixed rest frame.
struct RigJoint {
  std::string name;
  std::string parent;  // "" = root
  int driver = 0;
  int at = 0, toward = 0;  // rest position: lerp(rest[at], rest[toward], t)
  double t = 0;
  Vec3 twist_axis;  // zero: no twist
  bool end_site = false;
};

struct RigSpec {
  std::string prefix;
  double units = 1;  // file units per metre (100 = cm)
  double size = 1;   // the subject's size against our skeleton
  std::vector<RigJoint> joints;
  bool extra_root = false;  // "Reference" above the hips, rotated and offset
  Vec3 stretch{1, 1, 1};    // other proportions: the rest pose scaled per body axis
};

Vec3 Unit(const Vec3& v) { return v * (1.0 / v.Norm()); }

double AngleBetween(const Vec3& a, const Vec3& b) {
  return std::atan2(a.Cross(b).Norm(), a.Dot(b));
}

// A rotation taking +x onto `dir`, then rolled by `roll` about it.
Mat3 AlongX(const Vec3& dir, double roll) {
  const Vec3 x{1, 0, 0};
  const Vec3 d = Unit(dir);
  const Vec3 axis = x.Cross(d);
  const double s = axis.Norm();
  Mat3 swing = s < 1e-9 ? (x.Dot(d) > 0 ? Mat3::Identity() : RotZ(kPi)) : AxisAngleToMatrix(axis * (std::atan2(s, x.Dot(d)) / s));
  return swing * RotX(roll);
}

std::array<Vec3, kNumJoints> RestPositions(const Skeleton& sk) {
  std::array<Vec3, kNumJoints> p;
  for (int j = 0; j < kNumJoints; ++j) p[j] = kJointParents[j] < 0 ? Vec3{} : p[kJointParents[j]] + sk.offset(j);
  return p;
}

std::string Fmt(const Vec3& v) { return absl::StrFormat("%.6f %.6f %.6f", v.x, v.y, v.z); }

// The BVH text of `m` played by the rig `spec`.
std::string WriteRig(const Motion& m, const RigSpec& spec) {
  const Skeleton& sk = Skeleton::Default();
  const std::array<Vec3, kNumJoints> rest = RestPositions(sk);
  const Mat3 c = WorldToBvhAxes();
  const double s = spec.units * spec.size;
  const size_t n = spec.joints.size();
  std::vector<Vec3> rp(n);
  std::vector<Mat3> q(n);
  std::vector<int> parent(n, -1);
  for (size_t k = 0; k < n; ++k) {
    const RigJoint& j = spec.joints[k];
    const Vec3 r = rest[j.at] + (rest[j.toward] - rest[j.at]) * j.t;
    rp[k] = Vec3{r.x * spec.stretch.x, r.y * spec.stretch.y, r.z * spec.stretch.z} * s;
    for (size_t p = 0; p < k; ++p)
      if (spec.joints[p].name == j.parent) parent[k] = static_cast<int>(p);
  }
  // Rest frames: local x along the first child, rolled differently per joint.
  for (size_t k = 0; k < n; ++k) {
    Vec3 dir{0.3, 1, 0.2};
    for (size_t c2 = k + 1; c2 < n; ++c2)
      if (parent[c2] == static_cast<int>(k) && (rp[c2] - rp[k]).Norm() > 1e-9) { dir = rp[c2] - rp[k]; break; }
    q[k] = AlongX(dir, (25.0 + 17.0 * k) * kDeg);
  }
  const Mat3 ref_rot = RotY(40 * kDeg) * RotX(5 * kDeg);
  const Vec3 ref_pos{0.1 * spec.units, 0, -0.2 * spec.units};
  std::string out = "HIERARCHY\n";
  std::function<void(int, int)> write = [&](int k, int depth) {
    const RigJoint& j = spec.joints[k];
    const std::string ind(depth, '\t');
    Vec3 offset = parent[k] < 0 ? rp[k] : q[parent[k]].Transpose() * (rp[k] - rp[parent[k]]);
    if (j.end_site) {
      absl::StrAppend(&out, ind, "End Site\n", ind, "{\n", ind, "\tOFFSET ", Fmt(offset), "\n", ind, "}\n");
      return;
    }
    const bool root = parent[k] < 0;
    absl::StrAppend(&out, ind, root && !spec.extra_root ? "ROOT " : "JOINT ", spec.prefix, j.name, "\n", ind, "{\n");
    absl::StrAppend(&out, ind, "\tOFFSET ", Fmt(root ? Vec3{} : offset), "\n");
    absl::StrAppend(&out, ind, root ? "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                                    : "\tCHANNELS 3 Zrotation Xrotation Yrotation\n");
    for (size_t c2 = 0; c2 < n; ++c2)
      if (parent[c2] == k) write(static_cast<int>(c2), depth + 1);
    absl::StrAppend(&out, ind, "}\n");
  };
  if (spec.extra_root) {
    absl::StrAppend(&out, "ROOT ", spec.prefix, "Reference\n{\n\tOFFSET ", Fmt(ref_pos),
                    "\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n");
    write(0, 1);
    absl::StrAppend(&out, "}\n");
  } else {
    write(0, 0);
  }
  absl::StrAppendFormat(&out, "MOTION\nFrames: %d\nFrame Time: %.10f\n", m.num_frames, 1.0 / m.fps);
  for (int f = 0; f < m.num_frames; ++f) {
    const FramePose pose = ForwardKinematicsFrame(sk, &m.poses[static_cast<size_t>(f) * kPoseDims], m.Translation(f));
    std::vector<Mat3> g(n);
    std::string line;
    auto emit = [&](const Vec3* pos, const Mat3& local) {
      if (pos) absl::StrAppend(&line, Fmt(*pos), " ");
      const Vec3 e = EulerZXYFromMatrix(local);
      absl::StrAppendFormat(&line, "%.6f %.6f %.6f ", e.z / kDeg, e.x / kDeg, e.y / kDeg);
    };
    if (spec.extra_root) {
      emit(&ref_pos, ref_rot);
    }
    std::function<void(int)> frame = [&](int k) {
      const RigJoint& j = spec.joints[k];
      if (j.end_site) return;
      Mat3 twist = Mat3::Identity();
      if (j.twist_axis.Norm() > 0) twist = AxisAngleToMatrix(Unit(j.twist_axis) * (0.4 * std::sin(0.2 * f)));
      g[k] = c * pose.rotation[j.driver] * twist * q[k];
      if (parent[k] < 0) {
        const Vec3 world = c * (pose.position[0] * s);
        const Vec3 pos = spec.extra_root ? ref_rot.Transpose() * (world - ref_pos) : world;
        emit(&pos, spec.extra_root ? ref_rot.Transpose() * g[k] : g[k]);
      } else {
        emit(nullptr, g[parent[k]].Transpose() * g[k]);
      }
      for (size_t c2 = 0; c2 < n; ++c2)
        if (parent[c2] == k) frame(static_cast<int>(c2));
    };
    frame(0);
    line.back() = '\n';
    out += line;
  }
  return out;
}

// SMPL joint indices.
enum : int {
  P = 0, LH = 1, RH = 2, S1 = 3, LK = 4, RK = 5, S2 = 6, LA = 7, RA = 8, S3 = 9, LF = 10, RF = 11,
  NK = 12, LC = 13, RC = 14, HD = 15, LS = 16, RS = 17, LE = 18, RE = 19, LW = 20, RW = 21
};

// The limbs and head of a rig, one side's names from `side(left, base)`.
void AddLimbs(std::vector<RigJoint>* j, const std::string& chest, const std::string& neck,
              const std::function<std::string(bool, const std::string&)>& name, bool twist, bool fingers) {
  j->push_back({neck, chest, NK, NK, NK, 0, {}});
  j->push_back({"Head", neck, HD, HD, HD, 0, {}});
  j->push_back({"", "Head", HD, HD, HD, 0, {}, true});
  for (bool left : {true, false}) {
    const int c = left ? LC : RC, s = left ? LS : RS, e = left ? LE : RE, w = left ? LW : RW;
    const int h = left ? LH : RH, k = left ? LK : RK, a = left ? LA : RA, f = left ? LF : RF;
    j->push_back({name(left, "Shoulder"), chest, c, c, c, 0, {}});
    j->push_back({name(left, "Arm"), name(left, "Shoulder"), s, s, s, 0, {}});
    std::string elbow_parent = name(left, "Arm");
    if (twist) {
      j->push_back({name(left, "ArmTwist"), name(left, "Arm"), s, s, e, 0.5, Vec3{left ? 1.0 : -1.0, 0, 0}, false});
      elbow_parent = name(left, "ArmTwist");
    }
    j->push_back({name(left, "ForeArm"), elbow_parent, e, e, e, 0, {}});
    j->push_back({name(left, "Hand"), name(left, "ForeArm"), w, w, w, 0, {}});
    if (fingers) {
      j->push_back({name(left, "HandIndex1"), name(left, "Hand"), w, e, w, 1.4, {}});  // beyond the wrist
      j->push_back({"", name(left, "HandIndex1"), w, w, w, 0, {}, true});
    } else {
      j->push_back({"", name(left, "Hand"), w, w, w, 0, {}, true});
    }
    j->push_back({name(left, "UpLeg"), "Hips", h, h, h, 0, {}});
    j->push_back({name(left, "Leg"), name(left, "UpLeg"), k, k, k, 0, {}});
    j->push_back({name(left, "Foot"), name(left, "Leg"), a, a, a, 0, {}});
    j->push_back({name(left, "ToeBase"), name(left, "Foot"), f, f, f, 0, {}});
    j->push_back({"", name(left, "ToeBase"), f, f, f, 0, {}, true});
  }
}

RigSpec Mixamo() {
  RigSpec r{"mixamorig:", 100, 1.0, {}, false, {1.15, 1.0, 1.05}};
  r.joints = {{"Hips", "", P, P, P, 0, {}}, {"Spine", "Hips", S1, S1, S1, 0, {}}, {"Spine1", "Spine", S2, S2, S2, 0, {}},
              {"Spine2", "Spine1", S3, S3, S3, 0, {}}};
  AddLimbs(&r.joints, "Spine2", "Neck", [](bool l, const std::string& b) { return (l ? "Left" : "Right") + b; },
           /*twist=*/false, /*fingers=*/true);
  return r;
}

RigSpec Cmu() {
  RigSpec r{"", 1, 0.9, {}, false};
  r.joints = {{"Hips", "", P, P, P, 0, {}}, {"LowerBack", "Hips", S1, S1, S1, 0, {}}, {"Spine", "LowerBack", S2, S2, S2, 0, {}},
              {"Spine1", "Spine", S3, S3, S3, 0, {}}};
  AddLimbs(&r.joints, "Spine1", "Neck", [](bool l, const std::string& b) { return (l ? "Left" : "Right") + b; },
           false, true);
  // CMU's hip joints between the hips and the thighs, and a second neck joint.
  for (RigJoint& j : r.joints) {
    if (j.name == "LeftUpLeg") j.parent = "LHipJoint";
    if (j.name == "RightUpLeg") j.parent = "RHipJoint";
    if (j.name == "Head") j.parent = "Neck1";
  }
  r.joints.insert(r.joints.begin() + 1, {"LHipJoint", "Hips", P, P, LH, 0.6, {}});
  r.joints.insert(r.joints.begin() + 2, {"RHipJoint", "Hips", P, P, RH, 0.6, {}});
  for (size_t k = 0; k < r.joints.size(); ++k)
    if (r.joints[k].name == "Neck") {
      r.joints.insert(r.joints.begin() + k + 1, {"Neck1", "Neck", NK, NK, HD, 0.5, {}});
      break;
    }
  return r;
}

RigSpec Unity() {
  RigSpec r{"", 100, 1.15, {}, true, {0.9, 1.05, 1.1}};
  // Two spine joints (Spine, Chest) where SMPL has three; twist bones on the upper arms.
  r.joints = {{"Hips", "", P, P, P, 0, {}}, {"Spine", "Hips", S1, S1, S1, 0, {}}, {"Chest", "Spine", S3, S3, S3, 0, {}}};
  const std::map<std::string, std::string> names = {
      {"Shoulder", "Shoulder"}, {"Arm", "UpperArm"}, {"ArmTwist", "UpperArmTwist"}, {"ForeArm", "LowerArm"},
      {"Hand", "Hand"}, {"HandIndex1", "Index1"}, {"UpLeg", "UpperLeg"}, {"Leg", "LowerLeg"}, {"Foot", "Foot"},
      {"ToeBase", "Toes"}};
  AddLimbs(&r.joints, "Chest", "Neck",
           [&](bool l, const std::string& b) { return names.at(b) + (l ? "_L" : "_R"); }, /*twist=*/true, false);
  return r;
}

class RetargetTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<Motion> m = ReadAmassNpz(std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/samples/walk.npz");
    ASSERT_TRUE(m.ok()) << m.status();
    // Twisted thighs and upper arms, and bent elbows: the knees and elbows then
    // bend in planes that a swing alone would not give their hinges.
    for (int f = 0; f < m->num_frames; ++f) {
      auto post = [&](int j, const Mat3& r) {
        m->SetRotation(f, j, MatrixToAxisAngle(AxisAngleToMatrix(m->Rotation(f, j)) * r));
      };
      post(LH, RotY(25 * kDeg));
      post(RH, RotY(-20 * kDeg));
      post(LS, RotX(30 * kDeg));
      post(RS, RotX(25 * kDeg));
      post(LE, RotY(-(50 + 20 * std::sin(0.1 * f)) * kDeg));
      post(RE, RotY((45 + 20 * std::cos(0.1 * f)) * kDeg));
    }
    walk_ = new Motion(*m);
  }
  static void TearDownTestSuite() { delete walk_; }

  // Retargets `spec` playing the walk and checks it against the rig's own FK.
  void Check(const RigSpec& spec, const std::string& scheme, const std::string& units) {
    SCOPED_TRACE(scheme);
    const std::string text = WriteRig(*walk_, spec);
    absl::StatusOr<BvhRig> rig = ParseBvhRig(text, scheme + ".bvh");
    ASSERT_TRUE(rig.ok()) << rig.status();
    EXPECT_FALSE(IsSmplRig(*rig));
    absl::StatusOr<JointMap> map = DetectJointMap(*rig);
    ASSERT_TRUE(map.ok()) << map.status();
    EXPECT_EQ(map->scheme, scheme);
    RetargetReport report;
    absl::StatusOr<Motion> got = RetargetBvhRig(*rig, *map, Skeleton::Default(), &report);
    ASSERT_TRUE(got.ok()) << got.status();
    EXPECT_EQ(report.units, units);
    // Scaled to our height: the rig's size, units and vertical proportion undone.
    EXPECT_NEAR(report.scale * spec.units * spec.size * spec.stretch.y, 1.0, 0.02);
    ASSERT_EQ(got->num_frames, walk_->num_frames);
    EXPECT_EQ(got->fps, walk_->fps);

    const Mat3 to_world = WorldToBvhAxes().Transpose();
    const std::vector<Vec3> rig_pos = rig->WorldPositions();
    const size_t nj = rig->joints.size();
    auto rig_at = [&](int f, const std::string& name) {
      const int k = rig->Find(spec.prefix + name);
      EXPECT_GE(k, 0) << name;
      return to_world * rig_pos[static_cast<size_t>(f) * nj + k] * report.scale;
    };
    // Bones: (our joint, our child) against (rig joint, rig child).
    struct Bone { int a, b; std::string ra, rb; };
    std::vector<Bone> bones;
    auto named = [&](int smpl) {
      for (const RigJoint& j : spec.joints)
        if (!j.end_site && j.driver == smpl && j.at == smpl && j.toward == smpl) return j.name;
      return std::string();
    };
    for (auto [a, b] : std::vector<std::pair<int, int>>{{LH, LK}, {LK, LA}, {LA, LF}, {RH, RK}, {RK, RA}, {RA, RF},
                                                         {LC, LS}, {LS, LE}, {LE, LW}, {RC, RS}, {RS, RE}, {RE, RW},
                                                         {P, NK}, {LH, RH}, {LS, RS}})
      bones.push_back({a, b, named(a), named(b)});
    double worst = 0, worst_pelvis = 0;
    int swapped = 0;
    for (int f = 0; f < got->num_frames; ++f) {
      const FramePose ours = ForwardKinematicsFrame(Skeleton::Default(), &got->poses[static_cast<size_t>(f) * kPoseDims],
                                                    got->Translation(f));
      for (const Bone& bone : bones) {
        const double angle = AngleBetween(ours.position[bone.b] - ours.position[bone.a], rig_at(f, bone.rb) - rig_at(f, bone.ra));
        worst = std::max(worst, angle);
      }
      worst_pelvis = std::max(worst_pelvis, (ours.position[P] - rig_at(f, "Hips")).Norm());
      const Vec3 lw = rig_at(f, named(LW)), rw = rig_at(f, named(RW));
      if ((ours.position[LW] - lw).Norm() > (ours.position[LW] - rw).Norm()) ++swapped;
    }
    EXPECT_LT(worst / kDeg, 3.0) << "bone directions";
    // The hips' and shoulders' twist puts the knees' and elbows' bend on their
    // hinge: a bent knee turns about its x axis, a bent elbow about y.
    double off_hinge = 0;
    for (int f = 0; f < got->num_frames; ++f)
      for (auto [joint, hinge] : std::vector<std::pair<int, Vec3>>{{LK, {1, 0, 0}}, {RK, {1, 0, 0}},
                                                                    {LE, {0, 1, 0}}, {RE, {0, 1, 0}}}) {
        const Vec3 aa = got->Rotation(f, joint);
        if (aa.Norm() < 25 * kDeg) continue;
        const Vec3 along = hinge * aa.Dot(hinge);
        off_hinge = std::max(off_hinge, (aa - along).Norm());
      }
    EXPECT_LT(off_hinge / kDeg, 12.0) << "bent knees and elbows turn about their hinge";
    EXPECT_LT(worst_pelvis, 0.01) << "pelvis path, metres";
    EXPECT_EQ(swapped, 0) << "frames whose left wrist lies nearer the rig's right hand";
    // Facing where it walks: the pelvis's forward (+z in the body frame) against the path.
    const FramePose first = ForwardKinematicsFrame(Skeleton::Default(), got->poses.data(), got->Translation(0));
    const Vec3 path = got->Translation(got->num_frames - 1) - got->Translation(0);
    const Vec3 forward = first.rotation[P] * Vec3{0, 0, 1};
    const Vec3 fh{forward.x, forward.y, 0}, ph{path.x, path.y, 0};
    EXPECT_GT(ph.Norm(), 1.0);
    EXPECT_GT(fh.Dot(ph) / (fh.Norm() * ph.Norm()), std::cos(30 * kDeg)) << "facing against walking";
  }

  static Motion* walk_;
};
Motion* RetargetTest::walk_ = nullptr;

TEST_F(RetargetTest, MixamoInCentimetresWithFingers) { Check(Mixamo(), "mixamo", "cm"); }
TEST_F(RetargetTest, CmuInMetresWithHipJointsAndTwoNecks) { Check(Cmu(), "cmu", "m"); }
TEST_F(RetargetTest, UnityWithAnExtraRootTwoSpineJointsAndTwistBones) { Check(Unity(), "unity", "cm"); }

TEST_F(RetargetTest, AJointMapFileReadsAnyNames) {
  RigSpec spec = Mixamo();
  spec.prefix = "";
  std::string map = "{";
  int k = 0;
  for (RigJoint& j : spec.joints) {
    if (j.end_site) continue;
    const std::string old = j.name;
    j.name = absl::StrFormat("bone_%02d", k++);
    for (RigJoint& c : spec.joints)
      if (c.parent == old) c.parent = j.name;
    if (j.driver == j.at && j.at == j.toward && j.name != "bone_01" && j.name != "bone_02")
      absl::StrAppendFormat(&map, "%s\"%s\": \"%s\"", map.size() > 1 ? ", " : "", kJointNames[j.driver], j.name);
  }
  map += "}";
  const std::string dir = testing::MakeTempDir("retarget");
  ASSERT_TRUE(io::WriteFileBytesAtomic(dir + "/rig.bvh", WriteRig(*walk_, spec)).ok());
  ASSERT_TRUE(io::WriteFileBytesAtomic(dir + "/map.json", map).ok());
  // Unknown names without a map: the error names the schemes and suggests --joint_map.
  absl::StatusOr<LoadedMotion> none = LoadMotionFile(dir + "/rig.bvh");
  ASSERT_FALSE(none.ok());
  EXPECT_THAT(none.status().message(), HasSubstr("--joint_map"));
  EXPECT_THAT(none.status().message(), HasSubstr("rig.bvh"));
  ReadOptions options;
  options.joint_map = dir + "/map.json";
  absl::StatusOr<LoadedMotion> got = LoadMotionFile(dir + "/rig.bvh", options);
  ASSERT_TRUE(got.ok()) << got.status() << "\n" << map;
  ASSERT_TRUE(got->retargeted.has_value());
  EXPECT_EQ(got->retargeted->scheme, "file");
  EXPECT_EQ(got->motion.num_frames, walk_->num_frames);
  // Spine joints the map leaves out are placed along the rig's spine: the pelvis path still holds.
  double worst = 0;
  for (int f = 0; f < got->motion.num_frames; ++f)
    worst = std::max(worst, (got->motion.Translation(f) - walk_->Translation(f)).Norm());
  EXPECT_LT(worst, 0.01);
}

TEST(RetargetErrorsTest, NameTheProblem) {
  absl::StatusOr<JointMap> bad = ParseJointMap(R"({"pelvis": "Hips", "elbow": "X"})", "m.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("'elbow'"));
  bad = ParseJointMap(R"({"pelvis": "Hips"})", "m.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("no rig joint for 'left_hip'"));
  EXPECT_FALSE(ParseJointMap("[1, 2]").ok());
  EXPECT_FALSE(ParseJointMap(R"({"pelvis": 3})").ok());
  // A rig that is neither known nor complete.
  absl::StatusOr<BvhRig> rig = ParseBvhRig(
      "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "JOINT LeftUpLeg\n{\nOFFSET 10 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.04\n0 0 0 0 0 0\n");
  ASSERT_TRUE(rig.ok()) << rig.status();
  absl::StatusOr<JointMap> map = DetectJointMap(*rig);
  ASSERT_FALSE(map.ok());
  EXPECT_THAT(map.status().message(), HasSubstr("Mixamo/CMU, which lacks RightUpLeg"));
  // A rig far from human size: the units cannot be told.
  RigSpec tiny = Mixamo();
  tiny.units = 0.001;
  Motion one = Motion::Zeros(2, 30);
  rig = ParseBvhRig(WriteRig(one, tiny));
  ASSERT_TRUE(rig.ok()) << rig.status();
  map = DetectJointMap(*rig);
  ASSERT_TRUE(map.ok()) << map.status();
  absl::StatusOr<Motion> m = RetargetBvhRig(*rig, *map, Skeleton::Default());
  ASSERT_FALSE(m.ok());
  EXPECT_THAT(m.status().message(), HasSubstr("cannot tell the rig's units"));
  // Syntax errors give the line.
  EXPECT_THAT(ParseBvhRig("HIERARCHY\nROOT a\n{\nOFFSET 0 x 0\n}", "r.bvh").status().message(), HasSubstr("r.bvh:4"));
}

TEST(RetargetErrorsTest, OurOwnSkeletonStillReadsExactly) {
  Motion m = Motion::Zeros(3, 30);
  m.SetRotation(1, 18, {0.3, -0.2, 0.5});
  m.SetTranslation(2, {0.5, 0.2, 0.9});
  const std::string dir = testing::MakeTempDir("retarget_smpl");
  ASSERT_TRUE(WriteBvh(dir + "/ours.bvh", m, Skeleton::Default()).ok());
  absl::StatusOr<LoadedMotion> got = LoadMotionFile(dir + "/ours.bvh");
  ASSERT_TRUE(got.ok()) << got.status();
  EXPECT_FALSE(got->retargeted.has_value());
  EXPECT_TRUE(got->skeleton.has_value());
  EXPECT_LT((got->motion.Rotation(1, 18) - m.Rotation(1, 18)).Norm(), 1e-5);
}

}  // namespace
}  // namespace motionedit::motion
