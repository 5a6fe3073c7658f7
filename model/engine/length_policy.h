// The length of an edit whose request leaves target_frames at 0, for a model
// with a length head (ModelConfig::lambda_length): the source's length,
// unless the head asks for a length that differs from it by more than
// kLengthPolicyMinRatio either way (a tempo instruction: "walk faster" plays
// the same walk in fewer frames). Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_ENGINE_LENGTH_POLICY_H_
#define MOTIONEDIT_MODEL_ENGINE_LENGTH_POLICY_H_

#include <cstdint>

namespace motionedit::engine {

// Below this ratio (or above its inverse) the source's length is kept: the
// head's answer for an edit that does not change the tempo is near 1, and a
// few frames more or less would only resample the source for nothing.
inline constexpr double kLengthPolicyMinRatio = 1.15;
// The shortest length the policy picks (the synthesiser's shortest tempo
// target).
inline constexpr int64_t kLengthPolicyMinFrames = 12;

// log_ratio: the head's log(target frames / source frames). Returns
// source_frames, or source_frames * exp(log_ratio) rounded and clamped to
// [min(kLengthPolicyMinFrames, source_frames), max_frames]. A non-finite
// log_ratio keeps the source's length.
int64_t PolicyTargetFrames(double log_ratio, int64_t source_frames, int64_t max_frames);

}  // namespace motionedit::engine

#endif  // MOTIONEDIT_MODEL_ENGINE_LENGTH_POLICY_H_
