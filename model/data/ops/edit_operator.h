// Edit operators: every edit family of the dataset (edits.h) as an operation
// on a motion itself — local rotations and the root's path — instead of on the
// parameters of a procedural action, so triplets can be made from any source
// (a user's capture library, composed or generated clips) and the model learns
// the edit rather than one generator. docs/dataset.md "Edit operators".
//
// An operator gets a clip and a window of it (the source), and returns the
// source and the edited target. Ground truth (changed joints and frames,
// similarity, Soft-DTW targets) follows from the pair as for any triplet
// (ground_truth.h). Where an edit cannot be made on a source without breaking
// the body — no squat to deepen, an arm already straight up, a leg too short
// to keep a planted foot — the operator returns FailedPrecondition saying why,
// rather than an implausible target.
//
// Pure functions of their arguments (and the Rng's draws); thread-safe.
#ifndef MOTIONEDIT_MODEL_DATA_OPS_EDIT_OPERATOR_H_
#define MOTIONEDIT_MODEL_DATA_OPS_EDIT_OPERATOR_H_

#include <array>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "model/data/rng.h"
#include "model/motion/motion.h"
#include "model/motion/skeleton.h"

namespace motionedit::data::ops {

struct OperatorInput {
  const motion::Motion* clip = nullptr;     // the whole clip
  int start = 0, frames = 0;                // the source window within it (frames 0 = to the end)
  const motion::Skeleton* skeleton = nullptr;  // default when null
  int max_frames = 300;                     // longest source or target
  // Tempo edits keep the window's length: faster plays more of the clip in
  // the window's frames, slower less; a faster edit whose clip ends too soon
  // refuses. false: a travelling window with room keeps its length half the
  // time and every other tempo edit is retimed to another length.
  bool same_length_tempo = false;
  // With same_length_tempo: where the clip ends too soon for a faster edit,
  // its last cycle repeats (a walk walks on); only a clip whose tail repeats
  // no cycle refuses.
  bool loop_tempo = false;
  // lower_arm brings the arm towards a hang: the elbow straightens with the
  // shoulder's lowering, and a bent arm whose upper arm hangs (a hand held at
  // chest height) is lowered where it is. false: the elbow keeps its bend and
  // only an arm that is up is lowered in place (any other's lowering is a
  // raise undone), as before session 35.
  bool lower_to_hang = false;
};

struct OperatorResult {
  motion::Motion source, target;
  int side = -1;             // the side the instruction names: 0 left, 1 right, -1 none
  std::string limb = "arm";  // arm or leg, for "{limb}" in phrasings
};

// The families with an operator: every name of AllEditFamilies().
const std::vector<std::string>& OperatorFamilies();

// Applies `family`'s operator. InvalidArgument for a bad input or an unknown
// family; FailedPrecondition when the edit does not apply to this source.
absl::StatusOr<OperatorResult> ApplyOperator(const std::string& family, const OperatorInput& input, Rng& rng);

// The family whose edit is the opposite of `family`'s on the same source:
// faster / slower, bigger_steps / smaller_steps, squat_deeper /
// squat_shallower, lean_forward / stand_straighter, earlier / later,
// turn_left / turn_right (contrast pairs, sources.h); "" for any other.
std::string ContrastFamily(const std::string& family);

// Whether `family` has side pairs: raise_arm and lower_arm.
bool HasSidePairs(const std::string& family);

// Side pairs: `family`'s edit made for the left arm ([0], side 0) and for the
// right ([1], side 1) on one source window with the same draws (window in
// time, amount, elbow), so that the two triplets have the same source and
// only the instruction's side word tells them apart. A model trained on
// single edits can take the side from the source (the arm that hangs is the
// one to raise; the one that is up, to lower); on a pair it cannot. For
// lower_arm the source has both arms up: an arm that hangs in the window is
// raised first, and its lowering is that raise undone. FailedPrecondition
// when either side's edit does not apply; InvalidArgument for a family
// without side pairs or a bad input.
absl::StatusOr<std::array<OperatorResult, 2>> ApplySidePair(const std::string& family, const OperatorInput& input,
                                                            Rng& rng);

}  // namespace motionedit::data::ops

#endif  // MOTIONEDIT_MODEL_DATA_OPS_EDIT_OPERATOR_H_
