// A small deterministic random generator for the synthetic dataset: the same
// seed gives the same numbers on every platform and standard library (unlike
// std::uniform_real_distribution). Not thread-safe; use one per thread/sample.
#ifndef MOTIONEDIT_MODEL_DATA_RNG_H_
#define MOTIONEDIT_MODEL_DATA_RNG_H_

#include <cmath>
#include <cstdint>
#include <vector>

namespace motionedit::data {

// SplitMix64 step: mixes a 64-bit value into a well-distributed one.
inline uint64_t Mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(Mix64(seed)) {}
  // Derives an independent generator for item `index` of a stream.
  static Rng For(uint64_t seed, uint64_t stream, uint64_t index) {
    return Rng(Mix64(seed ^ Mix64(stream * 0x632be59bd9b4e019ULL + index)));
  }
  uint64_t Next() { return state_ = Mix64(state_); }
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n).
  int Int(int n) { return static_cast<int>(Uniform() * n); }
  bool Chance(double p) { return Uniform() < p; }
  // Standard normal (Box-Muller).
  double Normal() {
    const double u1 = 1.0 - Uniform(), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  template <typename T>
  const T& Pick(const std::vector<T>& v) { return v[Int(static_cast<int>(v.size()))]; }

 private:
  uint64_t state_;
};

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_RNG_H_
