// User-grade judgement of one edit (docs/evaluation.md "Probes"): given what
// was asked (an intent and a side) and the source and edited motions, whether
// a user would call the edit done — the asked change at the size a person
// notices, and what was not asked for kept.
//
// Thresholds: an arm raise or lowering moves that wrist's height (75th
// percentile over frames, relative to the pelvis) by >= 0.20 m with the other
// wrist within 0.15 m; tempo 1.2x faster / 0.83x slower in ground speed (or,
// in place, in joint speed); steps 1.2x / 0.83x the ground covered; turns
// >= 30 degrees the right way; a squat 5 cm deeper or shallower at its bottom,
// with the pelvis still above the feet there (since session 37);
// a lean 15 degrees more forward; still arms move at most half as much. An
// edit that does not ask for tempo, steps or a turn keeps the pelvis travel
// within 0.8-1.25x the source's (or within 0.3 m, in place) and the heading
// within 15 degrees; a turn keeps the travel too.
//
// Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_EVAL_PROBE_JUDGE_H_
#define MOTIONEDIT_MODEL_EVAL_PROBE_JUDGE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "model/motion/motion.h"

namespace motionedit::eval {

enum class ProbeIntent {
  kRaiseArm, kLowerArm, kWaveHigher, kFaster, kSlower, kBiggerSteps, kSmallerSteps, kTurnLeft, kTurnRight,
  kSquatDeeper, kSquatShallower, kLeanForward, kKeepArmsStill,
};

// "raise_arm", ... as in probe case files; InvalidArgument listing them.
absl::StatusOr<ProbeIntent> ParseProbeIntent(const std::string& name);
const char* ProbeIntentName(ProbeIntent intent);
// Whether the intent names a side (arm intents).
bool IntentHasSide(ProbeIntent intent);
// Whether an edit asked for `b` answers a probe of `a` in the opposite way
// (raise vs lower, left vs right, faster vs slower, ...): such an edit must
// not pass a's check.
bool Contrasts(ProbeIntent a, int side_a, ProbeIntent b, int side_b);

struct Judgement {
  bool pass = false;
  double value = 0;    // the asked-for measure's change (metres, degrees or a ratio)
  std::string detail;  // what was measured, and which condition failed
};

// side: 0 left, 1 right (ignored where the intent has none). Both motions on
// the default skeleton, any frame rates.
absl::StatusOr<Judgement> JudgeEdit(ProbeIntent intent, int side, const motion::Motion& source,
                                    const motion::Motion& edited);

}  // namespace motionedit::eval

#endif  // MOTIONEDIT_MODEL_EVAL_PROBE_JUDGE_H_
