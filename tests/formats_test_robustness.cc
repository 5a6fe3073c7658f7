// Parsers fail cleanly (a status, no crash) on truncated and corrupted input.
// Most useful under MOTIONEDIT_SANITIZE=ON.
#include <random>
#include <string>

#include "gtest/gtest.h"
#include "model/motion/amass_npz.h"
#include "model/motion/bvh.h"
#include "model/motion/npy.h"
#include "model/motion/npz.h"
#include "model/motion/safetensors.h"
#include "tests/formats_test_helpers.h"
#include "tests/test_util.h"

namespace motionedit::motion {
namespace {

// Calls parse on every prefix of `good` and on `flips` copies with random
// bytes changed; the parser must return (ok or not) without crashing.
template <typename Parse>
void Torture(const std::string& good, Parse parse, int flips = 300) {
  for (size_t n = 0; n < good.size(); n += std::max<size_t>(1, good.size() / 400))
    (void)parse(good.substr(0, n));
  std::mt19937 rng(42);
  for (int i = 0; i < flips; ++i) {
    std::string bad = good;
    const int changes = 1 + static_cast<int>(rng() % 4);
    for (int c = 0; c < changes; ++c) bad[rng() % bad.size()] = static_cast<char>(rng() & 0xFF);
    (void)parse(bad);
  }
}

TEST(RobustnessTest, Npy) {
  const std::string good = *SerializeNpy(NpyArray{{4, 5}, std::vector<double>(20, 1.5), ""});
  Torture(good, [](const std::string& b) { return ParseNpy(b).ok(); });
  Torture(good, [](const std::string& b) { return ParseNpyStringScalar(b).ok(); });
}

TEST(RobustnessTest, SafeTensors) {
  TensorMap t;
  t["a"] = TensorData::FromFloats({2, 3}, {1, 2, 3, 4, 5, 6});
  t["b"] = TensorData::FromInt64s({2}, {7, 8});
  const std::string good = *SerializeSafeTensors(t, {{"k", "v"}});
  Torture(good, [](const std::string& b) {
    auto f = SafeTensorsFile::Parse(b);
    if (f.ok())
      for (const auto& [name, tensor] : f->tensors()) (void)tensor.ToDoubles();
    return f.ok();
  });
}

TEST(RobustnessTest, Bvh) {
  const std::string good =
      *FormatBvh(::motionedit::testing::WavyMotion(3, 30), Skeleton::Default());
  Torture(good, [](const std::string& b) { return ParseBvh(b).ok(); }, 100);
}

TEST(RobustnessTest, Npz) {
  const std::string dir = ::motionedit::testing::MakeTempDir("robust_npz");
  for (bool compressed : {false, true}) {
    const std::string path = dir + "/m.npz";
    ASSERT_TRUE(WriteAmassNpz(path, ::motionedit::testing::WavyMotion(4, 30), Skeleton::Default(),
                              {compressed, {}})
                    .ok());
    const std::string good = *ReadFileBytes(path);
    Torture(good, [](const std::string& b) {
      auto npz = NpzReader::FromBuffer(b, "fuzz");
      if (!npz.ok()) return false;
      return MotionFromAmassNpz(*npz).ok();
    }, 200);
  }
}

}  // namespace
}  // namespace motionedit::motion
