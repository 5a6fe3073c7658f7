// The server's edge: wire messages (motionedit.v1) to the engine's native
// types and back, once per request. Validation names the offending field
// (INVALID_ARGUMENT "source.poses: ..."). Sources at another frame rate are
// resampled to the model's (engine::kModelFps); poses + trans are encoded to
// features with the default skeleton and the result is placed where the
// source stands.
// Pure functions; thread-safe.
#ifndef MOTIONEDIT_SERVER_CONVERT_H_
#define MOTIONEDIT_SERVER_CONVERT_H_

#include <string>

#include "absl/status/statusor.h"
#include "model/engine/edit_request.h"
#include "motionedit/v1/motionedit.pb.h"

namespace motionedit::server {

struct EdgeLimits {
  int max_frames = 300;             // source and target, at the model's rate
  int max_steps = 1000;
  int max_instruction_bytes = 512;
  std::string default_sampler = "ddpm";
};

absl::StatusOr<engine::EditRequest> FromProto(const v1::EditRequest& request, const EdgeLimits& limits);

// The result message (motion at the model's rate: poses, trans and features).
// Previews use client::FeaturesToProto (client/motion_proto.h).
v1::EditResult ToProto(const engine::EditResult& result);

}  // namespace motionedit::server

#endif  // MOTIONEDIT_SERVER_CONVERT_H_
