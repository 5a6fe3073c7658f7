// Conversions between the motion library's types and the wire messages of
// motionedit.v1, for clients: a Motion or a features array into the request's
// source, a result back into a Motion, and files by extension (.npz AMASS,
// .npy features, .bvh) in and out. No LibTorch, no gRPC channel.
// Pure functions apart from the named files; thread-safe.
#ifndef MOTIONEDIT_CLIENT_MOTION_PROTO_H_
#define MOTIONEDIT_CLIENT_MOTION_PROTO_H_

#include <string>

#include "absl/status/statusor.h"
#include "model/motion/features.h"
#include "model/motion/motion.h"
#include "motionedit/v1/motionedit.pb.h"

namespace motionedit::client {

v1::Motion MotionToProto(const motion::Motion& motion);
v1::Motion FeaturesToProto(const motion::Features& features, double fps);
// poses + trans of a message (the result's motion); InvalidArgument naming the
// field when sizes disagree.
absl::StatusOr<motion::Motion> MotionFromProto(const v1::Motion& message);

// A source read from a file: .npz and .bvh as poses + trans at their own
// frame rate; .npy features as features at `features_fps`.
absl::StatusOr<v1::Motion> ReadSource(const std::string& path, double features_fps = 30.0);
// Writes a result by extension: .npz (poses, trans, joints, mocap_framerate),
// .npy (the edited features), .bvh (default skeleton).
absl::Status WriteResult(const std::string& path, const v1::EditResult& result);

}  // namespace motionedit::client

#endif  // MOTIONEDIT_CLIENT_MOTION_PROTO_H_
