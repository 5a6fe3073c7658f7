#include "client/backoff.h"

#include <algorithm>

namespace motionedit::client {

Backoff::Backoff(double initial_s, double max_s, double jitter, uint64_t seed)
    : current_(initial_s), max_(std::max(initial_s, max_s)), jitter_(std::clamp(jitter, 0.0, 1.0)),
      rng_(seed != 0 ? seed : std::random_device{}()) {}

double Backoff::Next() {
  std::uniform_real_distribution<double> factor(1.0 - jitter_, 1.0 + jitter_);
  const double wait = current_ * factor(rng_);
  current_ = std::min(current_ * 2, max_);
  return wait;
}

}  // namespace motionedit::client
