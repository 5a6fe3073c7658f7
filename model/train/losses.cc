#include "model/train/losses.h"

#include <algorithm>
#include <vector>

#include "model/motion/features.h"

namespace motionedit::train {

torch::Tensor MaskedMse(const torch::Tensor& pred, const torch::Tensor& target, const torch::Tensor& mask,
                        const torch::Tensor& weight) {
  const torch::Tensor m = mask.to(pred.scalar_type()).unsqueeze(-1);  // [B, N, 1]
  torch::Tensor se = (pred - target).pow(2) * m;
  if (weight.defined()) {
    const torch::Tensor w = weight.to(se.device(), se.scalar_type());
    se = se * (w.dim() == 1 ? w.view({1, 1, -1}) : w);
  }
  const torch::Tensor denom = (m.sum() * pred.size(-1)).clamp_min(1.0);
  return se.sum() / denom;
}

torch::Tensor EditElementWeight(const torch::Tensor& change, double weight, double threshold) {
  const torch::Tensor changed = change.detach().abs() > threshold;
  return 1.0 + (weight - 1.0) * changed.to(change.scalar_type());
}

torch::Tensor SimilarityLoss(const torch::Tensor& logits, const torch::Tensor& labels, const torch::Tensor& keep) {
  torch::Tensor lab = labels.to(logits.device());
  if (keep.defined()) {
    const torch::Tensor k = keep.to(logits.device()).view({-1, 1});
    lab = torch::where(k, lab, torch::full_like(lab, -1));
  }
  const int64_t n = std::min(logits.size(1), lab.size(1));
  const torch::Tensor lg = logits.narrow(1, 0, n).reshape({-1, logits.size(2)});
  const torch::Tensor lb = lab.narrow(1, 0, n).reshape({-1});
  const torch::Tensor valid = lb >= 0;
  if (valid.sum().item<int64_t>() == 0) return logits.sum() * 0.0;
  return torch::nn::functional::cross_entropy(
      lg, lb, torch::nn::functional::CrossEntropyFuncOptions().ignore_index(-1).reduction(torch::kMean));
}

namespace {

// The mean of per_row [B] over the rows with keep[b] (undefined = all); 0,
// with a graph to per_row, when none is kept.
torch::Tensor KeptRowMean(const torch::Tensor& per_row, const torch::Tensor& keep) {
  const torch::Tensor w = keep.defined() ? keep.to(per_row.device(), per_row.scalar_type()) : torch::ones_like(per_row);
  const torch::Tensor count = w.sum();
  if (count.item<double>() == 0.0) return per_row.sum() * 0.0;
  return (per_row * w).sum() / count;
}

}  // namespace

torch::Tensor JointRegressionLoss(const torch::Tensor& pred, const torch::Tensor& target, const torch::Tensor& keep) {
  const torch::Tensor y = target.to(pred.device(), pred.scalar_type());
  return KeptRowMean((pred - y).pow(2).mean(1), keep);
}

torch::Tensor TextJointLoss(const torch::Tensor& logits, const torch::Tensor& changed, const torch::Tensor& keep) {
  const torch::Tensor y = changed.to(logits.device(), logits.scalar_type());
  return KeptRowMean(torch::binary_cross_entropy_with_logits(logits, y, {}, {}, at::Reduction::None).mean(1), keep);
}

torch::Tensor TextClassLoss(const torch::Tensor& logits, const torch::Tensor& labels, const torch::Tensor& keep) {
  const torch::Tensor y = labels.to(logits.device(), torch::kLong);
  const torch::Tensor per_row = torch::nn::functional::cross_entropy(
      logits, y.clamp_min(0), torch::nn::functional::CrossEntropyFuncOptions().reduction(torch::kNone));
  return KeptRowMean(per_row, keep.to(logits.device()) & (y >= 0));
}

torch::Tensor LengthLoss(const torch::Tensor& pred, const torch::Tensor& tempo, const torch::Tensor& keep) {
  const torch::Tensor y = -tempo.to(pred.device(), pred.scalar_type());
  return KeptRowMean((pred - y).pow(2), keep.to(pred.device()));
}

torch::Tensor TrajectoryLoss(const torch::Tensor& pred, const torch::Tensor& target, const torch::Tensor& mask) {
  const torch::Tensor m = mask.to(pred.device(), pred.scalar_type()).unsqueeze(-1);  // [B, N, 1]
  const torch::Tensor y = target.to(pred.device(), pred.scalar_type());
  const torch::Tensor diff = torch::cumsum((pred - y) * m, 1);                    // running sums' difference
  const torch::Tensor count = m.sum();
  if (count.item<double>() == 0.0) return pred.sum() * 0.0;
  return (diff.pow(2).sum(-1, true) * m).sum() / count;
}

torch::Tensor VelocityLoss(const torch::Tensor& pred, const torch::Tensor& target, const torch::Tensor& mask) {
  const int64_t n = pred.size(1);
  if (n < 2) return pred.sum() * 0.0;
  const torch::Tensor m = mask.to(pred.device(), pred.scalar_type());
  const torch::Tensor pair = (m.narrow(1, 1, n - 1) * m.narrow(1, 0, n - 1)).unsqueeze(-1);  // [B, N-1, 1]
  const torch::Tensor count = pair.sum() * pred.size(2);
  if (count.item<double>() == 0.0) return pred.sum() * 0.0;
  const torch::Tensor d = pred - target.to(pred.device(), pred.scalar_type());
  const torch::Tensor dv = d.narrow(1, 1, n - 1) - d.narrow(1, 0, n - 1);  // velocity error per pair
  return (dv.pow(2) * pair).sum() / count;
}

torch::Tensor HeadingChangeAngles(const torch::Tensor& six) {
  const torch::Tensor c = six.narrow(-1, 0, 1) + six.narrow(-1, 4, 1);
  const torch::Tensor s = six.narrow(-1, 3, 1) - six.narrow(-1, 1, 1);
  return torch::atan2(s, c);
}

torch::Tensor PlainDistanceTargets(const torch::Tensor& source, const torch::Tensor& source_mask,
                                   const torch::Tensor& target, const torch::Tensor& target_mask) {
  torch::NoGradGuard no_grad;
  const int64_t b = source.size(0);
  const torch::Tensor ns = source_mask.sum(1).cpu(), nt = target_mask.sum(1).cpu();
  std::vector<torch::Tensor> rows;
  rows.reserve(b);
  for (int64_t i = 0; i < b; ++i) {
    const int64_t n = std::max<int64_t>(ns[i].item<int64_t>(), 1), m = std::max<int64_t>(nt[i].item<int64_t>(), 1);
    const torch::Tensor x = source[i].narrow(0, 0, n).narrow(1, motion::kLocalRotOffset, motion::kNumRotationChannels);
    torch::Tensor y = target[i].narrow(0, 0, m).narrow(1, motion::kLocalRotOffset, motion::kNumRotationChannels);
    if (m != n) {
      // [m, C] -> [1, C, m] -> linear resample to n -> [n, C].
      torch::Tensor yc = y.t().unsqueeze(0);
      if (m == 1) {
        yc = yc.expand({1, yc.size(1), n});
      } else {
        yc = torch::nn::functional::interpolate(
            yc, torch::nn::functional::InterpolateFuncOptions()
                    .size(std::vector<int64_t>{n})
                    .mode(torch::kLinear)
                    .align_corners(true));
      }
      y = yc.squeeze(0).t();
    }
    rows.push_back((x - y).pow(2).mean(0));
  }
  return torch::stack(rows);
}

DropMasks SampleConditionDropout(int64_t batch, at::Generator& gen, double p_source, double p_text, double p_both) {
  const torch::Tensor u = torch::rand({batch}, gen, torch::TensorOptions().dtype(torch::kFloat64));
  const double a = p_source, b = p_source + p_text, c = p_source + p_text + p_both;
  DropMasks d;
  d.drop_source = (u < a) | ((u >= b) & (u < c));
  d.drop_text = ((u >= a) & (u < b)) | ((u >= b) & (u < c));
  return d;
}

}  // namespace motionedit::train
