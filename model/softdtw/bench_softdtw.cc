// softdtw_bench: throughput of the soft-DTW forward pass, in cells per second
// (cells = channels x n x m), for the scalar per-channel reference, the
// vectorised kernels on one thread (every ISA variant this CPU runs; the
// scaled kernel SoftDtw uses and the log-domain fallback) and the batched +
// threaded SoftDtwTargets; speed-ups are against the scalar
// reference measured in the same run.
//
//   softdtw_bench [--frames=300] [--channels=126] [--pairs=16] [--threads=0]
//                 [--gamma=10] [--min_seconds=1]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "model/softdtw/dispatch.h"
#include "model/softdtw/softdtw.h"

ABSL_FLAG(int, frames, 300, "frames of each sequence");
ABSL_FLAG(int, channels, 126, "channels (joint rotation features)");
ABSL_FLAG(int, pairs, 16, "pairs in the batched run");
ABSL_FLAG(int, threads, 0, "threads of the batched run (0 = hardware)");
ABSL_FLAG(double, gamma, 10.0, "soft-min temperature");
ABSL_FLAG(double, min_seconds, 1.0, "shortest timing per figure");

namespace motionedit::softdtw {
namespace {

struct Flags {
  int frames, channels, pairs, threads;
  double gamma, min_seconds;
};

Flags ParseFlags(int argc, char** argv) {
  absl::SetProgramUsageMessage("softdtw_bench [--frames=N] [--channels=N] [--pairs=N] [--threads=N] [--gamma=G] [--min_seconds=S]");
  if (absl::ParseCommandLine(argc, argv).size() > 1) {
    std::fprintf(stderr, "softdtw_bench takes no positional arguments\n");
    std::exit(2);
  }
  Flags f{absl::GetFlag(FLAGS_frames), absl::GetFlag(FLAGS_channels), absl::GetFlag(FLAGS_pairs),
          absl::GetFlag(FLAGS_threads), absl::GetFlag(FLAGS_gamma),    absl::GetFlag(FLAGS_min_seconds)};
  if (f.frames <= 0 || f.channels <= 0 || f.pairs <= 0 || f.threads < 0 || !(f.gamma > 0) || !(f.min_seconds > 0)) {
    std::fprintf(stderr, "softdtw_bench: sizes, --gamma and --min_seconds must be positive\n");
    std::exit(2);
  }
  return f;
}

// Smooth values in [-1, 1], like 6D rotation features.
std::vector<double> MotionLike(int frames, int channels, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 6.283185307179586);
  std::uniform_real_distribution<double> freq(0.01, 0.08);
  std::vector<double> v(static_cast<size_t>(frames) * channels);
  for (int c = 0; c < channels; ++c) {
    const double p = phase(rng), w = freq(rng);
    for (int t = 0; t < frames; ++t) v[t * channels + c] = std::sin(w * t + p);
  }
  return v;
}

// Mean seconds per call of fn, over at least one call and `min_seconds`.
double TimePerCall(const std::function<void()>& fn, double min_seconds) {
  using Clock = std::chrono::steady_clock;
  int calls = 0;
  const Clock::time_point start = Clock::now();
  double elapsed = 0.0;
  do {
    fn();
    ++calls;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < min_seconds);
  return elapsed / calls;
}

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) return line.substr(colon + 2);
    }
  }
  return "unknown";
}

double MaxRelativeDifference(const std::vector<double>& a,
                             const std::vector<double>& b) {
  double worst = 0.0;
  for (size_t k = 0; k < a.size(); ++k) {
    worst =
        std::max(worst, std::abs(a[k] - b[k]) / std::max(1.0, std::abs(b[k])));
  }
  return worst;
}

int Main(int argc, char** argv) {
  const Flags f = ParseFlags(argc, argv);
  const int threads = f.threads > 0
                          ? f.threads
                          : std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::vector<double>> xs, ys;
  for (int p = 0; p < f.pairs; ++p) {
    xs.push_back(MotionLike(f.frames, f.channels, 2 * p + 1));
    ys.push_back(MotionLike(f.frames, f.channels, 2 * p + 2));
  }
  const double cells = static_cast<double>(f.channels) * f.frames *
                       static_cast<double>(f.frames);
  std::printf("soft-DTW forward: %d channels x %d x %d frames, gamma %g\n",
              f.channels, f.frames, f.frames, f.gamma);
  std::printf("cpu: %s, %u hardware threads, best kernel %s\n",
              CpuModel().c_str(), std::thread::hardware_concurrency(),
              std::string(IsaName(BestIsa())).c_str());

  // Scalar per-channel reference.
  std::vector<double> scalar_values;
  const double scalar_s = TimePerCall(
      [&] {
        scalar_values =
            SoftDtwScalarReference(xs[0].data(), f.frames, ys[0].data(),
                                   f.frames, f.channels, f.gamma);
      },
      f.min_seconds);
  const double scalar_rate = cells / scalar_s;
  std::printf("scalar: %.1f Mcells/s\n", scalar_rate / 1e6);

  // The vectorised kernels on one thread, every variant this CPU runs: the
  // scaled (exp-domain) kernel SoftDtw uses, and the log-domain fallback.
  double best_single_rate = 0.0;
  for (Isa isa : {Isa::kBaseline, Isa::kAvx2}) {
    if (!IsaSupported(isa)) continue;
    for (internal::KernelChoice kernel : {internal::KernelChoice::kScaled,
                                          internal::KernelChoice::kLogDomain}) {
      const bool scaled = kernel == internal::KernelChoice::kScaled;
      std::vector<double> values;
      const double s = TimePerCall(
          [&] {
            values = *internal::SoftDtwWithKernel(
                xs[0].data(), f.frames, ys[0].data(), f.frames, f.channels,
                f.gamma, isa, kernel);
          },
          f.min_seconds);
      const double rate = cells / s;
      if (scaled) best_single_rate = std::max(best_single_rate, rate);
      std::printf("%s (%s): %.1f Mcells/s (%.1fx scalar, max rel diff %.1e)\n",
                  scaled ? "vectorised" : "vectorised log-domain fallback",
                  std::string(IsaName(isa)).c_str(), rate / 1e6,
                  rate / scalar_rate,
                  MaxRelativeDifference(values, scalar_values));
    }
  }

  // Batched + threaded.
  std::vector<SeriesPair> pairs;
  for (int p = 0; p < f.pairs; ++p) {
    pairs.push_back({xs[p].data(), f.frames, ys[p].data(), f.frames});
  }
  Options options;
  options.gamma = f.gamma;
  options.num_threads = threads;
  std::vector<std::vector<double>> batch;
  const double batch_s =
      TimePerCall([&] { batch = *SoftDtwTargets(pairs, f.channels, options); },
                  f.min_seconds);
  const double batch_rate = cells * f.pairs / batch_s;
  std::printf(
      "batched+threaded (%s, %d pairs, %d threads): %.1f Mcells/s "
      "(max rel diff %.1e)\n",
      std::string(IsaName(BestIsa())).c_str(), f.pairs, threads,
      batch_rate / 1e6, MaxRelativeDifference(batch[0], scalar_values));
  std::printf("speedup (vectorised, 1 thread): %.1fx\n",
              best_single_rate / scalar_rate);
  std::printf("speedup: %.1fx\n", batch_rate / scalar_rate);
  return 0;
}

}  // namespace
}  // namespace motionedit::softdtw

int main(int argc, char** argv) {
  return motionedit::softdtw::Main(argc, argv);
}
