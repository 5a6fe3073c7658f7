// Probes (model/eval/probe.h): each measure on motions with a known answer,
// the samples' checks, and a probe run through the engine with a tiny model.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "model/eval/probe.h"
#include "model/motion/features.h"
#include "model/motion/motion_file.h"
#include "model/motion/resample.h"
#include "model/motion/rotation.h"
#include "model/nn/checkpoint.h"
#include "tests/test_util.h"
#include "tests/tiny_checkpoint.h"

namespace motionedit::eval {
namespace {

using ::testing::HasSubstr;
constexpr double kDeg = M_PI / 180.0;

// Standing upright (root Rx(+90°)) turned by `heading(f)` degrees, at `z(f)`.
template <typename H, typename Z>
motion::Motion Standing(int frames, H heading, Z z) {
  motion::Motion m = motion::Motion::Zeros(frames, 30.0);
  for (int f = 0; f < frames; ++f) {
    const motion::Mat3 r = motion::RotZ(heading(f) * kDeg) * motion::RotX(90 * kDeg);
    m.SetRotation(f, 0, motion::MatrixToAxisAngle(r));
    m.SetTranslation(f, {0.1 * f, 0, z(f)});
  }
  return m;
}

double M(const std::string& measure, const motion::Motion& m) {
  auto v = Measure(measure, m);
  EXPECT_TRUE(v.ok()) << measure << ": " << v.status();
  return v.ok() ? *v : NAN;
}

TEST(ProbeMeasureTest, KnownAnswers) {
  auto flat = [](int) { return 0.0; };
  auto one = [](int) { return 1.0; };
  const motion::Motion still = Standing(10, flat, one);
  EXPECT_NEAR(M("path_length", still), 0.9, 1e-9);  // 9 steps of 10 cm
  EXPECT_NEAR(M("heading_change", still), 0.0, 1e-6);
  EXPECT_NEAR(M("arm_motion", still), 0.0, 1e-9);   // the pose never changes relative to the pelvis
  // Turning 10° a frame: 90° over 10 frames, 290° over 30 (unwrapped past 180°).
  EXPECT_NEAR(M("heading_change", Standing(10, [](int f) { return 10.0 * f; }, one)), 90.0, 1e-6);
  EXPECT_NEAR(M("heading_change", Standing(30, [](int f) { return 10.0 * f; }, one)), 290.0, 1e-6);
  EXPECT_NEAR(M("heading_change", Standing(10, [](int f) { return -5.0 * f; }, one)), -45.0, 1e-6);
  // Heights: the T-pose's wrists sit at shoulder height above the pelvis,
  // whatever the root's height; the lowest pelvis follows the translation.
  const double lw = M("left_wrist_height", still), rw = M("right_wrist_height", still);
  EXPECT_GT(lw, 0.2);
  EXPECT_NEAR(lw, rw, 1e-6);  // the default skeleton is symmetric
  const motion::Motion dip = Standing(3, flat, [](int f) { return f == 1 ? 0.8 : 1.0; });
  EXPECT_NEAR(M("left_wrist_height", dip), lw, 1e-9);
  EXPECT_NEAR(M("pelvis_min_height", dip) - M("pelvis_min_height", Standing(3, flat, one)), -0.2, 1e-9);
  // Lowering the left arm (shoulder about the body's forward axis) lowers the left wrist alone.
  motion::Motion lowered = still;
  for (int f = 0; f < lowered.num_frames; ++f) lowered.SetRotation(f, 16, {0, 0, -60 * kDeg});
  motion::Motion raised = still;
  for (int f = 0; f < raised.num_frames; ++f) raised.SetRotation(f, 16, {0, 0, 60 * kDeg});
  EXPECT_NE(M("left_wrist_height", lowered), M("left_wrist_height", raised));
  EXPECT_LT(std::min(M("left_wrist_height", lowered), M("left_wrist_height", raised)), lw - 0.1);
  EXPECT_NEAR(M("right_wrist_height", lowered), rw, 1e-9);
  // An arm that swings moves; one that is held does not.
  motion::Motion swing = still;
  for (int f = 0; f < swing.num_frames; ++f) swing.SetRotation(f, 16, {0, 0, (f % 2 ? 30 : -30) * kDeg});
  EXPECT_GT(M("arm_motion", swing), 0.05);
  EXPECT_THAT(std::string(Measure("elbow_flair", still).status().message()), HasSubstr("'elbow_flair'"));
}

TEST(ProbeChecksTest, TheSamplesCarryValidChecks) {
  auto checks = LoadProbeChecks(std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/samples");
  ASSERT_TRUE(checks.ok()) << checks.status();
  EXPECT_GE(checks->size(), 6u);
  for (const ProbeCheck& c : *checks) {
    EXPECT_TRUE(std::ifstream(std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/samples/" + c.file).good()) << c.file;
    EXPECT_FALSE(c.instruction.empty());
  }
  const std::string dir = testing::MakeTempDir("probe-checks");
  auto write = [&](const std::string& text) {
    std::ofstream(dir + "/samples.json") << text;
    return std::string(LoadProbeChecks(dir).status().message());
  };
  EXPECT_THAT(write("{}"), HasSubstr("no \"checks\""));
  EXPECT_THAT(write(R"({"checks": [{"file": "a.npz", "instruction": "x", "measure": "nope", "direction": "+", "min_change": 1}]})"),
              HasSubstr("check 0: unknown measure 'nope'"));
  EXPECT_THAT(write(R"({"checks": [{"file": "a.npz", "instruction": "x", "measure": "path_length", "direction": "up", "min_change": 1}]})"),
              HasSubstr("direction"));
  EXPECT_THAT(write(R"({"checks": [{"file": "a.npz"}]})"), HasSubstr("samples.json"));
  EXPECT_THAT(std::string(LoadProbeChecks(dir + "/missing").status().message()), HasSubstr("cannot read"));
}

TEST(ProbeRunTest, EditsEverySampleWithEverySeed) {
  const std::string samples = std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/samples";
  const std::string root = testing::MakeTempDir("probe-run");
  const std::string model = testing::WriteTinyCheckpoint(root + "/ck", 128);
  ProbeOptions o;
  o.sampling.sampler = "ddim";
  o.sampling.steps = 2;
  o.seeds = 2;
  o.motions_dir = root + "/motions";
  auto r = RunProbes(model, samples, o);
  ASSERT_TRUE(r.ok()) << r.status();
  auto checks = LoadProbeChecks(samples);
  ASSERT_EQ(r->size(), checks->size());
  for (const ProbeResult& p : *r) {
    ASSERT_EQ(p.edited.size(), 2u) << p.check.instruction;
    for (double v : p.edited) EXPECT_TRUE(std::isfinite(v)) << p.check.instruction;
    EXPECT_GE(p.passed, 0);
    EXPECT_LE(p.passed, 2);
    // The source value is the measure of the sample at the model's rate.
    auto m = motion::ReadMotionFile(samples + "/" + p.check.file);
    ASSERT_TRUE(m.ok());
    EXPECT_NEAR(p.source, M(p.check.measure, *motion::Resample(*m, 30.0)), 1e-9);
    int passed = 0;
    for (double v : p.edited) passed += p.check.direction * (v - p.source) >= p.check.min_change;
    EXPECT_EQ(p.passed, passed);
    // motions_dir: each seed's edit, whose measure is the one reported.
    for (int seed = 1; seed <= 2; ++seed) {
      std::string name = p.check.instruction;
      std::replace(name.begin(), name.end(), ' ', '_');
      const std::string stem = p.check.file.substr(0, p.check.file.rfind('.'));
      auto edit = motion::ReadMotionFile(absl::StrCat(o.motions_dir, "/", stem, "/", name, "-seed", seed, ".npz"));
      ASSERT_TRUE(edit.ok()) << edit.status();
      EXPECT_NEAR(M(p.check.measure, *edit), p.edited[seed - 1], 1e-3) << name;
    }
  }
  const std::string md = ProbesToMarkdown(*r, "tiny", "ddim-2");
  EXPECT_THAT(md, HasSubstr("| walk.npz | raise your left arm higher | left_wrist_height |"));
  EXPECT_THAT(md, HasSubstr("checks pass."));
  // Each source's farthest feature, recomputed from the model's statistics.
  auto ck = nn::LoadCheckpoint(model);
  ASSERT_TRUE(ck.ok());
  for (const ProbeResult& p : *r) {
    auto m = motion::ReadMotionFile(samples + "/" + p.check.file);
    auto f = motion::EncodeFeatures(*motion::Resample(*m, 30.0), motion::Skeleton::Default());
    ASSERT_TRUE(f.ok());
    ASSERT_GE(p.source_deviation.dim, 0);
    const int d = p.source_deviation.dim, t = p.source_deviation.frame;
    EXPECT_NEAR(p.source_deviation.z, std::fabs((f->Frame(t)[d] - ck->stats.Mean(t, d)) / ck->stats.Std(t, d)), 1e-6);
    double largest = 0;
    for (int i = 0; i < f->num_frames; ++i)
      for (int k = 0; k < motion::kFeatureDims; ++k)
        largest = std::max(largest, std::fabs((f->Frame(i)[k] - ck->stats.Mean(i, k)) / ck->stats.Std(i, k)));
    EXPECT_NEAR(p.source_deviation.z, largest, 1e-6);
    EXPECT_THAT(md, HasSubstr(absl::StrFormat("%s %.1f (%s, frame %d)", p.check.file, p.source_deviation.z,
                                              motion::FeatureDimName(d), t)));
  }
  o.seeds = 0;
  EXPECT_FALSE(RunProbes(model, samples, o).ok());
}

TEST(ProbeRunTest, CommandPrintsTheTableAndExitsByTheOutcome) {
  const std::string samples = std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/samples";
  const std::string root = testing::MakeTempDir("probe-cmd");
  const std::string model = testing::WriteTinyCheckpoint(root + "/ck", 128);
  const std::string tool = testing::BinaryPath("motionedit-train");
  std::string out;
  const int rc = testing::RunCommand(tool + " probe --model " + model + " --samples " + samples +
                                         " --sampling ddim-2 --seeds 1 --threads 1 --out " + root + "/probe.md",
                                     &out);
  // A random model passes some checks by chance: 0 if all pass, 3 if any fails.
  EXPECT_TRUE(rc == 0 || rc == 3) << rc << out;
  EXPECT_EQ(rc == 0, out.find("| no |") == std::string::npos) << out;
  EXPECT_THAT(out, HasSubstr("| squat.npz | squat deeper | pelvis_min_height |"));
  EXPECT_TRUE(std::ifstream(root + "/probe.md").good());
  EXPECT_EQ(testing::RunCommand(tool + " probe --samples " + samples, &out), 2) << out;
  EXPECT_THAT(out, HasSubstr("--model is required"));
  EXPECT_EQ(testing::RunCommand(tool + " probe --model " + model + " --sampling ddim-2,ddpm-3", &out), 2) << out;
  EXPECT_EQ(testing::RunCommand(tool + " probe --model " + root + "/missing --samples " + samples, &out), 1) << out;
  EXPECT_THAT(out, HasSubstr("missing"));
}

}  // namespace
}  // namespace motionedit::eval
