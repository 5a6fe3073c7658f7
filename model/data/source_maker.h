// Training sources beyond the procedural actions as they come (`motionedit-train
// data sources`): clips for the edit operators (sources.h) that vary what
// real capture varies and the generator alone does not — bodies carried in
// every pose and gait variety, upper and lower bodies of different actions
// layered, resting neck, collar and spine angles away from zero, speed that
// drifts within a clip, small capture jitter, mirrored takes, and (on a share
// of the clips) arms that gesture freely (free_gesture.h) and every limb
// joint carried off its hinge (a joint variety).
// docs/dataset.md "Generated sources". Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_DATA_SOURCE_MAKER_H_
#define MOTIONEDIT_MODEL_DATA_SOURCE_MAKER_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "model/motion/motion.h"

namespace motionedit::data {

struct MadeSource {
  std::string name;  // e.g. "walk+wave-mirrored"
  motion::Motion motion;
};

// What a source set varies beyond the defaults; both off by default. Each
// has a random stream of its own, so turning one on leaves every draw of the
// other and of the clip as it was.
struct SourceVariety {
  // Share of clips (0..1) whose arms, one or both, gesture freely instead of
  // following the action ("+free_arms" in the name).
  double free_arms = 0;
  // 0..1: how far every limb joint (hips, knees, ankles, feet, shoulders,
  // elbows, wrists) is carried off the generator's axes, as captured bodies
  // are: a resting offset on every axis, a forearm twist about the elbow and,
  // on the arms, a slow drift. 1 = the full ranges (kJointRestRanges in the
  // .cc, docs/dataset.md); each clip draws its own scale in [0.3, 1] of it.
  double joint_rest = 0;
};

// Clip `index` of a source set drawn with `seed`, at `fps`, at most
// `max_frames` long, with `variety`. Depends only on the arguments.
absl::StatusOr<MadeSource> MakeSourceClip(uint64_t seed, int index, double fps, int max_frames,
                                          const SourceVariety& variety = {});

// Writes clips [0, count) as DIR/NNNNN-NAME.npz (compressed), on
// `num_threads` threads (0 = all cores).
absl::Status WriteSourceClips(const std::string& dir, uint64_t seed, int count, double fps, int max_frames,
                              int num_threads, const SourceVariety& variety = {});

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_SOURCE_MAKER_H_
