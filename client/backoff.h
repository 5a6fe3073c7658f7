// Exponential backoff with jitter, the shape of gRPC's connection backoff:
// the n-th wait is min(initial × 2^n, max), scaled by a random factor in
// [1 − jitter, 1 + jitter], so that clients that failed together (a replica
// went away under all of them) do not all retry at the same instant.
//
// Ownership: a value. Thread-safety: none; one retry loop owns one.
#ifndef MOTIONEDIT_CLIENT_BACKOFF_H_
#define MOTIONEDIT_CLIENT_BACKOFF_H_

#include <cstdint>
#include <random>

namespace motionedit::client {

class Backoff {
 public:
  // `seed` 0 draws one from std::random_device.
  Backoff(double initial_s, double max_s, double jitter = 0.2, uint64_t seed = 0);
  // The next wait, seconds.
  double Next();

 private:
  double current_, max_, jitter_;
  std::mt19937_64 rng_;
};

}  // namespace motionedit::client

#endif  // MOTIONEDIT_CLIENT_BACKOFF_H_
