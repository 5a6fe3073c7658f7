// The server's edge: wire messages (motionedit.v1) to the engine's native
// types and back, once per request. FromProto checks only the wire's shape
// (sizes, finite values, the wire's "0 = default" conventions), naming the
// field (INVALID_ARGUMENT "source.poses: ..."); what a request may ask for is
// engine::ValidateRequest's (model/engine/limits.h), called next. Sources at
// another frame rate are resampled to the model's (engine::kModelFps); poses
// + trans are encoded to features with the default skeleton and the result
// is placed where the source stands.
// Pure functions; thread-safe.
#ifndef MOTIONEDIT_SERVER_CONVERT_H_
#define MOTIONEDIT_SERVER_CONVERT_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "model/engine/edit_request.h"
#include "model/engine/limits.h"
#include "motionedit/v1/motionedit.pb.h"
#include "server/job.h"

namespace motionedit::server {

// A fresh random request id ("req-" + 16 hex digits) for requests that send
// none. Thread-safe.
std::string NewRequestId();
// The seed of a request that asks for seed 0: FNV-1a of its id (portable:
// the same id gives the same seed on every build and machine).
uint64_t SeedFromRequestId(const std::string& id);

// `limits.max_frames` bounds the source before it is decoded or resampled;
// an empty sampler becomes `default_sampler`.
absl::StatusOr<engine::EditRequest> FromProto(const v1::EditRequest& request, const engine::Limits& limits,
                                              const std::string& default_sampler);

// The result message: features at the model's rate; the motion (poses,
// trans) and joints at `output_fps` in `output_frames` frames (0 = the
// model's rate; frames 0 = the same time span at that rate).
v1::EditResult ToProto(const engine::EditResult& result, double output_fps = 0, int output_frames = 0);
// One event of a job's stream (previews through codec::FeaturesToProto).
// `request` is the job's: its id and where the result goes back (output_fps,
// output_frames).
v1::EditEvent ToProto(const JobEvent& event, const engine::EditRequest& request);

}  // namespace motionedit::server

#endif  // MOTIONEDIT_SERVER_CONVERT_H_
