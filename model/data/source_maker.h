// Training sources beyond the procedural actions as they come (`motionedit-train
// data sources`): clips for the edit operators (sources.h) that vary what
// real capture varies and the generator alone does not — bodies carried in
// every pose and gait variety, upper and lower bodies of different actions
// layered, resting neck, collar and spine angles away from zero, speed that
// drifts within a clip, small capture jitter, mirrored takes, and (on a share
// of the clips) arms that gesture freely (free_gesture.h).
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

// Clip `index` of a source set drawn with `seed`, at `fps`, at most
// `max_frames` long. With probability `free_arms` (0..1) one arm or both
// gesture freely instead of following the action ("+free_arms" in the name);
// that draw has a random stream of its own, so a clip that does not get it is
// the same whatever `free_arms` is. Depends only on the arguments.
absl::StatusOr<MadeSource> MakeSourceClip(uint64_t seed, int index, double fps, int max_frames,
                                          double free_arms = 0.0);

// Writes clips [0, count) as DIR/NNNNN-NAME.npz (compressed), on
// `num_threads` threads (0 = all cores).
absl::Status WriteSourceClips(const std::string& dir, uint64_t seed, int count, double fps, int max_frames,
                              int num_threads, double free_arms = 0.0);

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_SOURCE_MAKER_H_
