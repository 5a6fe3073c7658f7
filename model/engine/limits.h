// What an edit request may ask for, and the one validator that checks it.
// Limits are configured once (the server's flags fill EngineOptions::limits);
// the engine narrows them to its model (max_frames, the schedule's timesteps)
// and reports the result (EditEngine::limits()). ValidateRequest is called
// once at the server's edge, after the wire conversion, and again by
// Engine::Add for direct callers; its messages name the API field
// (docs/api.md). No LibTorch. Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_ENGINE_LIMITS_H_
#define MOTIONEDIT_MODEL_ENGINE_LIMITS_H_

#include "absl/status/status.h"
#include "model/engine/edit_request.h"

namespace motionedit::engine {

// The frame rate the model works at (MotionFix): sources arrive resampled.
inline constexpr double kModelFps = 30.0;

struct Limits {
  int max_frames = 300;  // source and target, at the model's rate
  int max_steps = 1000;  // a request's denoising steps
  int max_instruction_bytes = 512;
};

// Whether the request's controls need the edit on the source's frames:
// strength < 1 (SDEdit starts from the noised source) or locks.
bool NeedsSourceFrames(const EditRequest& request);

// OK, or InvalidArgument naming the field and the allowed range.
absl::Status ValidateRequest(const EditRequest& request, const Limits& limits);

}  // namespace motionedit::engine

#endif  // MOTIONEDIT_MODEL_ENGINE_LIMITS_H_
