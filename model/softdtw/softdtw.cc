#include "model/softdtw/softdtw.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "model/softdtw/dispatch.h"
#include "model/softdtw/kernel.h"
#include "model/softdtw/parallel_for.h"

namespace motionedit::softdtw {
namespace {

using internal::kChannelAlign;
using internal::KernelArgs;
using internal::KernelChoice;
using internal::KernelFn;
using internal::KernelSet;

// One kernel run. A null x or y stands for an all-zero sequence.
struct Job {
  const double* x;
  int n;
  const double* y;
  int m;
  int channels;
  double* out;  // `channels` values
};

int PaddedStride(int channels) {
  return (channels + kChannelAlign - 1) / kChannelAlign * kChannelAlign;
}

// Copies `frames` x `channels` values (or zeros when src is null) into
// `frames` x `stride`, zero padding lanes.
void CopyPadded(const double* src, int frames, int channels, int stride,
                double* dst) {
  for (int f = 0; f < frames; ++f) {
    double* row = dst + static_cast<size_t>(f) * stride;
    if (src != nullptr) {
      std::copy_n(src + static_cast<size_t>(f) * channels, channels, row);
      std::fill(row + channels, row + stride, 0.0);
    } else {
      std::fill(row, row + stride, 0.0);
    }
  }
}

double MaxAbs(const double* p, int frames, int channels) {
  double m = 0.0;
  if (p == nullptr) return m;
  const size_t count = static_cast<size_t>(frames) * channels;
  for (size_t k = 0; k < count; ++k) m = std::max(m, std::abs(p[k]));
  return m;
}

// Whether the scaled kernel is exact enough for `job`.
bool ScaledApplies(const Job& job, double gamma) {
  const double bound =
      MaxAbs(job.x, job.n, job.channels) + MaxAbs(job.y, job.m, job.channels);
  return internal::ScaledKernelApplies(job.n, job.m, bound * bound, gamma);
}

// Runs one job, using (and growing) `scratch`. kAuto picks the scaled kernel
// where it applies; kScaled must only be passed where it does.
void RunJob(const KernelSet& kernels, KernelChoice choice, const Job& job,
            double gamma, std::vector<double>* scratch) {
  if (choice == KernelChoice::kAuto) {
    choice = ScaledApplies(job, gamma) ? KernelChoice::kScaled
                                       : KernelChoice::kLogDomain;
  }
  const KernelFn kernel =
      choice == KernelChoice::kScaled ? kernels.scaled : kernels.log_domain;
  const int stride = PaddedStride(job.channels);
  // Inputs whose rows are already `stride` wide are read in place.
  const bool x_direct = job.x != nullptr && stride == job.channels;
  const bool y_direct = job.y != nullptr && stride == job.channels;
  const size_t rows_size = internal::KernelRowsSize(job.m, stride);
  const size_t x_size = x_direct ? 0 : static_cast<size_t>(job.n) * stride;
  const size_t y_size = y_direct ? 0 : static_cast<size_t>(job.m) * stride;
  const size_t need = rows_size + stride + x_size + y_size;
  if (scratch->size() < need) scratch->resize(need);
  double* rows = scratch->data();
  double* out = rows + rows_size;
  double* x_buf = out + stride;
  double* y_buf = x_buf + x_size;
  if (!x_direct) CopyPadded(job.x, job.n, job.channels, stride, x_buf);
  if (!y_direct) CopyPadded(job.y, job.m, job.channels, stride, y_buf);

  KernelArgs args;
  args.x = x_direct ? job.x : x_buf;
  args.y = y_direct ? job.y : y_buf;
  args.n = job.n;
  args.m = job.m;
  args.stride = stride;
  args.gamma = gamma;
  args.rows = rows;
  args.out = out;
  kernel(args);
  std::copy_n(out, job.channels, job.out);
}

absl::Status CheckGamma(double gamma) {
  if (!std::isfinite(gamma) || gamma <= 0.0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "soft-DTW gamma must be finite and > 0, got %g", gamma));
  }
  return absl::OkStatus();
}

absl::Status CheckChannels(int channels) {
  if (channels <= 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "soft-DTW channel count must be > 0, got %d", channels));
  }
  return absl::OkStatus();
}

// `where` prefixes messages ("" or "pair 3: "); `name` is "x" or "y".
absl::Status CheckSequence(const std::string& where, const char* name,
                           const double* p, int frames, int channels) {
  if (p == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%ssoft-DTW sequence %s is null", where, name));
  }
  if (frames <= 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%ssoft-DTW sequence %s must have > 0 frames, got %d",
                        where, name, frames));
  }
  const size_t count = static_cast<size_t>(frames) * channels;
  for (size_t k = 0; k < count; ++k) {
    if (!std::isfinite(p[k])) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%ssoft-DTW sequence %s has a non-finite value (%g) at frame %d, "
          "channel %d",
          where, name, p[k], static_cast<int>(k / channels),
          static_cast<int>(k % channels)));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<KernelSet> ResolveKernels(Isa isa) {
  const KernelSet kernels = internal::KernelsFor(isa);
  if (kernels.scaled == nullptr || kernels.log_domain == nullptr) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "soft-DTW kernel variant \"%s\" is not supported by this build or CPU",
        IsaName(isa)));
  }
  return kernels;
}

absl::Status CheckFiniteResult(const std::string& where,
                               const std::vector<double>& values) {
  for (size_t c = 0; c < values.size(); ++c) {
    if (!std::isfinite(values[c])) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%ssoft-DTW value overflowed at channel %d (%g): input values are "
          "too large",
          where, static_cast<int>(c), values[c]));
    }
  }
  return absl::OkStatus();
}

double JobCost(const Job& job) {
  return static_cast<double>(job.n) * job.m * PaddedStride(job.channels);
}

}  // namespace

absl::StatusOr<std::vector<double>> SoftDtw(const double* x, int n,
                                            const double* y, int m,
                                            int channels, double gamma,
                                            Isa isa) {
  return internal::SoftDtwWithKernel(x, n, y, m, channels, gamma, isa,
                                     KernelChoice::kAuto);
}

namespace internal {

absl::StatusOr<std::vector<double>> SoftDtwWithKernel(const double* x, int n,
                                                      const double* y, int m,
                                                      int channels,
                                                      double gamma, Isa isa,
                                                      KernelChoice choice) {
  if (absl::Status s = CheckGamma(gamma); !s.ok()) return s;
  if (absl::Status s = CheckChannels(channels); !s.ok()) return s;
  if (absl::Status s = CheckSequence("", "x", x, n, channels); !s.ok())
    return s;
  if (absl::Status s = CheckSequence("", "y", y, m, channels); !s.ok())
    return s;
  absl::StatusOr<KernelSet> kernels = ResolveKernels(isa);
  if (!kernels.ok()) return kernels.status();

  std::vector<double> result(channels);
  const Job job{x, n, y, m, channels, result.data()};
  if (choice == KernelChoice::kScaled && !ScaledApplies(job, gamma)) {
    return absl::FailedPreconditionError(
        "the scaled soft-DTW kernel does not apply: costs / gamma too large");
  }
  std::vector<double> scratch;
  RunJob(*kernels, choice, job, gamma, &scratch);
  if (absl::Status s = CheckFiniteResult("", result); !s.ok()) return s;
  return result;
}

}  // namespace internal

absl::StatusOr<std::vector<std::vector<double>>> SoftDtwTargets(
    const std::vector<SeriesPair>& pairs, int channels,
    const Options& options) {
  if (absl::Status s = CheckGamma(options.gamma); !s.ok()) return s;
  if (absl::Status s = CheckChannels(channels); !s.ok()) return s;
  if (options.num_threads < 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "soft-DTW num_threads must be >= 0 (0 = hardware), got %d",
        options.num_threads));
  }
  for (size_t p = 0; p < pairs.size(); ++p) {
    const std::string where = absl::StrFormat("pair %d: ", p);
    const SeriesPair& pair = pairs[p];
    if (absl::Status s = CheckSequence(where, "x", pair.x, pair.n, channels);
        !s.ok()) {
      return s;
    }
    if (absl::Status s = CheckSequence(where, "y", pair.y, pair.m, channels);
        !s.ok()) {
      return s;
    }
  }
  absl::StatusOr<KernelSet> kernels = ResolveKernels(options.isa);
  if (!kernels.ok()) return kernels.status();

  std::vector<std::vector<double>> result(pairs.size(),
                                          std::vector<double>(channels));
  std::vector<Job> jobs;
  for (size_t p = 0; p < pairs.size(); ++p) {
    const SeriesPair& pair = pairs[p];
    jobs.push_back(
        Job{pair.x, pair.n, pair.y, pair.m, channels, result[p].data()});
  }

  // Extra terms, one per distinct sequence (divergence) or length pair
  // (debiased). `extra` is sized before jobs point into it.
  using SeqKey = std::pair<const double*, int>;
  std::map<SeqKey, size_t> self_index;
  std::map<std::pair<int, int>, size_t> zero_index;
  if (options.mode == TargetMode::kDivergence) {
    for (const SeriesPair& pair : pairs) {
      self_index.emplace(SeqKey{pair.x, pair.n}, self_index.size());
      self_index.emplace(SeqKey{pair.y, pair.m}, self_index.size());
    }
  } else if (options.mode == TargetMode::kDebiased) {
    for (const SeriesPair& pair : pairs) {
      zero_index.emplace(std::make_pair(pair.n, pair.m), zero_index.size());
    }
  }
  std::vector<std::vector<double>> extra(self_index.size() + zero_index.size());
  for (const auto& [key, index] : self_index) {
    extra[index].resize(channels);
    jobs.push_back(Job{key.first, key.second, key.first, key.second, channels,
                       extra[index].data()});
  }
  for (const auto& [lengths, index] : zero_index) {
    // The zero baseline is the same for every channel: one channel suffices.
    std::vector<double>& slot = extra[self_index.size() + index];
    slot.resize(1);
    jobs.push_back(
        Job{nullptr, lengths.first, nullptr, lengths.second, 1, slot.data()});
  }

  // Largest jobs first so the threads finish together.
  std::stable_sort(jobs.begin(), jobs.end(), [](const Job& a, const Job& b) {
    return JobCost(a) > JobCost(b);
  });
  const int threads = internal::ResolveThreadCount(options.num_threads);
  std::vector<std::vector<double>> scratch(
      std::min<size_t>(std::max(threads, 1), std::max<size_t>(jobs.size(), 1)));
  internal::ParallelFor(static_cast<int>(jobs.size()), threads,
                        [&](int job, int worker) {
                          RunJob(*kernels, KernelChoice::kAuto, jobs[job],
                                 options.gamma, &scratch[worker]);
                        });

  for (size_t p = 0; p < pairs.size(); ++p) {
    const SeriesPair& pair = pairs[p];
    std::vector<double>& values = result[p];
    if (options.mode == TargetMode::kDivergence) {
      const std::vector<double>& xx = extra[self_index.at({pair.x, pair.n})];
      const std::vector<double>& yy = extra[self_index.at({pair.y, pair.m})];
      for (int c = 0; c < channels; ++c) {
        values[c] -= 0.5 * (xx[c] + yy[c]);
      }
    } else if (options.mode == TargetMode::kDebiased) {
      const double zero =
          extra[self_index.size() + zero_index.at({pair.n, pair.m})][0];
      for (double& v : values) v -= zero;
    }
    if (absl::Status s =
            CheckFiniteResult(absl::StrFormat("pair %d: ", p), values);
        !s.ok()) {
      return s;
    }
  }
  return result;
}

}  // namespace motionedit::softdtw
