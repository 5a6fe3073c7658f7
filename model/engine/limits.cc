#include "model/engine/limits.h"

#include <cmath>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/str_format.h"
#include "model/diffusion/sampler_names.h"

namespace motionedit::engine {
namespace {

absl::Status Invalid(const std::string& msg) { return absl::InvalidArgumentError(msg); }

}  // namespace

bool NeedsSourceFrames(const EditRequest& r) {
  return r.strength < 1 || !r.locked_joints.empty() || !r.locked_frames.empty();
}

absl::Status ValidateRequest(const EditRequest& r, const Limits& limits) {
  if (absl::Status s = motion::ValidateFeatures(r.source); !s.ok()) return Invalid(absl::StrFormat("source: %s", s.message()));
  if (std::abs(r.source.fps - kModelFps) > 1e-6)
    return Invalid(absl::StrFormat("source is at %g fps; the engine takes features at %g fps (resample first)",
                                   r.source.fps, kModelFps));
  if (r.source.num_frames > limits.max_frames)
    return Invalid(absl::StrFormat("source has %d frames at the model's %g fps; at most %d", r.source.num_frames,
                                   kModelFps, limits.max_frames));
  if (r.target_frames < 0 || r.target_frames > limits.max_frames)
    return Invalid(absl::StrFormat("target_frames %d is out of range [0, %d] (0 = as the source)", r.target_frames,
                                   limits.max_frames));
  if (absl::StripAsciiWhitespace(r.instruction).empty()) return Invalid("instruction is empty");
  if (static_cast<int>(r.instruction.size()) > limits.max_instruction_bytes)
    return Invalid(absl::StrFormat("instruction has %d bytes; at most %d", r.instruction.size(),
                                   limits.max_instruction_bytes));
  if (!r.sampler.empty() && !diffusion::CanonicalSamplerName(r.sampler).ok())  // empty = ddpm
    return Invalid(absl::StrFormat("sampling.sampler '%s' is not one of %s (or their aliases)", r.sampler,
                                   diffusion::SamplerNameList()));
  if (r.steps < 0 || r.steps > limits.max_steps)
    return Invalid(absl::StrFormat("sampling.steps %d is out of range [0, %d] (0 = the sampler's default)", r.steps,
                                   limits.max_steps));
  if (!std::isfinite(r.eta) || r.eta < 0) return Invalid("sampling.eta must be finite and >= 0");
  for (double g : {r.guidance_text, r.guidance_motion})
    if (!std::isfinite(g) || g > 100)
      return Invalid(absl::StrFormat("sampling: guidance scale %g is out of range (at most 100; < 0 = the model's default)", g));
  if (!(r.strength > 0 && r.strength <= 1))
    return Invalid(absl::StrFormat("controls.strength %g must be in (0, 1]", r.strength));
  if (r.preview_every < 0) return Invalid("preview_every must be >= 0");
  if (!std::isfinite(r.output_fps) || r.output_fps < 0 || r.output_fps > 1000)
    return Invalid(absl::StrFormat("output_fps %g is out of range [0, 1000] (0 = the source's)", r.output_fps));
  if (r.output_frames < 0 || r.output_frames > 100000)
    return Invalid(absl::StrFormat("output frames %d are out of range [0, 100000]", r.output_frames));
  if (NeedsSourceFrames(r) && r.target_frames != 0 && r.target_frames != r.source.num_frames)
    return Invalid("controls: strength < 1 and locks need target_frames equal to the source's frames (or 0)");
  for (int j : r.locked_joints)
    if (j < 0 || j >= motion::kNumJoints)
      return Invalid(absl::StrFormat("controls.locked_joints: joint %d is out of range [0, %d]", j, motion::kNumJoints - 1));
  for (int f : r.locked_frames)
    if (f < 0 || f >= r.source.num_frames)
      return Invalid(absl::StrFormat("controls.locked_frames: frame %d is out of range [0, %d)", f, r.source.num_frames));
  return absl::OkStatus();
}

}  // namespace motionedit::engine
