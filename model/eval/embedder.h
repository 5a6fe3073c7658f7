// Motion embedders for the retrieval and FID metrics (docs/evaluation.md).
// The paper embeds with TMR, whose weights cannot be had here; the evaluation
// takes any MotionEmbedder and reports the name of the one it used.
//
// The default, "kinematic-dct-v1", needs no training: from the evaluation
// joints (eval_joints.h), the 21 root-relative joints and the root path are
// resampled to 64 frames and summarised by their first 4 DCT-II coefficients
// per coordinate (the mean pose and the slow shape of the movement: 21 x 3 x
// 4 + 3 x 4 = 264 values, metres), plus the duration (log seconds, so that
// tempo edits, which keep the poses, are told apart): 265 dims. Distances are
// Euclidean.
//
// Implementations are immutable after construction and thread-safe.
#ifndef MOTIONEDIT_MODEL_EVAL_EMBEDDER_H_
#define MOTIONEDIT_MODEL_EVAL_EMBEDDER_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "model/motion/features.h"

namespace motionedit::eval {

class MotionEmbedder {
 public:
  virtual ~MotionEmbedder() = default;
  virtual std::string name() const = 0;
  virtual int dims() const = 0;
  // Raw 207-dim features at `fps` -> dims() values.
  virtual absl::StatusOr<std::vector<float>> Embed(const motion::Features& features, double fps) const = 0;
};

class KinematicDctEmbedder : public MotionEmbedder {
 public:
  static constexpr int kFrames = 64;
  static constexpr int kCoefficients = 4;
  std::string name() const override { return "kinematic-dct-v1"; }
  int dims() const override;
  absl::StatusOr<std::vector<float>> Embed(const motion::Features& features, double fps) const override;
};

}  // namespace motionedit::eval

#endif  // MOTIONEDIT_MODEL_EVAL_EMBEDDER_H_
