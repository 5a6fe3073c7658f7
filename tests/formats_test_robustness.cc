// Parsers fail cleanly (a status, no crash) on truncated and corrupted input.
// Most useful under MOTIONEDIT_SANITIZE=ON.
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "model/motion/amass_npz.h"
#include "model/motion/bvh.h"
#include "model/io/npy.h"
#include "model/io/npz.h"
#include "model/io/safetensors.h"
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
  const std::string good = *io::SerializeNpy(io::NpyArray{{4, 5}, std::vector<double>(20, 1.5), ""});
  Torture(good, [](const std::string& b) { return io::ParseNpy(b).ok(); });
  Torture(good, [](const std::string& b) { return io::ParseNpyStringScalar(b).ok(); });
}

TEST(RobustnessTest, SafeTensors) {
  io::TensorMap t;
  t["a"] = io::TensorData::FromFloats({2, 3}, {1, 2, 3, 4, 5, 6});
  t["b"] = io::TensorData::FromInt64s({2}, {7, 8});
  const std::string good = *io::SerializeSafeTensors(t, {{"k", "v"}});
  Torture(good, [](const std::string& b) {
    auto f = io::SafeTensorsFile::Parse(b);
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
    const std::string good = *io::ReadFileBytes(path);
    Torture(good, [](const std::string& b) {
      auto npz = io::NpzReader::FromBuffer(b, "fuzz");
      if (!npz.ok()) return false;
      return MotionFromAmassNpz(*npz).ok();
    }, 200);
  }
}

// Regressions from the fuzz targets' work (fuzz/, scripts/fuzz): the npz case
// was found by fuzz_npz; the BVH cases by reading the parser while writing
// fuzz_bvh, and confirmed with it.

// fuzz_npz: member "a.npy.npy" was listed as key "a.npy", but Contains, Read
// and ReadBytes stripped ".npy" from the key asked for and found nothing.
TEST(RobustnessTest, NpzKeyEndingInNpyIsReadable) {
  using namespace std::string_literals;
  // A stored zip whose one member "a.npy.npy" holds the .npy of [2.5].
  const std::string zip =
      "PK\x03\x04\x14\x00\x00\x00\x00\x00\x00\x00!\x00\xd8\xd4~<E\x00\x00\x00" "E\x00\x00\x00\x09\x00\x00\x00"
      "a.npy.npy\x93NUMPY\x01\x00" "3\x00{'descr':'<f8','fortran_order':False,'shape':(1,)}\x0a"
      "\x00\x00\x00\x00\x00\x00\x04@"
      "PK\x01\x02\x14\x03\x14\x00\x00\x00\x00\x00\x00\x00!\x00\xd8\xd4~<E\x00\x00\x00" "E\x00\x00\x00\x09\x00\x00"
      "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x01\x00\x00\x00\x00" "a.npy.npy"
      "PK\x05\x06\x00\x00\x00\x00\x01\x00\x01\x00" "7\x00\x00\x00l\x00\x00\x00\x00\x00"s;
  ASSERT_EQ(zip.size(), 185u);
  auto npz = io::NpzReader::FromBuffer(zip, "a.npz");
  ASSERT_TRUE(npz.ok()) << npz.status();
  ASSERT_EQ(npz->keys(), std::vector<std::string>{"a.npy"});
  for (const std::string& key : npz->keys()) {
    EXPECT_TRUE(npz->Contains(key));
    auto a = npz->Read(key);
    ASSERT_TRUE(a.ok()) << a.status();
    EXPECT_EQ(a->data, std::vector<double>{2.5});
  }
  EXPECT_TRUE(npz->Read("a.npy.npy").ok());  // the member's own name, suffix dropped
  EXPECT_FALSE(npz->Contains("a"));
}

// The SMPL hierarchy below the root, no channels: each BVH below adds the root.
constexpr char kBvhBelowRoot[] =
    "JOINT left_hip { OFFSET 0 0 0 JOINT left_knee { OFFSET 0 0 0 JOINT left_ankle { OFFSET 0 0 0 "
    "JOINT left_foot { OFFSET 0 0 0 } } } } JOINT right_hip { OFFSET 0 0 0 JOINT right_knee { OFFSET 0 0 0 "
    "JOINT right_ankle { OFFSET 0 0 0 JOINT right_foot { OFFSET 0 0 0 } } } } JOINT spine1 { OFFSET 0 0 0 "
    "JOINT spine2 { OFFSET 0 0 0 JOINT spine3 { OFFSET 0 0 0 JOINT neck { OFFSET 0 0 0 JOINT head { OFFSET 0 0 0 } } "
    "JOINT left_collar { OFFSET 0 0 0 JOINT left_shoulder { OFFSET 0 0 0 JOINT left_elbow { OFFSET 0 0 0 "
    "JOINT left_wrist { OFFSET 0 0 0 } } } } JOINT right_collar { OFFSET 0 0 0 JOINT right_shoulder { OFFSET 0 0 0 "
    "JOINT right_elbow { OFFSET 0 0 0 JOINT right_wrist { OFFSET 0 0 0 } } } } } } } ";

// With no CHANNELS anywhere no value bounds "Frames:", and 780 bytes
// asked for a 1 TB motion (ASan: out of memory; a plain build: bad_alloc).
TEST(RobustnessTest, BvhWithoutChannelsIsAnError) {
  const std::string bvh = std::string("HIERARCHY ROOT pelvis { OFFSET 0 0 0 ") + kBvhBelowRoot +
                          "} MOTION Frames: 2000000000 Frame Time: 0.04\n";
  auto b = ParseBvh(bvh, "bare.bvh");
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("no CHANNELS"), std::string::npos) << b.status();
}

// Finite values that overflow (position 1e308 minus offset -1e308)
// or a denormal Frame Time gave a motion with non-finite trans or frame rate.
TEST(RobustnessTest, BvhMotionIsValidated) {
  const std::string overflow = std::string("HIERARCHY ROOT pelvis { OFFSET -1e308 0 0 CHANNELS 1 Xposition ") +
                               kBvhBelowRoot + "} MOTION Frames: 1 Frame Time: 0.04 1e308\n";
  auto a = ParseBvh(overflow, "overflow.bvh");
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("trans has a non-finite value"), std::string::npos) << a.status();
  const std::string fast = std::string("HIERARCHY ROOT pelvis { OFFSET 0 0 0 CHANNELS 1 Xposition ") +
                           kBvhBelowRoot + "} MOTION Frames: 1 Frame Time: 1e-320 0\n";
  auto b = ParseBvh(fast, "fast.bvh");
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("frame rate"), std::string::npos) << b.status();
  const std::string fine = std::string("HIERARCHY ROOT pelvis { OFFSET 0 0 0 CHANNELS 1 Xposition ") +
                           kBvhBelowRoot + "} MOTION Frames: 2 Frame Time: 0.04 1 2\n";
  auto c = ParseBvh(fine, "fine.bvh");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->motion.num_frames, 2);
}

}  // namespace
}  // namespace motionedit::motion
