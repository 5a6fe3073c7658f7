// Internal to the edit operators (edit_operator.h): one function per family
// group, and the checks they share. Not part of the library's interface.
#ifndef MOTIONEDIT_MODEL_DATA_OPS_OPS_INTERNAL_H_
#define MOTIONEDIT_MODEL_DATA_OPS_OPS_INTERNAL_H_

#include <array>
#include <string>

#include "absl/status/statusor.h"
#include "model/data/ops/edit_operator.h"
#include "model/data/ops/posed.h"

namespace motionedit::data::ops {

// The operators' view of their input: the window as a motion, and the rest.
struct OpContext {
  const motion::Motion& clip;
  int start, frames;
  const motion::Skeleton& skeleton;
  int max_frames;
  bool same_length_tempo = false;  // OperatorInput::same_length_tempo
  bool loop_tempo = false;         // OperatorInput::loop_tempo
  bool lower_to_hang = false;      // OperatorInput::lower_to_hang
  motion::Motion Window() const;
};

absl::Status NotApplicable(const std::string& family, const std::string& why);
// Frames [from, from + count) of a clip (in range: the caller checks).
motion::Motion Frames(const motion::Motion& clip, int from, int count);

// loop_extend.cc
// How closely, radians per joint (mean over a few frames), a clip's tail must
// repeat an earlier cycle for FramesLooped to continue it.
constexpr double kLoopTolerance = 0.06;
// `count` frames of `clip` from `from`. Where the clip ends first, its last
// cycle repeats: the period is the lag at which the tail matches itself best,
// and each repeat is placed by the yaw and ground offset the cycle makes, so a
// walk walks on (and a curving walk curves on). FailedPrecondition when the
// tail repeats no cycle within kLoopTolerance.
absl::StatusOr<motion::Motion> FramesLooped(const motion::Motion& clip, int from, int count);

// arm_ops.cc
absl::StatusOr<OperatorResult> RaiseOrLowerArm(const OpContext& c, bool raise, Rng& rng);
// Both sides' edits from one window and the same draws (ApplySidePair).
absl::StatusOr<std::array<OperatorResult, 2>> RaiseOrLowerArmPair(const OpContext& c, bool raise, Rng& rng);
absl::StatusOr<OperatorResult> ArmsWider(const OpContext& c, Rng& rng);
absl::StatusOr<OperatorResult> KeepArmsStill(const OpContext& c, Rng& rng);
absl::StatusOr<OperatorResult> OtherSide(const OpContext& c, Rng& rng);
// tempo_ops.cc
absl::StatusOr<OperatorResult> Tempo(const OpContext& c, bool faster, Rng& rng);
absl::StatusOr<OperatorResult> Shift(const OpContext& c, bool earlier, Rng& rng);
// leg_ops.cc
absl::StatusOr<OperatorResult> Steps(const OpContext& c, bool bigger, Rng& rng);
absl::StatusOr<OperatorResult> Squat(const OpContext& c, bool deeper, Rng& rng);
absl::StatusOr<OperatorResult> JumpHigher(const OpContext& c, Rng& rng);
absl::StatusOr<OperatorResult> KickHigher(const OpContext& c, Rng& rng);
// trunk_ops.cc
absl::StatusOr<OperatorResult> Turn(const OpContext& c, bool left, Rng& rng);
absl::StatusOr<OperatorResult> Lean(const OpContext& c, bool forward, Rng& rng);

// Arm elevation at a frame: the angle, radians, between the upper arm and the
// torso's down axis (0 hanging, pi/2 level, pi straight up).
double ArmElevation(const PosedMotion& m, int frame, int side);
// Trunk pitch at a frame: how far, radians, the chest's up axis leans forward
// of the pelvis's heading (positive forward).
double TrunkPitch(const PosedMotion& m, int frame);
// A time window covering most of n frames: the whole clip (held from the
// first frame) or a segment with ramps, as drawn.
std::vector<double> DrawEnvelope(int n, double fps, Rng& rng);

// Checks a target against joint limits, relative to the source (a joint may
// reach as far as the source already did), and that its feet do not go
// through the source's floor.
absl::Status CheckPlausible(const std::string& family, const motion::Motion& source, const motion::Motion& target,
                            const motion::Skeleton& skeleton);

}  // namespace motionedit::data::ops

#endif  // MOTIONEDIT_MODEL_DATA_OPS_OPS_INTERNAL_H_
