// Helpers shared by the formats_test*.cc files (and cli_test.cc): synthetic
// motions and running NumPy fixtures through /usr/bin/python3.
// Not thread-safe; tests call them from one thread.
#ifndef MOTIONEDIT_TESTS_FORMATS_TEST_HELPERS_H_
#define MOTIONEDIT_TESTS_FORMATS_TEST_HELPERS_H_

#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "model/motion/motion.h"
#include "model/motion/rotation.h"
#include "tests/test_util.h"

namespace motionedit::testing {

inline constexpr char kSystemPython[] = "/usr/bin/python3";

// True when /usr/bin/python3 exists and imports numpy.
inline bool HavePythonNumpy() {
  static const bool have = [] {
    std::string out;
    return RunCommand(std::string(kSystemPython) + " -c 'import numpy'", &out) == 0;
  }();
  return have;
}

// Runs a Python script (written to DIR/NAME.py); returns its exit status and
// its output in *output.
inline int RunPython(const std::string& dir, const std::string& name, const std::string& script,
                     std::string* output) {
  const std::string path = dir + "/" + name + ".py";
  std::ofstream(path) << script;
  return RunCommand(std::string(kSystemPython) + " " + path, output);
}

// A smooth, non-trivial motion: an upright body (root Rx(+90 deg), heading 0,
// starting at x = y = 0) turning and swaying, with every joint rotating by up
// to about `amplitude` radians. Deterministic for a seed.
inline motion::Motion WavyMotion(int num_frames, double fps, unsigned seed = 1,
                                 double amplitude = 1.2) {
  using motion::Vec3;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> axis(motion::kNumJoints), phase(motion::kNumJoints);
  for (int j = 0; j < motion::kNumJoints; ++j) {
    axis[j] = {u(rng), u(rng), u(rng)};
    phase[j] = {u(rng) * 3, u(rng) * 3, u(rng) * 3};
  }
  motion::Motion m = motion::Motion::Zeros(num_frames, fps);
  for (int f = 0; f < num_frames; ++f) {
    const double t = f / fps;
    for (int j = 1; j < motion::kNumJoints; ++j) {
      const Vec3 a = axis[j], p = phase[j];
      m.SetRotation(f, j,
                    {amplitude * a.x * std::sin(2.1 * t + p.x), amplitude * a.y * std::sin(1.7 * t + p.y),
                     amplitude * a.z * std::sin(1.3 * t + p.z)});
    }
    // Root: heading turns slowly, body tilts a little; frame 0 is exactly Rx(90).
    const motion::Mat3 root = motion::RotZ(0.8 * t) * motion::RotX(1.5707963267948966) *
                              motion::RotX(0.2 * std::sin(3.0 * t)) *
                              motion::RotZ(0.15 * std::sin(2.0 * t));
    m.SetRotation(f, 0, motion::MatrixToAxisAngle(root));
    m.SetTranslation(f, {0.9 * std::sin(0.7 * t), 1.1 * t, 0.92 + 0.03 * std::sin(5.0 * t)});
  }
  return m;
}

// Largest rotation-matrix difference between the poses of two motions of the
// same size (infinity when the sizes differ).
inline double MaxRotationDiff(const motion::Motion& a, const motion::Motion& b) {
  if (a.num_frames != b.num_frames) return INFINITY;
  double worst = 0;
  for (int f = 0; f < a.num_frames; ++f)
    for (int j = 0; j < motion::kNumJoints; ++j)
      worst = std::max(worst, motion::AxisAngleToMatrix(a.Rotation(f, j))
                                  .MaxAbsDiff(motion::AxisAngleToMatrix(b.Rotation(f, j))));
  return worst;
}

inline double MaxTranslationDiff(const motion::Motion& a, const motion::Motion& b) {
  if (a.trans.size() != b.trans.size()) return INFINITY;
  double worst = 0;
  for (size_t i = 0; i < a.trans.size(); ++i) worst = std::max(worst, std::abs(a.trans[i] - b.trans[i]));
  return worst;
}

}  // namespace motionedit::testing

#endif  // MOTIONEDIT_TESTS_FORMATS_TEST_HELPERS_H_
