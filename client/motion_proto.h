// Motion files for clients: a request's source read from a file and a result
// written to one, by extension (.npz AMASS, .npy features, .bvh). The
// conversions themselves are the wire codec (proto/codec/motion_codec.h),
// which the server links too; they are named here as well. No LibTorch, no
// gRPC channel.
// Pure functions apart from the named files; thread-safe.
#ifndef MOTIONEDIT_CLIENT_MOTION_PROTO_H_
#define MOTIONEDIT_CLIENT_MOTION_PROTO_H_

#include <string>

#include "absl/status/statusor.h"
#include "model/motion/features.h"
#include "model/motion/motion.h"
#include "motionedit/v1/motionedit.pb.h"
#include "proto/codec/motion_codec.h"

namespace motionedit::client {

using codec::FeaturesToProto;
using codec::MotionFromProto;
using codec::MotionToProto;

// A source read from a file: .npz and .bvh as poses + trans at their own
// frame rate (BVH of another rig retargeted, with `joint_map` when its names
// are not recognised); .npy features as features at `features_fps`.
absl::StatusOr<v1::Motion> ReadSource(const std::string& path, double features_fps = 30.0,
                                      const std::string& joint_map = "");
// Writes a result by extension: .npz (poses, trans, joints, mocap_framerate),
// .npy (the edited features), .bvh (default skeleton).
absl::Status WriteResult(const std::string& path, const v1::EditResult& result);

}  // namespace motionedit::client

#endif  // MOTIONEDIT_CLIENT_MOTION_PROTO_H_
