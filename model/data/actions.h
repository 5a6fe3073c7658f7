// Procedural base actions of the synthetic edit dataset. An action is a
// parametric program (tempo, amplitude, side, timing, heading, step length, ...)
// evaluated per frame into local rotations and a root trajectory, with the feet
// kept on the floor by forward kinematics. Per-subject style (posture, arm
// carriage, small idiosyncratic oscillations) is shared by a source and its
// edited target. Pure functions of their arguments; thread-safe.
#ifndef MOTIONEDIT_MODEL_DATA_ACTIONS_H_
#define MOTIONEDIT_MODEL_DATA_ACTIONS_H_

#include <array>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "model/data/body_pose.h"
#include "model/data/rng.h"
#include "model/motion/motion.h"
#include "model/motion/skeleton.h"

namespace motionedit::data {

enum class Action {
  kWalk, kJog, kStand, kWave, kRaiseArms, kSquat, kJump, kKick, kPunch,
  kTurnInPlace, kSideStep, kBow, kArmCircles,
};
inline constexpr int kNumActions = 13;
const char* ActionName(Action a);
const std::vector<Action>& AllActions();

// Per-subject style: shared by a source and its target.
struct Style {
  double arm_hang = 0.15;     // arm elevation at rest (rad)
  double elbow_rest = 0.25;   // elbow flexion at rest
  double posture = 0.03;      // habitual forward lean of the spine
  double bounce = 1.0;        // scale of vertical/secondary motion
  double stance_width = 0.05; // hip abduction when standing
  // Small idiosyncratic oscillations per joint and axis: amplitude, frequency, phase.
  std::array<std::array<double, 3>, motion::kNumJoints> wobble_amp{};
  std::array<std::array<double, 3>, motion::kNumJoints> wobble_freq{};
  std::array<std::array<double, 3>, motion::kNumJoints> wobble_phase{};
  // Pose variety (AddPoseVariety; every default is the original generator's
  // carriage, so a style without variety synthesises what it always did).
  // Without it some joint axes never move (an upper arm's twist, a spine bent
  // at one joint), and motions written elsewhere, which do move them, lie far
  // outside the training features (docs/dataset.md "Pose variety").
  double swing_twist_mix = 0;                  // BodyPose::swing_twist_mix
  std::array<double, 2> arm_twist{};           // BodyPose::arm_twist (left, right)
  std::array<double, 3> spine_share{1.0, 1.0, 1.0};  // BodyPose::spine_share
  double squat_pitch_share = 1.0;  // share of a squat's forward lean taken by the pelvis (the rest by the spine)
  double squat_reach = 0.2;        // arm raise per radian of knee bend in a squat
  // A constant rotation offset per joint and axis (rad), applied with the wobble.
  std::array<std::array<double, 3>, motion::kNumJoints> offset{};
  // Gait variety (AddGaitVariety; defaults again the original walk and jog):
  double knee_swing = 1.0;    // scale of the swing leg's knee bend
  double hip_swing = 1.0;     // scale of the hip's swing for a given step length
  double step_surge = 0.0;    // the pelvis's speed varies by 1 + step_surge * cos(2 * gait phase),
                              // fastest over the stance foot, as on planted feet

  static Style Random(Rng& rng);
  // Draws the pose-variety fields with spread `variety` in [0, 1] (0 changes
  // nothing and draws nothing) and widens the resting arm and elbow.
  void AddPoseVariety(double variety, Rng& rng);
  // Draws the gait-variety fields with spread `variety` in [0, 1] (0 changes
  // nothing and draws nothing).
  void AddGaitVariety(double variety, Rng& rng);
};

// Parameters of one performance of an action. Not every field applies to every
// action; unused ones are ignored.
struct ActionParams {
  Action action = Action::kStand;
  double duration = 4.0;     // seconds (cyclic actions: derived from cycles/tempo)
  double tempo = 1.0;        // cycles (steps, waves, reps, circles) per second
  double cycles = 4.0;       // number of cycles for cyclic actions
  double amplitude = 1.0;    // generic size of the gesture (1 = typical)
  Side side = Side::kRight;  // acting limb for one-sided actions
  bool both_sides = false;   // raise arms: both arms
  double onset = 0.3;        // event start as a fraction of the duration
  double event_length = 0.4; // event length as a fraction of the duration
  double heading = 0.0;      // initial heading (rad)
  double x = 0.0, y = 0.0;   // initial ground position
  double step_length = 0.65; // metres per step (walk, jog, side step)
  double squat_depth = 1.6;  // knee flexion at the bottom (rad)
  double jump_height = 0.25; // metres of flight
  double turn = 0.0;         // total heading change over the clip (rad, + = left)
  double lean = 0.0;         // extra forward lean of spine and root (rad)
  double arm_raise = 0.0;    // extra elevation (or punch height) of arm `raise_side` (rad)
  Side raise_side = Side::kRight;
  double arm_spread = 0.0;   // extra elevation of both arms (rad)
  double arm_swing = 1.0;    // scale of arm swing while moving (0 = still arms)
  double kick_height = 1.2;  // hip flexion at the top of a kick (rad)
  double raise_left = 0.0;   // stand: left arm raised forward by this (rad)
  double raise_right = 0.0;  // stand: right arm raised forward by this (rad)
};

// Evaluates the action at `fps` on `skeleton`. Fails only on invalid params.
absl::StatusOr<motion::Motion> Synthesize(const ActionParams& params, const Style& style,
                                          const motion::Skeleton& skeleton, double fps);

// Duration in seconds implied by the params (cyclic actions: cycles / tempo).
double DurationOf(const ActionParams& params);

// Random plausible parameters for an action (side, tempo, amplitude, timing, ...).
ActionParams RandomParams(Action action, Rng& rng);

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_ACTIONS_H_
