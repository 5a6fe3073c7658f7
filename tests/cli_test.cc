// The `motionedit` CLI: help, convert between formats, resampling, errors.
#include <algorithm>
#include <array>
#include <fstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/motion/amass_npz.h"
#include "model/motion/kinematics.h"
#include "model/io/npz.h"
#include "model/motion/skeleton.h"
#include "tests/formats_test_helpers.h"
#include "tests/cli_test_fixture.h"
#include "tests/test_util.h"

namespace motionedit {
namespace {

using motion::Motion;
using motion::Skeleton;
using ::motionedit::testing::BinaryPath;
using ::motionedit::testing::MakeTempDir;
using ::motionedit::testing::MaxRotationDiff;
using ::motionedit::testing::MaxTranslationDiff;
using ::motionedit::testing::RunCommand;
using ::motionedit::testing::WavyMotion;
using ::testing::HasSubstr;
using ::testing::StartsWith;

class CliTest : public testing::CliFixture {};

TEST_F(CliTest, HelpListsSubcommands) {
  EXPECT_EQ(Run("help"), 0);
  EXPECT_THAT(output_, HasSubstr("convert"));
  EXPECT_THAT(output_, HasSubstr("edit"));  // mentioned as coming later
  EXPECT_EQ(Run("--help"), 0);
  EXPECT_THAT(output_, HasSubstr("convert"));
  EXPECT_EQ(Run("help convert"), 0);
  EXPECT_THAT(output_, HasSubstr("--fps"));
  EXPECT_EQ(Run("convert --help"), 0);
  EXPECT_THAT(output_, HasSubstr("--skeleton"));
}

TEST_F(CliTest, UsageErrorsAreOneLineWithExitCode2) {
  EXPECT_EQ(Run(""), 2);
  EXPECT_EQ(Run("frobnicate"), 2);
  ExpectOneLineError();
  EXPECT_THAT(output_, HasSubstr("frobnicate"));
  EXPECT_EQ(Run("convert"), 2);
  ExpectOneLineError();
  EXPECT_EQ(Run("convert a.npz"), 2);
  ExpectOneLineError();
  EXPECT_EQ(Run("convert a.npz b.txt"), 2);
  ExpectOneLineError();
  EXPECT_THAT(output_, HasSubstr(".bvh"));
  EXPECT_EQ(Run("convert a.npz b.bvh --fps abc"), 2);
  ExpectOneLineError();
  EXPECT_EQ(Run("convert a.npz b.bvh --fps -5"), 2);
  ExpectOneLineError();
  EXPECT_EQ(Run("convert a.npz b.bvh --fps"), 2);
  ExpectOneLineError();
  EXPECT_EQ(Run("convert a.npz b.bvh --bogus 1"), 2);
  ExpectOneLineError();
  EXPECT_THAT(output_, HasSubstr("--bogus"));
}

// The flags are one absl registry: a name takes dashes or underscores, each
// subcommand accepts only its own flags, and values are typed.
TEST_F(CliTest, FlagsTakeDashesOrUnderscoresAndOnlyTheirCommands) {
  const Motion m = WavyMotion(12, 30);
  ASSERT_TRUE(motion::WriteAmassNpz(Path("in.npz"), m, Skeleton::Default()).ok());
  const std::string convert = "convert " + Path("in.npz") + " " + Path("out.bvh");
  EXPECT_EQ(Run(convert + " --features_fps abc"), 2);
  ExpectOneLineError();
  EXPECT_THAT(output_, HasSubstr("'--features_fps' expects a number, got 'abc'"));
  EXPECT_EQ(Run(convert + " --features-fps=-1"), 2);
  EXPECT_THAT(output_, HasSubstr("--features-fps must be > 0"));
  EXPECT_EQ(Run(convert + " --features-fps=inf"), 2);
  EXPECT_THAT(output_, HasSubstr("expects a number"));
  // --instruction is a flag of `edit`, not of `convert`.
  EXPECT_EQ(Run(convert + " --instruction hello"), 2);
  ExpectOneLineError();
  EXPECT_THAT(output_, HasSubstr("unknown flag '--instruction' for 'convert'"));
  EXPECT_EQ(Run("render " + Path("in.npz") + " --out " + Path("x.png") + " --width 2.5"), 2);
  EXPECT_THAT(output_, HasSubstr("'--width' expects a whole number"));
  EXPECT_EQ(Run(convert + " --compress=maybe"), 2);
  EXPECT_THAT(output_, HasSubstr("'--compress' expects true or false"));
  // Both spellings and both boolean forms work.
  ASSERT_EQ(Run("convert " + Path("in.npz") + " " + Path("plain.npz") + " --compress=false --features_fps 30"), 0)
      << output_;
  ASSERT_EQ(Run("convert " + Path("in.npz") + " " + Path("packed.npz") + " --compress --features-fps=30"), 0)
      << output_;
  std::ifstream plain(Path("plain.npz"), std::ios::binary | std::ios::ate);
  std::ifstream packed(Path("packed.npz"), std::ios::binary | std::ios::ate);
  EXPECT_LT(static_cast<int64_t>(packed.tellg()), static_cast<int64_t>(plain.tellg()));
}

TEST_F(CliTest, FailuresAreOneLineWithExitCode1) {
  EXPECT_EQ(Run("convert " + Path("missing.npz") + " " + Path("out.bvh")), 1);
  ExpectOneLineError();
  EXPECT_THAT(output_, HasSubstr("missing.npz"));
  std::ofstream(Path("garbage.npz")) << "not a zip";
  EXPECT_EQ(Run("convert " + Path("garbage.npz") + " " + Path("out.bvh")), 1);
  ExpectOneLineError();
  std::ofstream(Path("garbage.bvh")) << "HIERARCHY\nROOT Hips\n{\n";
  EXPECT_EQ(Run("convert " + Path("garbage.bvh") + " " + Path("out.npz")), 1);
  ExpectOneLineError();
  EXPECT_THAT(output_, HasSubstr("Hips"));
  const Motion m = WavyMotion(10, 30);
  ASSERT_TRUE(motion::WriteAmassNpz(Path("in.npz"), m, Skeleton::Default()).ok());
  EXPECT_EQ(Run("convert " + Path("in.npz") + " " + Path("out.bvh") + " --skeleton " +
                Path("nope.json")),
            1);
  ExpectOneLineError();
  EXPECT_EQ(Run("convert " + Path("in.npz") + " /nonexistent/dir/out.bvh"), 1);
  ExpectOneLineError();
}

TEST_F(CliTest, NpzToBvhToNpzRoundTrip) {
  const Motion m = WavyMotion(40, 30, /*seed=*/3);
  ASSERT_TRUE(motion::WriteAmassNpz(Path("in.npz"), m, Skeleton::Default()).ok());
  ASSERT_EQ(Run("convert " + Path("in.npz") + " " + Path("mid.bvh")), 0) << output_;
  ASSERT_EQ(Run("convert " + Path("mid.bvh") + " " + Path("out.npz")), 0) << output_;
  auto back = motion::ReadAmassNpz(Path("out.npz"));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->num_frames, 40);
  EXPECT_DOUBLE_EQ(back->fps, 30);
  EXPECT_LT(MaxRotationDiff(m, *back), 1e-5);
  EXPECT_LT(MaxTranslationDiff(m, *back), 1e-5);
  auto npz = io::NpzReader::Open(Path("out.npz"));
  ASSERT_TRUE(npz.ok());
  auto joints = npz->Read("joints");
  ASSERT_TRUE(joints.ok()) << joints.status();
  EXPECT_THAT(joints->shape, ::testing::ElementsAre(40, 22, 3));
}

TEST_F(CliTest, NpzToNpyToNpzRoundTrip) {
  const Motion m = WavyMotion(30, 30, /*seed=*/5, /*amplitude=*/0.8);
  ASSERT_TRUE(motion::WriteAmassNpz(Path("in.npz"), m, Skeleton::Default()).ok());
  ASSERT_EQ(Run("convert " + Path("in.npz") + " " + Path("feat.npy")), 0) << output_;
  ASSERT_EQ(Run("convert " + Path("feat.npy") + " " + Path("out.npz")), 0) << output_;
  auto back = motion::ReadAmassNpz(Path("out.npz"));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->num_frames, 30);
  EXPECT_DOUBLE_EQ(back->fps, 30);
  // Features are float32 and WavyMotion starts at the default placement.
  EXPECT_LT(MaxRotationDiff(m, *back), 1e-3);
  EXPECT_LT(MaxTranslationDiff(m, *back), 1e-3);
}

TEST_F(CliTest, FpsResamplesAndNpzCarriesJoints) {
  const Motion m = WavyMotion(61, 60);
  ASSERT_TRUE(motion::WriteAmassNpz(Path("in.npz"), m, Skeleton::Default()).ok());
  ASSERT_EQ(Run("convert " + Path("in.npz") + " " + Path("out.npz") + " --fps 30"), 0) << output_;
  EXPECT_THAT(output_, HasSubstr("31 frames"));
  auto back = motion::ReadAmassNpz(Path("out.npz"));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->num_frames, 31);
  EXPECT_DOUBLE_EQ(back->fps, 30);
  ASSERT_EQ(Run("convert " + Path("in.npz") + " " + Path("out.bvh") + " --fps=120"), 0) << output_;
  EXPECT_THAT(output_, HasSubstr("121 frames"));
}

TEST_F(CliTest, SkeletonFlagChangesJoints) {
  const Motion m = WavyMotion(5, 30);
  ASSERT_TRUE(motion::WriteAmassNpz(Path("in.npz"), m, Skeleton::Default()).ok());
  std::array<motion::Vec3, motion::kNumJoints> offsets = Skeleton::Default().offsets();
  for (auto& o : offsets) o = o * 1.1;
  auto tall = Skeleton::FromOffsets(offsets, "tall");
  ASSERT_TRUE(tall.ok());
  std::ofstream(Path("tall.json")) << tall->ToJson();
  ASSERT_EQ(Run("convert " + Path("in.npz") + " " + Path("out.npz") + " --skeleton " +
                Path("tall.json")),
            0)
      << output_;
  auto npz = io::NpzReader::Open(Path("out.npz"));
  ASSERT_TRUE(npz.ok());
  auto joints = npz->Read("joints");
  ASSERT_TRUE(joints.ok());
  auto want = motion::ForwardKinematics(*tall, m);
  ASSERT_TRUE(want.ok());
  ASSERT_EQ(joints->data.size(), want->size());
  for (size_t i = 0; i < want->size(); ++i) EXPECT_NEAR(joints->data[i], (*want)[i], 1e-9);
}

}  // namespace
}  // namespace motionedit
