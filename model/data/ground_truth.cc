#include "model/data/ground_truth.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"

namespace motionedit::data {
namespace {

using motion::Features;
using motion::kNumJoints;

// Per-frame descriptor of one joint: its 6D local rotation; for the root, the
// 6D tilt, the heading as (cos, sin) and the path position relative to the
// start (decoded at the canonical placement).
struct Descriptors {
  int frames = 0;
  std::array<std::vector<double>, kNumJoints> joint;  // frames x dims(j)
  std::vector<double> positions;                      // frames x 66 ([141:207])
};

int Dims(int joint) { return joint == 0 ? 11 : 6; }

absl::StatusOr<Descriptors> Describe(const Features& f) {
  auto m = motion::DecodeFeatures(f);
  if (!m.ok()) return m.status();
  Descriptors d;
  d.frames = f.num_frames;
  for (int j = 0; j < kNumJoints; ++j) d.joint[j].reserve(static_cast<size_t>(f.num_frames) * Dims(j));
  d.positions.reserve(static_cast<size_t>(f.num_frames) * 66);
  for (int i = 0; i < f.num_frames; ++i) {
    const float* row = f.Frame(i);
    const motion::Mat3 root = motion::AxisAngleToMatrix(m->Rotation(i, 0));
    const double h = motion::HeadingOf(root);
    for (int k = 0; k < 6; ++k) d.joint[0].push_back(row[motion::kRootTiltOffset + k]);
    d.joint[0].push_back(std::cos(h));
    d.joint[0].push_back(std::sin(h));
    const motion::Vec3 t = m->Translation(i);
    d.joint[0].push_back(t.x);
    d.joint[0].push_back(t.y);
    d.joint[0].push_back(t.z);
    for (int j = 1; j < kNumJoints; ++j)
      for (int k = 0; k < 6; ++k) d.joint[j].push_back(row[motion::RotationChannel(j, k)]);
    for (int k = 0; k < 66; ++k) d.positions.push_back(row[motion::kJointPosOffset + k]);
  }
  return d;
}

double FrameDistance(const std::vector<double>& x, int i, const std::vector<double>& y, int j, int dims) {
  double s = 0;
  for (int k = 0; k < dims; ++k) {
    const double diff = x[static_cast<size_t>(i) * dims + k] - y[static_cast<size_t>(j) * dims + k];
    s += diff * diff;
  }
  return std::sqrt(s);
}

// Largest joint displacement between two position frames (metres).
double PoseDistance(const std::vector<double>& x, int i, const std::vector<double>& y, int j) {
  double s = 0;
  for (int k = 0; k < kNumJoints; ++k) {
    double q = 0;
    for (int c = 0; c < 3; ++c) {
      const double diff = x[static_cast<size_t>(i) * 66 + 3 * k + c] - y[static_cast<size_t>(j) * 66 + 3 * k + c];
      q += diff * diff;
    }
    s = std::max(s, std::sqrt(q));
  }
  return s;
}

// Whether a joint moves noticeably within one clip.
bool Moves(const std::vector<double>& x, int n, int dims) {
  for (int i = 1; i < n; ++i)
    if (FrameDistance(x, i, x, 0, dims) > 0.1) return true;
  return false;
}

}  // namespace

std::vector<std::pair<int, int>> DtwPath(const std::vector<double>& x, int n,
                                         const std::vector<double>& y, int m, int dims) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> cost(static_cast<size_t>(n + 1) * (m + 1), inf);
  auto at = [&](int i, int j) -> double& { return cost[static_cast<size_t>(i) * (m + 1) + j]; };
  at(0, 0) = 0;
  for (int i = 1; i <= n; ++i)
    for (int j = 1; j <= m; ++j)
      at(i, j) = FrameDistance(x, i - 1, y, j - 1, dims) +
                 std::min({at(i - 1, j - 1), at(i - 1, j), at(i, j - 1)});
  std::vector<std::pair<int, int>> path;
  int i = n, j = m;
  while (i > 0 && j > 0) {
    path.emplace_back(i - 1, j - 1);
    const double diag = at(i - 1, j - 1), up = at(i - 1, j), left = at(i, j - 1);
    if (diag <= up && diag <= left) --i, --j;
    else if (up <= left) --i;
    else --j;
  }
  std::reverse(path.begin(), path.end());
  return path;
}

absl::StatusOr<EditLabels> LabelEdit(const Features& source, const Features& target, bool timing) {
  auto s = Describe(source);
  if (!s.ok()) return absl::InvalidArgumentError(absl::StrFormat("source: %s", s.status().message()));
  auto t = Describe(target);
  if (!t.ok()) return absl::InvalidArgumentError(absl::StrFormat("target: %s", t.status().message()));
  const int n = s->frames, m = t->frames;
  EditLabels labels;
  labels.source_frame_changed.assign(n, 0);
  labels.target_frame_changed.assign(m, 0);
  labels.frame_similarity.assign(n, 0);

  // Joints: per-joint DTW (timing-robust), mean and peak aligned distance.
  for (int j = 0; j < kNumJoints; ++j) {
    const int dims = Dims(j);
    bool changed;
    if (timing) {
      changed = Moves(s->joint[j], n, dims) || Moves(t->joint[j], m, dims);
    } else {
      const auto path = DtwPath(s->joint[j], n, t->joint[j], m, dims);
      double sum = 0, peak = 0;
      for (const auto& [a, b] : path) {
        const double d = FrameDistance(s->joint[j], a, t->joint[j], b, dims);
        sum += d;
        peak = std::max(peak, d);
      }
      changed = sum / path.size() > kJointMeanThreshold || peak > kJointPeakThreshold;
    }
    labels.changed_joints[j] = changed ? 1 : 0;
  }

  // Frames: along a whole-body DTW path over the changed joints' descriptors.
  if (timing) {
    std::fill(labels.source_frame_changed.begin(), labels.source_frame_changed.end(), 1);
    std::fill(labels.target_frame_changed.begin(), labels.target_frame_changed.end(), 1);
  } else {
    std::vector<int> joints;
    int dims = 0;
    for (int j = 0; j < kNumJoints; ++j)
      if (labels.changed_joints[j]) joints.push_back(j), dims += Dims(j);
    if (!joints.empty()) {
      auto stack = [&](const Descriptors& d) {
        std::vector<double> out;
        out.reserve(static_cast<size_t>(d.frames) * dims);
        for (int i = 0; i < d.frames; ++i)
          for (int j : joints)
            for (int k = 0; k < Dims(j); ++k) out.push_back(d.joint[j][static_cast<size_t>(i) * Dims(j) + k]);
        return out;
      };
      const auto xs = stack(*s), ys = stack(*t);
      const auto path = DtwPath(xs, n, ys, m, dims);
      // Per joint, a frame counts as changed above the peak threshold's half.
      std::vector<double> src_min(n, 1e300), tgt_min(m, 1e300);
      for (const auto& [a, b] : path) {
        double worst = 0;
        for (int j : joints) worst = std::max(worst, FrameDistance(s->joint[j], a, t->joint[j], b, Dims(j)));
        src_min[a] = std::min(src_min[a], worst);
        tgt_min[b] = std::min(tgt_min[b], worst);
      }
      for (int i = 0; i < n; ++i) labels.source_frame_changed[i] = src_min[i] > 0.5 * kJointPeakThreshold;
      for (int i = 0; i < m; ++i) labels.target_frame_changed[i] = tgt_min[i] > 0.5 * kJointPeakThreshold;
    }
  }

  // Similarity classes: pose distance to the DTW-aligned target frames.
  const auto path = DtwPath(s->positions, n, t->positions, m, 66);
  std::vector<double> best(n, 1e300);
  for (const auto& [a, b] : path) best[a] = std::min(best[a], PoseDistance(s->positions, a, t->positions, b));
  for (int i = 0; i < n; ++i)
    labels.frame_similarity[i] = best[i] < kSimilarityKeptMetres ? 0 : best[i] < kSimilarityChangedMetres ? 1 : 2;
  return labels;
}

absl::StatusOr<SoftDtwTargets> ComputeSoftDtwTargets(const std::vector<const Features*>& sources,
                                                     const std::vector<const Features*>& targets,
                                                     double gamma, int num_threads) {
  if (sources.size() != targets.size())
    return absl::InvalidArgumentError("sources and targets differ in count");
  const size_t p = sources.size();
  constexpr int kC = motion::kNumRotationChannels;
  // Rotation channels as contiguous doubles, frames x 126.
  auto channels = [](const Features& f) {
    std::vector<double> out(static_cast<size_t>(f.num_frames) * kC);
    for (int i = 0; i < f.num_frames; ++i)
      for (int c = 0; c < kC; ++c) out[static_cast<size_t>(i) * kC + c] = f.Frame(i)[motion::kLocalRotOffset + c];
    return out;
  };
  std::vector<std::vector<double>> xs(p), ys(p);
  for (size_t i = 0; i < p; ++i) xs[i] = channels(*sources[i]), ys[i] = channels(*targets[i]);
  // One batch: (x, y), (x, x), (y, y) per pair; modes derived from the parts.
  std::vector<softdtw::SeriesPair> batch;
  batch.reserve(3 * p);
  for (size_t i = 0; i < p; ++i) {
    const int n = sources[i]->num_frames, m = targets[i]->num_frames;
    batch.push_back({xs[i].data(), n, ys[i].data(), m});
    batch.push_back({xs[i].data(), n, xs[i].data(), n});
    batch.push_back({ys[i].data(), m, ys[i].data(), m});
  }
  softdtw::Options opt;
  opt.gamma = gamma;
  opt.mode = softdtw::TargetMode::kRaw;
  opt.num_threads = num_threads;
  auto values = softdtw::SoftDtwTargets(batch, kC, opt);
  if (!values.ok()) return values.status();
  SoftDtwTargets out;
  out.raw.resize(p), out.divergence.resize(p), out.debiased.resize(p);
  for (size_t i = 0; i < p; ++i) {
    const int n = sources[i]->num_frames, m = targets[i]->num_frames;
    // The length-only term: sdtw of all-zero 1-channel sequences.
    const std::vector<double> zn(n, 0.0), zm(m, 0.0);
    auto zero = softdtw::SoftDtw(zn.data(), n, zm.data(), m, 1, gamma);
    if (!zero.ok()) return zero.status();
    const auto& xy = (*values)[3 * i];
    const auto& xx = (*values)[3 * i + 1];
    const auto& yy = (*values)[3 * i + 2];
    for (int c = 0; c < kC; ++c) {
      out.raw[i][c] = xy[c];
      out.divergence[i][c] = xy[c] - 0.5 * (xx[c] + yy[c]);
      out.debiased[i][c] = xy[c] - (*zero)[0];
    }
  }
  return out;
}

}  // namespace motionedit::data
