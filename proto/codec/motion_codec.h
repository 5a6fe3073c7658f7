// The wire codec of motionedit.v1 motions, shared by the server and the
// client: the motion library's Motion (poses + trans) and Features to and from
// v1::Motion. Shape checks only; what a request may ask for is the engine's
// validator (model/engine/limits.h). No LibTorch, no gRPC channel.
// Pure functions; thread-safe.
#ifndef MOTIONEDIT_PROTO_CODEC_MOTION_CODEC_H_
#define MOTIONEDIT_PROTO_CODEC_MOTION_CODEC_H_

#include "absl/status/statusor.h"
#include "model/motion/features.h"
#include "model/motion/motion.h"
#include "motionedit/v1/motionedit.pb.h"

namespace motionedit::codec {

v1::Motion MotionToProto(const motion::Motion& motion);
v1::Motion FeaturesToProto(const motion::Features& features, double fps);
// poses + trans of a message (a result's motion); InvalidArgument naming the
// field when sizes disagree.
absl::StatusOr<motion::Motion> MotionFromProto(const v1::Motion& message);

}  // namespace motionedit::codec

#endif  // MOTIONEDIT_PROTO_CODEC_MOTION_CODEC_H_
