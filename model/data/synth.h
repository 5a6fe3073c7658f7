// The synthetic edit dataset generator: MotionFix-like triplets (source motion,
// instruction, target motion) on the default skeleton, with ground truth.
// Sample i depends only on (seed, i), so results do not depend on the thread
// count or on how many samples are generated. Functions are thread-safe.
#ifndef MOTIONEDIT_MODEL_DATA_SYNTH_H_
#define MOTIONEDIT_MODEL_DATA_SYNTH_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "model/data/dataset.h"
#include "model/data/edits.h"
#include "model/motion/motion.h"
#include "model/motion/skeleton.h"

namespace motionedit::data {

// The knee flexion (rad) a shared_squat_depth source squats to, drawn uniformly.
inline constexpr double kSharedSquatDepth[2] = {1.25, 1.75};

struct SynthOptions {
  int pairs = 1000;
  uint64_t seed = 1;
  double fps = 30.0;
  int max_frames = 300;         // longest source or target (10 s at 30 fps, as MotionFix)
  double softdtw_gamma = 10.0;
  bool compute_softdtw = true;
  double held_out_share = 0.1;  // share of samples worded with held-out phrasings (test split)
  // Spread of how bodies carry their poses, in [0, 1] (Style::AddPoseVariety;
  // docs/dataset.md "Pose variety"). 0 is the original generator: datasets
  // made without it are unchanged.
  double pose_variety = 0.0;
  // Spread of how walks and jogs are carried, in [0, 1] (Style::AddGaitVariety:
  // knee swing, hip swing per step length, the pelvis's surge within a step).
  // 0 is the original generator.
  double gait_variety = 0.0;
  // Share of triplets, in [0, 1], that get the two varieties above; the rest
  // are drawn exactly as with no variety (the same triplet, split included, as
  // sample i of a dataset made without it). 1 is every triplet.
  double variety_share = 1.0;
  // With sources (sources.h): share of triplets, in [0, 1], that are the
  // procedural generator's sample i (split included) instead of an operator's
  // edit of a source clip.
  double generator_share = 0.0;
  // With sources: tempo edits keep the source's length (ops::OperatorInput::
  // same_length_tempo), and a generator sample of a tempo family (whose
  // target has another length) is replaced by an operator's edit.
  bool same_length_tempo = false;
  // With same_length_tempo: a faster edit whose clip ends too soon continues
  // the clip by its last cycle (ops::OperatorInput::loop_tempo) instead of
  // refusing the window.
  bool loop_tempo = false;
  // With sources: lower_arm brings the arm towards a hang, elbow straightened,
  // and lowers a bent arm where it is (ops::OperatorInput::lower_to_hang).
  bool lower_to_hang = false;
  // The least an arm edit of the generator (raise_arm, lower_arm) must move
  // its wrist, metres (the 75th percentile of its height above the pelvis,
  // ops::WristRise): a draw that moves it less is drawn again. The operators
  // ask 0.15 m of their own; 0 (the default) keeps the generator's edits as
  // they were, some of which move the wrist only a few centimetres.
  double min_arm_rise = 0.0;
  // Generator squat edits (squat_deeper, squat_shallower) draw their source's
  // squat depth from one range for both directions (kSharedSquatDepth, knee
  // flexion at the bottom) and keep their drawn change, so the source's depth
  // does not tell which of the two was asked for; drawn on a stream of its
  // own. false (the default): deeper edits start from shallower squats than
  // shallower ones do (0.9-1.7 rad against 1.5-2.3), as before.
  bool shared_squat_depth = false;
  // With sources: share of operator arm edits (raise_arm, lower_arm), in
  // [0, 1], made as side pairs (ops::ApplySidePair): the edit for both arms
  // from one source window, the second written right after the first as
  // "<id>-pair", so the dataset has more triplets than `pairs`. Only the
  // instruction tells the two apart, so a model must read its side word. 0
  // (the default): every triplet as before.
  double side_pairs = 0.0;
  // With sources: share of operator edits of a family with an opposite
  // (ops::ContrastFamily: faster / slower, turn_left / turn_right, ...), in
  // [0, 1], made as contrast pairs: the opposite edit of the same source
  // window written right after it as "<id>-contrast", so that the source
  // alone cannot tell which of the two was asked for. 0: as before.
  double contrast_pairs = 0.0;
  // With sources: share of operator triplets, in [0, 1], whose window is the
  // whole clip (up to max_frames) instead of a length drawn between two
  // seconds and the clip's; drawn on a stream of its own, so 0 (the
  // default) draws every window as before. Long windows teach an edit's
  // size on clips as long as users send (a turn's angle, a tempo edit's
  // heading), which uniform lengths leave rare.
  double whole_clips = 0.0;
  // Training phrasings added to the table's (edits.h ReadExtraPhrasings);
  // null: the table's alone, every instruction as before. Not owned.
  const ExtraPhrasings* extra_phrasings = nullptr;
  int num_threads = 0;          // 0 = hardware concurrency
  const motion::Skeleton* skeleton = nullptr;  // default skeleton when null
  // Called as work completes (from worker threads, serialised by the generator).
  using Progress = std::function<void(const char* stage, int64_t done, int64_t total)>;
  Progress progress;
};

// A triplet of two motions with its labels (ground_truth.h) and no Soft-DTW
// targets; the caller fills `info`.
absl::StatusOr<Triplet> MakeLabelledTriplet(const motion::Motion& source, const motion::Motion& target, bool timing,
                                            const motion::Skeleton& skeleton);

// One sample without Soft-DTW targets (has_softdtw = false).
absl::StatusOr<Triplet> GenerateTriplet(const SynthOptions& options, int index);
// The edit family (index into AllEditFamilies()) of the generator's sample
// `index`, known before it is generated: families in turn.
int GeneratorFamily(int index);

// InvalidArgument naming the flag of the first option out of its range
// (pairs, fps, max_frames, the varieties and every share in [0, 1],
// min_arm_rise in [0, 1] m). GenerateTriplets and GenerateSourceTriplets
// call it; `data synth` calls it before it reads a source folder.
absl::Status CheckSynthOptions(const SynthOptions& options);

// All samples, with Soft-DTW targets when options.compute_softdtw.
absl::StatusOr<std::vector<Triplet>> GenerateTriplets(const SynthOptions& options);

// Fills Soft-DTW targets of every triplet (threaded). Used by the generator and
// by `motionedit-train data targets` for converted data.
absl::Status AddSoftDtwTargets(std::vector<Triplet>* triplets, double gamma, int num_threads,
                               const SynthOptions::Progress* = nullptr);

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_SYNTH_H_
