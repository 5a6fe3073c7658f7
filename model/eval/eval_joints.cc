#include "model/eval/eval_joints.h"

#include <algorithm>

#include "model/motion/kinematics.h"
#include "model/motion/rotation.h"

namespace motionedit::eval {

absl::StatusOr<EvalJoints> ComputeEvalJoints(const motion::Features& features) {
  auto decoded = motion::DecodeFeatures(features);
  if (!decoded.ok()) return decoded.status();
  auto world = motion::ForwardKinematics(motion::Skeleton::Default(), *decoded);
  if (!world.ok()) return world.status();
  EvalJoints out;
  out.num_frames = decoded->num_frames;
  out.xyz.resize(world->size() * 2);
  for (int f = 0; f < out.num_frames; ++f) {
    const double* w = &(*world)[static_cast<size_t>(f) * motion::kNumJoints * 3];
    double* o = &out.xyz[static_cast<size_t>(f) * kNumEvalPoints * 3];
    std::copy(w, w + motion::kNumJoints * 3, o + kWorldPoint0 * 3);
    const motion::Mat3 unturn =
        motion::RotZ(-motion::HeadingOf(motion::AxisAngleToMatrix(decoded->Rotation(f, 0))));
    const motion::Vec3 root{w[0], w[1], w[2]};
    o[0] = w[0], o[1] = w[1], o[2] = w[2];
    for (int j = 1; j < motion::kNumJoints; ++j) {
      const motion::Vec3 local = unturn * (motion::Vec3{w[3 * j], w[3 * j + 1], w[3 * j + 2]} - root);
      o[3 * j] = local.x, o[3 * j + 1] = local.y, o[3 * j + 2] = local.z;
    }
  }
  return out;
}

}  // namespace motionedit::eval
