#include "model/motion/bvh_rig.h"

#include <cmath>

#include "absl/strings/str_format.h"

namespace motionedit::motion {
namespace {

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
constexpr int kMaxJoints = 4096;

class RigParser {
 public:
  RigParser(std::string_view text, std::string_view source) : t_(text, source) {}

  absl::StatusOr<BvhRig> Parse() {
    for (const char* w : {"HIERARCHY", "ROOT"})
      if (absl::Status s = t_.Expect(w); !s.ok()) return s;
    if (absl::Status s = ParseJoint(-1); !s.ok()) return s;
    for (const char* w : {"MOTION", "Frames:"})
      if (absl::Status s = t_.Expect(w); !s.ok()) return s;
    int frames = 0;
    if (absl::Status s = t_.NextInt(&frames); !s.ok()) return s;
    for (const char* w : {"Frame", "Time:"})
      if (absl::Status s = t_.Expect(w); !s.ok()) return s;
    double frame_time = 0;
    if (absl::Status s = t_.NextNumber(&frame_time); !s.ok()) return s;
    if (!(frame_time > 0)) return t_.Error(absl::StrFormat("Frame Time %g must be > 0", frame_time));
    if (frames <= 0) return t_.Error(absl::StrFormat("Frames: %d; need at least one frame", frames));
    size_t per_frame = 0;
    for (const BvhRig::Joint& j : rig_.joints) per_frame += j.channels.size();
    if (per_frame == 0) return t_.Error("the hierarchy has no CHANNELS (no motion data)");
    const size_t want = static_cast<size_t>(frames) * per_frame;
    if (t_.remaining() != want)
      return t_.Error(absl::StrFormat("motion data has %d values, expected %d frames x %d channels = %d",
                                      t_.remaining(), frames, per_frame, want));
    rig_.values.resize(want);
    for (double& v : rig_.values)
      if (absl::Status s = t_.NextNumber(&v); !s.ok()) return s;
    rig_.num_frames = frames;
    rig_.fps = 1.0 / frame_time;
    if (std::abs(rig_.fps - std::round(rig_.fps)) < 1e-7 * rig_.fps) rig_.fps = std::round(rig_.fps);
    if (!std::isfinite(rig_.fps)) return t_.Error(absl::StrFormat("Frame Time %g is too small", frame_time));
    return std::move(rig_);
  }

 private:
  absl::Status ParseJoint(int parent) {
    if (t_.AtEnd()) return t_.Error("unexpected end of file, expected a joint name");
    if (rig_.joints.size() >= kMaxJoints) return t_.Error(absl::StrFormat("more than %d joints", kMaxJoints));
    const std::string name(t_.Peek());
    if (rig_.Find(name) >= 0) return t_.Error(absl::StrFormat("joint '%s' appears twice", name));
    t_.Skip();
    if (absl::Status s = t_.Expect("{"); !s.ok()) return s;
    const int index = static_cast<int>(rig_.joints.size());
    rig_.joints.push_back({name, parent, {}, {}, false});
    bool have_offset = false;
    while (true) {
      if (t_.AtEnd()) return t_.Error(absl::StrFormat("unexpected end of file inside joint '%s'", name));
      const std::string_view word = t_.Peek();
      t_.Skip();
      if (word == "}") break;
      if (word == "OFFSET") {
        if (absl::Status s = t_.NextVec3(&rig_.joints[index].offset); !s.ok()) return s;
        have_offset = true;
      } else if (word == "CHANNELS") {
        int n = 0;
        if (absl::Status s = t_.NextInt(&n); !s.ok()) return s;
        if (n < 0 || n > 6) return t_.Error(absl::StrFormat("joint '%s' has %d channels", name, n));
        for (int k = 0; k < n; ++k) {
          BvhChannel ch;
          if (!BvhTokens::ParseChannel(t_.Peek(), &ch))
            return t_.Error(absl::StrFormat("joint '%s': unknown channel '%s'", name, t_.Peek()));
          rig_.joints[index].channels.push_back(ch);
          t_.Skip();
        }
      } else if (word == "JOINT") {
        if (absl::Status s = ParseJoint(index); !s.ok()) return s;
      } else if (word == "End") {
        BvhRig::Joint end{name + "/End", index, {}, {}, true};
        for (const char* w : {"Site", "{", "OFFSET"})
          if (absl::Status s = t_.Expect(w); !s.ok()) return s;
        if (absl::Status s = t_.NextVec3(&end.offset); !s.ok()) return s;
        if (absl::Status s = t_.Expect("}"); !s.ok()) return s;
        if (rig_.Find(end.name) < 0) rig_.joints.push_back(std::move(end));
      } else {
        return t_.Error(absl::StrFormat("unexpected '%s' in joint '%s'", word, name));
      }
    }
    if (!have_offset) return t_.Error(absl::StrFormat("joint '%s' has no OFFSET", name));
    return absl::OkStatus();
  }

  BvhTokens t_;
  BvhRig rig_;
};

}  // namespace

int BvhRig::Find(std::string_view name) const {
  for (size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == name) return static_cast<int>(j);
  return -1;
}

std::vector<Vec3> BvhRig::WorldPositions() const {
  const size_t nj = joints.size();
  size_t per_frame = 0;
  for (const Joint& j : joints) per_frame += j.channels.size();
  std::vector<Vec3> out(static_cast<size_t>(num_frames) * nj);
  std::vector<Mat3> world(nj);
  for (int f = 0; f < num_frames; ++f) {
    const double* v = values.data() + static_cast<size_t>(f) * per_frame;
    for (size_t j = 0; j < nj; ++j) {
      const Joint& joint = joints[j];
      Vec3 local = joint.offset;
      Mat3 r;
      for (BvhChannel ch : joint.channels) {
        const double x = *v++;
        switch (ch) {
          case BvhChannel::kXpos: local.x = x; break;
          case BvhChannel::kYpos: local.y = x; break;
          case BvhChannel::kZpos: local.z = x; break;
          case BvhChannel::kXrot: r = r * RotX(x * kRadPerDeg); break;
          case BvhChannel::kYrot: r = r * RotY(x * kRadPerDeg); break;
          case BvhChannel::kZrot: r = r * RotZ(x * kRadPerDeg); break;
        }
      }
      Vec3& p = out[static_cast<size_t>(f) * nj + j];
      if (joint.parent < 0) {
        world[j] = r;
        p = local;
      } else {
        world[j] = world[joint.parent] * r;
        p = out[static_cast<size_t>(f) * nj + joint.parent] + world[joint.parent] * local;
      }
    }
  }
  return out;
}

absl::StatusOr<BvhRig> ParseBvhRig(std::string_view text, std::string_view source) {
  return RigParser(text, source).Parse();
}

}  // namespace motionedit::motion
