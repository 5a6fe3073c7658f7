// motion_file: dispatch by extension and the N x 207 features .npy.
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/motion/motion_file.h"
#include "model/io/npy.h"
#include "tests/formats_test_helpers.h"
#include "tests/test_util.h"

namespace motionedit::motion {
namespace {

using ::motionedit::testing::MakeTempDir;
using ::motionedit::testing::MaxRotationDiff;
using ::motionedit::testing::MaxTranslationDiff;
using ::motionedit::testing::WavyMotion;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(MotionFileTest, FormatFromExtension) {
  EXPECT_EQ(*MotionFormatFromPath("a/b.npz"), MotionFormat::kAmassNpz);
  EXPECT_EQ(*MotionFormatFromPath("B.NPZ"), MotionFormat::kAmassNpz);
  EXPECT_EQ(*MotionFormatFromPath("x.npy"), MotionFormat::kFeaturesNpy);
  EXPECT_EQ(*MotionFormatFromPath("/tmp/walk.bvh"), MotionFormat::kBvh);
  for (const char* bad : {"walk.fbx", "walk", "dir.npz/walk", ""}) {
    auto f = MotionFormatFromPath(bad);
    ASSERT_FALSE(f.ok()) << bad;
    EXPECT_THAT(f.status().message(), HasSubstr(".npz"));
    EXPECT_THAT(f.status().message(), HasSubstr(".npy"));
    EXPECT_THAT(f.status().message(), HasSubstr(".bvh"));
  }
  EXPECT_FALSE(ReadMotionFile("walk.fbx").ok());
  EXPECT_FALSE(WriteMotionFile("walk.fbx", WavyMotion(2, 30), Skeleton::Default()).ok());
}

TEST(MotionFileTest, NpzAndBvhDispatch) {
  const std::string dir = MakeTempDir("motion_file_dispatch");
  const Motion m = WavyMotion(20, 50);
  for (const char* name : {"/m.npz", "/m.bvh"}) {
    const std::string path = dir + name;
    ASSERT_TRUE(WriteMotionFile(path, m, Skeleton::Default()).ok()) << path;
    auto loaded = LoadMotionFile(path);
    ASSERT_TRUE(loaded.ok()) << loaded.status();
    EXPECT_EQ(loaded->motion.num_frames, 20);
    EXPECT_EQ(loaded->motion.fps, 50);
    EXPECT_LT(MaxRotationDiff(m, loaded->motion), 1e-5) << path;
    EXPECT_LT(MaxTranslationDiff(m, loaded->motion), 1e-5) << path;
    EXPECT_EQ(loaded->skeleton.has_value(), std::string(name) == "/m.bvh");
  }
  WriteOptions compressed;
  compressed.compress_npz = true;
  ASSERT_TRUE(WriteMotionFile(dir + "/c.npz", m, Skeleton::Default(), compressed).ok());
  auto c = ReadMotionFile(dir + "/c.npz");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->poses, m.poses);
}

TEST(MotionFileTest, FeaturesNpy) {
  const std::string dir = MakeTempDir("motion_file_features");
  const Motion m = WavyMotion(25, 30, /*seed=*/2, /*amplitude=*/0.8);
  ASSERT_TRUE(WriteMotionFile(dir + "/f.npy", m, Skeleton::Default()).ok());
  auto raw = io::ReadNpyFile(dir + "/f.npy");
  ASSERT_TRUE(raw.ok());
  EXPECT_THAT(raw->shape, ElementsAre(25, 207));
  EXPECT_EQ(raw->dtype, "<f4");
  auto features = ReadFeaturesNpy(dir + "/f.npy", 20);
  ASSERT_TRUE(features.ok()) << features.status();
  EXPECT_EQ(features->num_frames, 25);
  EXPECT_EQ(features->fps, 20);

  ReadOptions options;
  options.features_fps = 30;
  options.placement = PlacementOf(m);
  auto back = ReadMotionFile(dir + "/f.npy", options);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->num_frames, 25);
  EXPECT_EQ(back->fps, 30);
  EXPECT_LT(MaxRotationDiff(m, *back), 1e-3);
  EXPECT_LT(MaxTranslationDiff(m, *back), 1e-3);

  // Wrong shape and non-finite values are reported with the path.
  ASSERT_TRUE(io::WriteNpyFile(dir + "/bad.npy", io::NpyArray{{2, 206}, std::vector<double>(412), ""}).ok());
  auto bad = ReadFeaturesNpy(dir + "/bad.npy");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("(2, 206)"));
  EXPECT_THAT(bad.status().message(), HasSubstr("bad.npy"));
  io::NpyArray nan{{1, 207}, std::vector<double>(207, 0.0), ""};
  nan.data[100] = NAN;
  ASSERT_TRUE(io::WriteNpyFile(dir + "/nan.npy", nan).ok());
  auto n = ReadFeaturesNpy(dir + "/nan.npy");
  ASSERT_FALSE(n.ok());
  EXPECT_THAT(n.status().message(), HasSubstr("nan.npy"));
  EXPECT_FALSE(ReadFeaturesNpy(dir + "/absent.npy").ok());
}

}  // namespace
}  // namespace motionedit::motion
