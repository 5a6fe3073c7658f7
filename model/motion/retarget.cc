#include "model/motion/retarget.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <vector>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "model/io/npy.h"
#include "model/motion/bvh.h"
#include "nlohmann/json.hpp"

namespace motionedit::motion {
namespace {

using Names = std::array<const char*, kNumJoints>;

// Rig joint names per scheme, in SMPL order; "" = derived (spine1..3).
constexpr Names kMixamoNames = {"Hips", "LeftUpLeg", "RightUpLeg", "", "LeftLeg", "RightLeg", "",
                                "LeftFoot", "RightFoot", "", "LeftToeBase", "RightToeBase", "Neck",
                                "LeftShoulder", "RightShoulder", "Head", "LeftArm", "RightArm",
                                "LeftForeArm", "RightForeArm", "LeftHand", "RightHand"};
constexpr Names kUnityNames = {"Hips", "UpperLeg_L", "UpperLeg_R", "", "LowerLeg_L", "LowerLeg_R", "",
                               "Foot_L", "Foot_R", "", "Toes_L", "Toes_R", "Neck",
                               "Shoulder_L", "Shoulder_R", "Head", "UpperArm_L", "UpperArm_R",
                               "LowerArm_L", "LowerArm_R", "Hand_L", "Hand_R"};

constexpr int kPelvis = 0, kLHip = 1, kRHip = 2, kSpine1 = 3, kSpine2 = 6, kSpine3 = 9;
constexpr int kLFoot = 10, kRFoot = 11, kNeck = 12, kLCollar = 13, kRCollar = 14, kHead = 15;
constexpr int kLShoulder = 16, kRShoulder = 17, kLKnee = 4, kLAnkle = 7, kLElbow = 18;

bool Derivable(int j) { return j == kSpine1 || j == kSpine2 || j == kSpine3 || j == kLFoot || j == kRFoot; }

// A rig name without its "namespace:" prefix, lower-cased.
std::string Bare(std::string_view name) {
  const size_t colon = name.rfind(':');
  if (colon != std::string_view::npos) name.remove_prefix(colon + 1);
  std::string out(name);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

int FindBare(const BvhRig& rig, std::string_view want) {
  const std::string w = Bare(want);
  for (size_t j = 0; j < rig.joints.size(); ++j)
    if (!rig.joints[j].end_site && Bare(rig.joints[j].name) == w) return static_cast<int>(j);
  return -1;
}

// Matches a scheme; the names it lacks (required joints only) go to *missing.
JointMap Match(const BvhRig& rig, const Names& names, std::string scheme, std::vector<std::string>* missing) {
  JointMap map;
  map.scheme = std::move(scheme);
  for (int j = 0; j < kNumJoints; ++j) {
    if (names[j][0] == '\0') continue;
    const int found = FindBare(rig, names[j]);
    if (found >= 0) map.joint[j] = rig.joints[found].name;
    else if (!Derivable(j)) missing->push_back(names[j]);
  }
  return map;
}

Vec3 Normalized(const Vec3& v) {
  const double n = v.Norm();
  return n > 1e-12 ? v * (1.0 / n) : Vec3{0, 0, 0};
}

// The smallest rotation taking direction a onto direction b (unit vectors).
Mat3 RotationBetween(const Vec3& a, const Vec3& b) {
  const Vec3 axis = a.Cross(b);
  const double s = axis.Norm(), c = a.Dot(b);
  if (s < 1e-9) {
    if (c > 0) return Mat3::Identity();
    Vec3 perp = std::abs(a.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};  // 180 degrees about any perpendicular
    perp = Normalized(perp - a * perp.Dot(a));
    return AxisAngleToMatrix(perp * 3.14159265358979323846);
  }
  return AxisAngleToMatrix(axis * (std::atan2(s, c) / s));
}

// Columns (left, up, left x up) of the frame with `up` exact and `left` orthogonalised.
Mat3 Frame(const Vec3& up, const Vec3& left) {
  const Vec3 u = Normalized(up);
  const Vec3 l = Normalized(left - u * left.Dot(u));
  const Vec3 f = l.Cross(u);
  Mat3 m;
  m.m = {{{l.x, u.x, f.x}, {l.y, u.y, f.y}, {l.z, u.z, f.z}}};
  return m;
}

// Positions along a polyline at fractions of its length.
Vec3 AlongPolyline(const std::vector<Vec3>& points, double t) {
  double total = 0;
  for (size_t i = 1; i < points.size(); ++i) total += (points[i] - points[i - 1]).Norm();
  double want = t * total;
  for (size_t i = 1; i < points.size(); ++i) {
    const double len = (points[i] - points[i - 1]).Norm();
    if (want <= len || i + 1 == points.size())
      return len > 1e-12 ? points[i - 1] + (points[i] - points[i - 1]) * std::min(1.0, want / len) : points[i - 1];
    want -= len;
  }
  return points.back();
}

// The rest-pose (all channels zero) positions of the rig's joints.
std::vector<Vec3> RestPositions(const BvhRig& rig) {
  std::vector<Vec3> out(rig.joints.size());
  for (size_t j = 0; j < rig.joints.size(); ++j)
    out[j] = rig.joints[j].parent < 0 ? rig.joints[j].offset : out[rig.joints[j].parent] + rig.joints[j].offset;
  return out;
}

struct Resolved {
  std::array<int, kNumJoints> index{};  // rig joint of each SMPL joint; -1 = derived (spine)
  std::vector<int> spine;               // rig joints from the pelvis to the neck, both included
};

absl::StatusOr<Resolved> Resolve(const BvhRig& rig, const JointMap& map) {
  Resolved r;
  for (int j = 0; j < kNumJoints; ++j) {
    r.index[j] = -1;
    if (map.joint[j].empty()) {
      if (!Derivable(j))
        return absl::InvalidArgumentError(absl::StrFormat("joint map (%s): no rig joint for '%s'", map.scheme, kJointNames[j]));
      continue;
    }
    r.index[j] = rig.Find(map.joint[j]);
    if (r.index[j] < 0)
      return absl::InvalidArgumentError(absl::StrFormat("joint map (%s): '%s' (for %s) is not a joint of the rig",
                                                        map.scheme, map.joint[j], kJointNames[j]));
  }
  // Feet left out: the ankle's first child (a toe, or its End Site) stands in.
  for (int foot : {kLFoot, kRFoot}) {
    if (r.index[foot] >= 0) continue;
    const int ankle = r.index[kJointParents[foot]];
    for (size_t k = 0; k < rig.joints.size(); ++k)
      if (rig.joints[k].parent == ankle) { r.index[foot] = static_cast<int>(k); break; }
    if (r.index[foot] < 0)
      return absl::InvalidArgumentError(absl::StrFormat(
          "joint map (%s): no joint below '%s' to stand for %s", map.scheme, map.joint[kJointParents[foot]], kJointNames[foot]));
  }
  // The spine: up from the neck to the pelvis.
  for (int k = r.index[kNeck]; k >= 0; k = rig.joints[k].parent) {
    r.spine.push_back(k);
    if (k == r.index[kPelvis]) break;
  }
  if (r.spine.back() != r.index[kPelvis])
    return absl::InvalidArgumentError(absl::StrFormat("the rig's neck '%s' does not hang below its pelvis '%s'",
                                                      map.joint[kNeck], map.joint[kPelvis]));
  std::reverse(r.spine.begin(), r.spine.end());
  return r;
}

// Height proxy: thigh + shin + spine (pelvis to neck) + neck to head.
double HeightProxy(const std::array<Vec3, kNumJoints>& p, const std::vector<Vec3>& spine) {
  double h = (p[kLHip] - p[kLKnee]).Norm() + (p[kLKnee] - p[kLAnkle]).Norm() + (p[kNeck] - p[kHead]).Norm();
  for (size_t i = 1; i < spine.size(); ++i) h += (spine[i] - spine[i - 1]).Norm();
  return h;
}

// SMPL joint positions from the rig's joint positions (one frame), spine placed
// at our skeleton's fractions `spine_t` along the rig's spine.
std::array<Vec3, kNumJoints> SmplPositions(const Resolved& r, const Vec3* rig_pos, const std::array<double, 3>& spine_t) {
  std::array<Vec3, kNumJoints> p;
  for (int j = 0; j < kNumJoints; ++j)
    if (r.index[j] >= 0) p[j] = rig_pos[r.index[j]];
  std::vector<Vec3> line;
  for (int k : r.spine) line.push_back(rig_pos[k]);
  const int spine_joints[3] = {kSpine1, kSpine2, kSpine3};
  for (int i = 0; i < 3; ++i)
    if (r.index[spine_joints[i]] < 0) p[spine_joints[i]] = AlongPolyline(line, spine_t[i]);
  return p;
}

}  // namespace

bool IsSmplRig(const BvhRig& rig) {
  for (const BvhRig::Joint& j : rig.joints)
    if (!j.end_site && !JointIndex(j.name).ok()) return false;
  return true;
}

absl::StatusOr<JointMap> DetectJointMap(const BvhRig& rig) {
  std::vector<std::string> miss_mixamo, miss_unity;
  JointMap mixamo = Match(rig, kMixamoNames, "mixamo", &miss_mixamo);
  if (miss_mixamo.empty()) {
    if (FindBare(rig, "LowerBack") >= 0 || FindBare(rig, "LHipJoint") >= 0) mixamo.scheme = "cmu";
    return mixamo;
  }
  JointMap unity = Match(rig, kUnityNames, "unity", &miss_unity);
  if (miss_unity.empty()) return unity;
  const bool closer_mixamo = miss_mixamo.size() <= miss_unity.size();
  return absl::NotFoundError(absl::StrFormat(
      "the rig's joint names follow no known scheme (Mixamo/CMU, Unity Humanoid, SMPL); closest: %s, which "
      "lacks %s; give --joint_map FILE.json (docs/formats.md)",
      closer_mixamo ? "Mixamo/CMU" : "Unity", absl::StrJoin(closer_mixamo ? miss_mixamo : miss_unity, ", ")));
}

absl::StatusOr<JointMap> ParseJointMap(std::string_view text, std::string_view source) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object())
    return absl::InvalidArgumentError(absl::StrFormat("%s: not a JSON object {\"<smpl joint>\": \"<rig joint>\"}", source));
  JointMap map;
  map.scheme = "file";
  for (auto it = j.begin(); it != j.end(); ++it) {
    absl::StatusOr<int> smpl = JointIndex(it.key());
    if (!smpl.ok()) return absl::InvalidArgumentError(absl::StrFormat("%s: %s", source, smpl.status().message()));
    if (!it.value().is_string() || it.value().get<std::string>().empty())
      return absl::InvalidArgumentError(absl::StrFormat("%s: '%s' must name a rig joint (a non-empty string)", source, it.key()));
    map.joint[*smpl] = it.value().get<std::string>();
  }
  for (int k = 0; k < kNumJoints; ++k)
    if (map.joint[k].empty() && !Derivable(k))
      return absl::InvalidArgumentError(absl::StrFormat("%s: no rig joint for '%s' (only spine1..3 and the feet may be left out)",
                                                        source, kJointNames[k]));
  return map;
}

absl::StatusOr<JointMap> ReadJointMap(const std::string& path) {
  absl::StatusOr<std::string> text = io::ReadFileBytes(path);
  if (!text.ok()) return text.status();
  return ParseJointMap(*text, path);
}

absl::StatusOr<Motion> RetargetBvhRig(const BvhRig& rig, const JointMap& map, const Skeleton& skeleton,
                                      RetargetReport* report) {
  absl::StatusOr<Resolved> resolved = Resolve(rig, map);
  if (!resolved.ok()) return resolved.status();
  const Resolved& r = *resolved;

  // Our rest positions (body frame) and spine fractions.
  std::array<Vec3, kNumJoints> ours;
  for (int j = 0; j < kNumJoints; ++j)
    ours[j] = kJointParents[j] < 0 ? Vec3{} : ours[kJointParents[j]] + skeleton.offset(j);
  std::array<double, 4> cum{};
  cum[0] = skeleton.offset(kSpine1).Norm();
  cum[1] = cum[0] + skeleton.offset(kSpine2).Norm();
  cum[2] = cum[1] + skeleton.offset(kSpine3).Norm();
  cum[3] = cum[2] + skeleton.offset(kNeck).Norm();
  const std::array<double, 3> spine_t = {cum[0] / cum[3], cum[1] / cum[3], cum[2] / cum[3]};
  const double our_height = HeightProxy(ours, {ours[kPelvis], ours[kSpine1], ours[kSpine2], ours[kSpine3], ours[kNeck]});

  // Units and scale from the rig's rest pose.
  const std::vector<Vec3> rest = RestPositions(rig);
  std::vector<Vec3> rest_spine;
  for (int k : r.spine) rest_spine.push_back(rest[k]);
  const double rig_height = HeightProxy(SmplPositions(r, rest.data(), spine_t), rest_spine);
  const double ratio = rig_height / our_height;
  std::string units;
  if (ratio > 0.4 && ratio < 2.5) units = "m";
  else if (ratio > 40 && ratio < 250) units = "cm";
  else
    return absl::InvalidArgumentError(absl::StrFormat(
        "cannot tell the rig's units: its legs, spine and neck measure %g units against our %.2f m (expected metres or centimetres)",
        rig_height, our_height));
  const double scale = our_height / rig_height;
  if (report) *report = {map.scheme, units, scale};

  // Rest frames of the joints with several children.
  const Mat3 pelvis_rest = Frame(skeleton.offset(kSpine1), skeleton.offset(kLHip) - skeleton.offset(kRHip));
  const Mat3 chest_rest = Frame(skeleton.offset(kNeck), skeleton.offset(kLCollar) - skeleton.offset(kRCollar));
  // Hinge axes (body frame) of the knees and elbows, held by the hips and shoulders.
  auto hinge = [](int j) -> Vec3 {
    if (j == kLHip || j == kRHip) return {1, 0, 0};
    return j == kLShoulder ? Vec3{0, -1, 0} : Vec3{0, 1, 0};
  };
  std::array<std::vector<int>, kNumJoints> children;
  for (int j = 1; j < kNumJoints; ++j) children[kJointParents[j]].push_back(j);

  const Mat3 to_world = WorldToBvhAxes().Transpose();
  const std::vector<Vec3> positions = rig.WorldPositions();
  const size_t nj = rig.joints.size();
  Motion m = Motion::Zeros(rig.num_frames, rig.fps);
  std::vector<Vec3> frame_pos(nj);
  for (int f = 0; f < rig.num_frames; ++f) {
    for (size_t k = 0; k < nj; ++k) frame_pos[k] = to_world * positions[static_cast<size_t>(f) * nj + k] * scale;
    const std::array<Vec3, kNumJoints> p = SmplPositions(r, frame_pos.data(), spine_t);
    std::array<Mat3, kNumJoints> world;
    for (int j = 0; j < kNumJoints; ++j) {
      const int parent = kJointParents[j];
      const Mat3 base = parent < 0 ? Mat3::Identity() : world[parent];
      if (j == kPelvis) {
        world[j] = Frame(p[kSpine1] - p[kPelvis], p[kLHip] - p[kRHip]) * pelvis_rest.Transpose();
      } else if (j == kSpine3) {
        world[j] = Frame(p[kNeck] - p[kSpine3], p[kLCollar] - p[kRCollar]) * chest_rest.Transpose();
      } else if (children[j].size() == 1) {
        const int c = children[j][0];
        const Vec3 d = Normalized(p[c] - p[j]);
        world[j] = RotationBetween(Normalized(base * skeleton.offset(c)), d) * base;
        if (j == kLHip || j == kRHip || j == kLShoulder || j == kRShoulder) {
          const Vec3 lower = Normalized(p[children[c][0]] - p[c]);
          const Vec3 bend = d.Cross(lower);
          const double s = bend.Norm();
          const double weight = std::clamp((s - 0.1) / 0.2, 0.0, 1.0);  // straight limbs keep the swing
          if (weight > 0) {
            const Vec3 h = world[j] * hinge(j), n = bend * (1.0 / s);
            const double angle = std::atan2(h.Cross(n).Dot(d), h.Dot(n));
            world[j] = AxisAngleToMatrix(d * (weight * angle)) * world[j];
          }
        }
      } else {
        world[j] = base;  // leaves: the head, wrists and feet keep their parent's frame
      }
      const Mat3 local = parent < 0 ? world[j] : base.Transpose() * world[j];
      m.SetRotation(f, j, MatrixToAxisAngle(local));
    }
    m.SetTranslation(f, p[kPelvis] - skeleton.offset(0));
  }
  if (absl::Status s = ValidateMotion(m); !s.ok()) return s;
  return m;
}

}  // namespace motionedit::motion
