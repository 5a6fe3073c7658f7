// A tiny fusion checkpoint over an in-memory word table, saved to a folder
// (self-contained: it carries its vocab.safetensors), for the tests that load
// models the way the tools and the server do. Not thread-safe.
#ifndef MOTIONEDIT_TESTS_TINY_CHECKPOINT_H_
#define MOTIONEDIT_TESTS_TINY_CHECKPOINT_H_

#include <string>

namespace motionedit::testing {

// Writes the checkpoint to `dir` and returns `dir`. max_frames: the model's;
// a lambda > 0 gives it that text head.
std::string WriteTinyCheckpoint(const std::string& dir, int max_frames, unsigned seed = 3,
                                double lambda_text_joints = 0.0, double lambda_text_family = 0.0,
                                double lambda_text_side = 0.0);

}  // namespace motionedit::testing

#endif  // MOTIONEDIT_TESTS_TINY_CHECKPOINT_H_
