// Training losses of the edit model (docs/training.md, "Loss"): the masked
// diffusion loss, the frame-similarity cross-entropy, the joint-wise Soft-DTW
// regression (Eq. 8) or its plain-distance ablation, and the per-sample
// condition dropout for classifier-free guidance.
//
// Pure functions of their inputs (randomness only from the given generator);
// thread-safe. Returned tensors are owned by the caller.
#ifndef MOTIONEDIT_MODEL_TRAIN_LOSSES_H_
#define MOTIONEDIT_MODEL_TRAIN_LOSSES_H_

#include <cstdint>

#include <torch/torch.h>

namespace motionedit::train {

// MSE of pred vs target over the valid frames only: pred/target [B, N, D],
// mask [B, N] bool (true = real frame). Mean over valid frames x D. With
// weight (defined) of shape [D] (per channel) or [B, N, D] (per element),
// the squared errors are multiplied by it before the sum; the denominator
// stays valid frames x D.
torch::Tensor MaskedMse(const torch::Tensor& pred, const torch::Tensor& target, const torch::Tensor& mask,
                        const torch::Tensor& weight = {});

// The per-element weight [B, N, D] of the edit weight (TrainConfig's
// edit_weight): 1, or `weight` where |change| > threshold. change [B, N, D]
// is target − source on the target's frames (0 on padding).
torch::Tensor EditElementWeight(const torch::Tensor& change, double weight, double threshold);

// Cross-entropy of logits [B, Ns, C] vs labels [B, Ns] int64 (-1 = ignore),
// counting only rows with keep[b] (undefined = all rows). 0 (with a graph to
// the logits) when nothing is counted.
torch::Tensor SimilarityLoss(const torch::Tensor& logits, const torch::Tensor& labels, const torch::Tensor& keep);

// The text-joints loss (ModelConfig::lambda_text_joints): binary
// cross-entropy of logits [B, 22] against the changed joints [B, 22] (0/1),
// mean over the kept rows (keep [B] bool, undefined = all) and the joints; 0
// (with a graph to the logits) when none is kept.
torch::Tensor TextJointLoss(const torch::Tensor& logits, const torch::Tensor& changed, const torch::Tensor& keep);

// The text-family and text-side losses (not in the paper; docs/training.md):
// cross-entropy of logits [B, C] against labels [B] int64 (the family, or
// the side; -1 = none), averaged over the rows that keep their text (keep
// [B] bool) and have a label. 0 when none does.
torch::Tensor TextClassLoss(const torch::Tensor& logits, const torch::Tensor& labels, const torch::Tensor& keep);
// The length head's loss (ModelConfig::lambda_length): squared error of the
// predicted log(target / source frames) [B] against -tempo [B] (tempo =
// log(source / target frames), data::Batch::tempo), mean over the kept rows.
torch::Tensor LengthLoss(const torch::Tensor& pred, const torch::Tensor& tempo, const torch::Tensor& keep);

// Eq. 8: mean over the kept rows and the 126 channels of (pred - target)^2.
// pred/target [B, 126]; keep [B] bool (undefined = all). 0 when none kept.
torch::Tensor JointRegressionLoss(const torch::Tensor& pred, const torch::Tensor& target, const torch::Tensor& keep);

// Root-trajectory loss (not in the paper; docs/training.md): pred/target
// [B, N, 3] are the de-standardised translation channels [0:3] (frame 0: the
// root height; later frames: the per-frame change in the previous frame's
// heading frame), mask [B, N] bool. The channels are summed over time (what
// decoding integrates, without the turn) and the loss is the mean over valid
// frames of the squared distance between the running sums, m^2: a small bias
// per frame, which the diffusion loss barely sees, grows into drift here.
torch::Tensor TrajectoryLoss(const torch::Tensor& pred, const torch::Tensor& target, const torch::Tensor& mask);

// Velocity loss (not in the paper; docs/training.md): pred/target [B, N, D]
// are the x0 estimate's and the target's channels to compare, mask [B, N]
// bool. Each frame's change from the previous frame is compared, over the
// pairs of consecutive valid frames: the mean of the squared differences
// over those pairs x D. A constant offset costs nothing here; a motion that
// swings where the target holds still (or at another pace) costs its
// swing. 0 (with a graph to pred) when no pair is valid.
torch::Tensor VelocityLoss(const torch::Tensor& pred, const torch::Tensor& target, const torch::Tensor& mask);

// The turn angle (radians, about world z) of each frame's heading change:
// six [B, N, 6] de-standardised channels [9:15], the 6D of Rz(a) (its first
// two rows, c -s 0 s c 0) -> [B, N, 1] a = atan2(s, c), with s and c each the
// mean of the two entries that hold it (so a 6D the network leaves slightly
// off a rotation still gives the angle its entries agree on).
torch::Tensor HeadingChangeAngles(const torch::Tensor& six);

// The `joint_target = "l2"` ablation target [B, 126]: for each rotation
// channel c, the mean over source frames of (x_c - y_c)^2, where y_c is the
// target channel linearly resampled to the source length (no time warping).
// Computed on the (normalised) batch features, not standardised.
torch::Tensor PlainDistanceTargets(const torch::Tensor& source, const torch::Tensor& source_mask,
                                   const torch::Tensor& target, const torch::Tensor& target_mask);

// Per-sample condition dropout: with probability p_source only the source is
// dropped, p_text only the text, p_both both (disjoint events, drawn from one
// uniform per sample). Tensors [batch] bool on the CPU.
struct DropMasks {
  torch::Tensor drop_text, drop_source;
};
inline constexpr double kDropSource = 0.05, kDropText = 0.05, kDropBoth = 0.15;
DropMasks SampleConditionDropout(int64_t batch, at::Generator& gen, double p_source = kDropSource,
                                 double p_text = kDropText, double p_both = kDropBoth);

}  // namespace motionedit::train

#endif  // MOTIONEDIT_MODEL_TRAIN_LOSSES_H_
