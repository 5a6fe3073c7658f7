#include "model/motion/bvh.h"

#include <cctype>
#include <cmath>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "model/io/npy.h"
#include "model/motion/bvh_tokens.h"

namespace motionedit::motion {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

// Values that print as zero are written as "0.000000", never "-0.000000".
double Clean(double v) { return std::abs(v) < 5e-7 ? 0.0 : v; }

// Children of each joint in SMPL order, for the depth-first BVH layout.
std::vector<int> Children(int joint) {
  std::vector<int> out;
  for (int j = 0; j < kNumJoints; ++j)
    if (kJointParents[j] == joint) out.push_back(j);
  return out;
}

// End Site offsets below the leaves, scaled with the skeleton's size.
Vec3 EndSiteOffset(int joint, const Skeleton& skeleton) {
  const double ref = Skeleton::Default().StandingPelvisHeight();
  double s = skeleton.StandingPelvisHeight() / ref;
  if (!std::isfinite(s) || s <= 0) s = 1.0;
  const std::string_view name = kJointNames[joint];
  if (name == "head") return {0, 0.12 * s, 0};
  if (name == "left_foot" || name == "right_foot") return {0, 0, 0.06 * s};
  // Wrists: a hand along the forearm's direction.
  const Vec3& o = skeleton.offset(joint);
  const double n = o.Norm();
  if (n > 1e-9) return o * (0.09 * s / n);
  return {name == "left_wrist" ? 0.09 * s : -0.09 * s, 0, 0};
}

void AppendJoint(int joint, int depth, const Skeleton& skeleton, std::string* out) {
  const std::string indent(depth, '\t');
  const bool root = kJointParents[joint] < 0;
  const Vec3 offset = root ? WorldToBvhAxes() * skeleton.offset(0) : skeleton.offset(joint);
  absl::StrAppendFormat(out, "%s%s %s\n%s{\n", indent, root ? "ROOT" : "JOINT", kJointNames[joint],
                        indent);
  absl::StrAppendFormat(out, "%s\tOFFSET %.6f %.6f %.6f\n", indent, Clean(offset.x),
                        Clean(offset.y), Clean(offset.z));
  absl::StrAppendFormat(out, "%s\tCHANNELS %s\n", indent,
                        root ? "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
                             : "3 Zrotation Xrotation Yrotation");
  const std::vector<int> children = Children(joint);
  for (int c : children) AppendJoint(c, depth + 1, skeleton, out);
  if (children.empty()) {
    const Vec3 e = EndSiteOffset(joint, skeleton);
    absl::StrAppendFormat(out, "%s\tEnd Site\n%s\t{\n%s\t\tOFFSET %.6f %.6f %.6f\n%s\t}\n", indent,
                          indent, indent, Clean(e.x), Clean(e.y), Clean(e.z), indent);
  }
  absl::StrAppendFormat(out, "%s}\n", indent);
}

void DepthFirstOrder(int joint, std::vector<int>* order) {
  order->push_back(joint);
  for (int c : Children(joint)) DepthFirstOrder(c, order);
}

// Shifts each angle by multiples of 360 degrees to be closest to `prev`.
Vec3 Unwrap(Vec3 deg, const Vec3& prev) {
  auto near = [](double a, double p) { return a + 360.0 * std::round((p - a) / 360.0); };
  return {near(deg.x, prev.x), near(deg.y, prev.y), near(deg.z, prev.z)};
}

}  // namespace

Mat3 WorldToBvhAxes() { return RotX(-kPi / 2); }

Vec3 EulerZXYFromMatrix(const Mat3& r) {
  // R = Rz(a) Rx(b) Ry(c): R[2][1] = sin b, R[2][0] = -cos b sin c, R[2][2] = cos b cos c,
  // R[0][1] = -sin a cos b, R[1][1] = cos a cos b.
  const auto& m = r.m;
  const double cb = std::hypot(m[2][0], m[2][2]);
  const double b = std::atan2(m[2][1], cb);
  const double a = cb > 1e-9 ? std::atan2(-m[0][1], m[1][1]) : std::atan2(m[1][0], m[0][0]);
  // Solve c from the residual Ry(c) = Rx(b)^T Rz(a)^T R, exact even at gimbal lock.
  const Mat3 rest = (RotZ(a) * RotX(b)).Transpose() * r;
  const double c = std::atan2(rest.m[0][2], rest.m[0][0]);
  return {b, c, a};
}

Mat3 MatrixFromEulerZXY(const Vec3& angles) {
  return RotZ(angles.z) * RotX(angles.x) * RotY(angles.y);
}

absl::StatusOr<std::string> FormatBvh(const Motion& motion, const Skeleton& skeleton) {
  if (absl::Status s = ValidateMotion(motion); !s.ok()) return s;
  std::string out = "HIERARCHY\n";
  AppendJoint(0, 0, skeleton, &out);
  absl::StrAppendFormat(&out, "MOTION\nFrames: %d\nFrame Time: %.10f\n", motion.num_frames,
                        1.0 / motion.fps);
  std::vector<int> order;
  DepthFirstOrder(0, &order);
  const Mat3 c = WorldToBvhAxes();
  std::vector<Vec3> prev(kNumJoints);
  for (int f = 0; f < motion.num_frames; ++f) {
    const Vec3 root_pos = c * (motion.Translation(f) + skeleton.offset(0));
    absl::StrAppendFormat(&out, "%.6f %.6f %.6f", Clean(root_pos.x), Clean(root_pos.y),
                          Clean(root_pos.z));
    for (int j : order) {
      Mat3 r = AxisAngleToMatrix(motion.Rotation(f, j));
      if (j == 0) r = c * r;
      Vec3 deg = EulerZXYFromMatrix(r) * kDeg;
      if (f > 0) deg = Unwrap(deg, prev[j]);
      prev[j] = deg;
      absl::StrAppendFormat(&out, " %.6f %.6f %.6f", Clean(deg.z), Clean(deg.x), Clean(deg.y));
    }
    out.push_back('\n');
  }
  return out;
}

absl::Status WriteBvh(const std::string& path, const Motion& motion, const Skeleton& skeleton) {
  absl::StatusOr<std::string> text = FormatBvh(motion, skeleton);
  if (!text.ok())
    return absl::Status(text.status().code(), absl::StrCat(path, ": ", text.status().message()));
  return io::WriteFileBytesAtomic(path, *text);
}

// --- Import. ---
namespace {

using Channel = BvhChannel;

class BvhParser {
 public:
  BvhParser(std::string_view text, std::string_view source) : t_(text, source), source_(source) {}

  absl::StatusOr<BvhMotion> Parse() {
    if (absl::Status s = Expect("HIERARCHY"); !s.ok()) return s;
    if (absl::Status s = Expect("ROOT"); !s.ok()) return s;
    if (absl::Status s = ParseJoint(-1); !s.ok()) return s;
    for (int j = 0; j < kNumJoints; ++j)
      if (!seen_[j])
        return Error(absl::StrFormat("the hierarchy lacks SMPL joint '%s'", kJointNames[j]));
    if (absl::Status s = Expect("MOTION"); !s.ok()) return s;
    if (absl::Status s = Expect("Frames:"); !s.ok()) return s;
    int frames = 0;
    if (absl::Status s = NextInt(&frames); !s.ok()) return s;
    if (absl::Status s = Expect("Frame"); !s.ok()) return s;
    if (absl::Status s = Expect("Time:"); !s.ok()) return s;
    double frame_time = 0;
    if (absl::Status s = NextNumber(&frame_time); !s.ok()) return s;
    if (!(frame_time > 0)) return Error(absl::StrFormat("Frame Time %g must be > 0", frame_time));
    if (frames <= 0) return Error(absl::StrFormat("Frames: %d; need at least one frame", frames));
    return ReadFrames(frames, frame_time);
  }

 private:
  struct JointDef {
    int smpl = 0;
    Vec3 offset;
    std::vector<Channel> channels;
  };

  absl::Status Error(std::string_view what) const { return t_.Error(what); }
  bool AtEnd() const { return t_.AtEnd(); }
  std::string_view Peek() const { return t_.Peek(); }
  absl::Status Expect(std::string_view word) { return t_.Expect(word); }
  absl::Status NextNumber(double* out) { return t_.NextNumber(out); }
  absl::Status NextInt(int* out) { return t_.NextInt(out); }
  absl::Status NextVec3(Vec3* v) { return t_.NextVec3(v); }

  absl::Status ParseJoint(int parent) {
    const std::string name(Peek());
    if (AtEnd()) return Error("unexpected end of file, expected a joint name");
    absl::StatusOr<int> smpl = JointIndex(name);
    if (!smpl.ok()) return Error(std::string(smpl.status().message()));
    const int j = *smpl;
    if (seen_[j]) return Error(absl::StrFormat("joint '%s' appears twice", name));
    if (kJointParents[j] != parent) {
      const int want = kJointParents[j];
      return Error(absl::StrFormat(
          "joint '%s' is under '%s' but the SMPL topology puts it under '%s'", name,
          parent < 0 ? "(root)" : kJointNames[parent], want < 0 ? "(root)" : kJointNames[want]));
    }
    seen_[j] = true;
    t_.Skip();
    if (absl::Status s = Expect("{"); !s.ok()) return s;
    JointDef def;
    def.smpl = j;
    const size_t index = joints_.size();
    joints_.push_back(def);
    bool have_offset = false;
    while (true) {
      if (AtEnd()) return Error(absl::StrFormat("unexpected end of file inside joint '%s'", name));
      const std::string_view word = Peek();
      if (word == "}") {
        t_.Skip();
        break;
      }
      if (word == "OFFSET") {
        t_.Skip();
        if (absl::Status s = NextVec3(&joints_[index].offset); !s.ok()) return s;
        have_offset = true;
      } else if (word == "CHANNELS") {
        t_.Skip();
        if (absl::Status s = ParseChannels(name, parent < 0, &joints_[index].channels); !s.ok())
          return s;
      } else if (word == "JOINT") {
        t_.Skip();
        if (absl::Status s = ParseJoint(j); !s.ok()) return s;
      } else if (word == "End") {
        t_.Skip();
        Vec3 ignored;
        for (const char* w : {"Site", "{", "OFFSET"})
          if (absl::Status s = Expect(w); !s.ok()) return s;
        if (absl::Status s = NextVec3(&ignored); !s.ok()) return s;
        if (absl::Status s = Expect("}"); !s.ok()) return s;
      } else {
        return Error(absl::StrFormat("unexpected '%s' in joint '%s'", word, name));
      }
    }
    if (!have_offset) return Error(absl::StrFormat("joint '%s' has no OFFSET", name));
    return absl::OkStatus();
  }

  absl::Status ParseChannels(const std::string& name, bool root, std::vector<Channel>* out) {
    int n = 0;
    if (absl::Status s = NextInt(&n); !s.ok()) return s;
    if (n < 0 || n > 6) return Error(absl::StrFormat("joint '%s' has %d channels", name, n));
    for (int k = 0; k < n; ++k) {
      const std::string_view c = Peek();
      Channel ch;
      if (!BvhTokens::ParseChannel(c, &ch))
        return Error(absl::StrFormat("joint '%s': unknown channel '%s'", name, c));
      if (!root && ch <= Channel::kZpos)
        return Error(absl::StrFormat(
            "joint '%s' has position channels; only the root may translate", name));
      out->push_back(ch);
      t_.Skip();
    }
    return absl::OkStatus();
  }

  absl::StatusOr<BvhMotion> ReadFrames(int frames, double frame_time) {
    size_t per_frame = 0;
    for (const JointDef& d : joints_) per_frame += d.channels.size();
    // Without channels no value bounds `frames`: "Frames: 2000000000" would
    // allocate the whole motion up front.
    if (per_frame == 0) return Error("the hierarchy has no CHANNELS (no motion data)");
    const size_t want = static_cast<size_t>(frames) * per_frame;
    const size_t have = t_.remaining();
    if (have != want)
      return Error(absl::StrFormat(
          "motion data has %d values, expected %d frames x %d channels = %d", have, frames,
          per_frame, want));
    const Mat3 c = WorldToBvhAxes();
    std::array<Vec3, kNumJoints> offsets{};
    for (const JointDef& d : joints_) offsets[d.smpl] = d.offset;
    offsets[0] = c.Transpose() * joints_[0].offset;  // root OFFSET is in BVH axes
    double fps = 1.0 / frame_time;
    if (std::abs(fps - std::round(fps)) < 1e-7 * fps) fps = std::round(fps);
    Motion m = Motion::Zeros(frames, fps);
    for (int f = 0; f < frames; ++f) {
      for (const JointDef& d : joints_) {
        Mat3 r;
        Vec3 pos = d.offset;
        for (Channel ch : d.channels) {
          double v = 0;
          if (absl::Status s = NextNumber(&v); !s.ok()) return s;
          switch (ch) {
            case Channel::kXpos: pos.x = v; break;
            case Channel::kYpos: pos.y = v; break;
            case Channel::kZpos: pos.z = v; break;
            case Channel::kXrot: r = r * RotX(v / kDeg); break;
            case Channel::kYrot: r = r * RotY(v / kDeg); break;
            case Channel::kZrot: r = r * RotZ(v / kDeg); break;
          }
        }
        if (d.smpl == 0) {
          r = c.Transpose() * r;
          m.SetTranslation(f, c.Transpose() * pos - offsets[0]);
        }
        m.SetRotation(f, d.smpl, MatrixToAxisAngle(r));
      }
    }
    // Finite values can still overflow (position minus offset) or give an
    // infinite frame rate (a denormal Frame Time).
    if (absl::Status s = ValidateMotion(m); !s.ok()) return Error(std::string(s.message()));
    absl::StatusOr<Skeleton> skeleton =
        Skeleton::FromOffsets(offsets, "bvh:" + std::string(source_));
    if (!skeleton.ok()) return skeleton.status();
    return BvhMotion{std::move(m), *std::move(skeleton)};
  }

  BvhTokens t_;
  std::string_view source_;
  std::vector<JointDef> joints_;  // in file (depth-first) order
  std::array<bool, kNumJoints> seen_{};
};

}  // namespace

absl::StatusOr<BvhMotion> ParseBvh(std::string_view text, std::string_view source) {
  return BvhParser(text, source).Parse();
}

absl::StatusOr<BvhMotion> ReadBvh(const std::string& path) {
  absl::StatusOr<std::string> text = io::ReadFileBytes(path);
  if (!text.ok()) return text.status();
  return ParseBvh(*text, path);
}

}  // namespace motionedit::motion
