// Triplets from any folder of motions (`motionedit-train data synth --sources
// DIR`): a user's capture library (AMASS .npz at any frame rate, features
// .npy, BVH of the SMPL skeleton) becomes MotionFix-like training data by the
// edit operators (ops/edit_operator.h). docs/dataset.md "Triplets from your
// own motions".
//
// Splits are drawn per clip, never per triplet, so no test edit comes from a
// clip that training saw. Triplet i depends only on (seed, i, the folder's
// clips). Functions are thread-safe.
#ifndef MOTIONEDIT_MODEL_DATA_SOURCES_H_
#define MOTIONEDIT_MODEL_DATA_SOURCES_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "model/data/dataset.h"
#include "model/data/synth.h"
#include "model/motion/motion.h"

namespace motionedit::data {

struct SourceClip {
  std::string name;       // path relative to the folder
  std::string split;      // "train", "val" or "test", drawn from the name
  motion::Motion motion;  // at the dataset's frame rate
};

struct SourceFolder {
  std::vector<SourceClip> clips;
  std::vector<std::string> skipped;  // "path: why" for files that are not usable motions
};

// Reads every .npz, .npy and .bvh under `dir` (recursively, in sorted order),
// resampled to `fps`. Files that hold no motion (AMASS's shape.npz), clips
// under one second and unreadable files are listed in `skipped`; an empty or
// missing folder, or one with no usable clip, is an error naming it.
absl::StatusOr<SourceFolder> LoadSourceFolder(const std::string& dir, double fps);

// `options.pairs` triplets from the clips: triplet i tries family i mod 19
// (then the next ones) on windows of random clips until an operator applies.
// With options.generator_share, that share of the triplets are instead the
// procedural generator's sample i (GenerateTriplet, with the options'
// varieties; its own split). Half of the test clips' triplets are worded with
// held-out phrasings. With options.side_pairs, that share of the operator's
// arm edits come with their other side's edit right after them, and with
// options.contrast_pairs, that share of the edits with an opposite come with
// that opposite (more than `pairs` triplets in all).
absl::StatusOr<std::vector<Triplet>> GenerateSourceTriplets(const std::vector<SourceClip>& clips,
                                                            const SynthOptions& options);

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_SOURCES_H_
