// scripts/convert_motionfix.py on a tiny file of MotionFix's layout, made here:
// the converted features must equal the C++ encoder's, and `data targets`
// must add labels and Soft-DTW targets.
#include <cmath>
#include <filesystem>
#include <fstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/data/dataset.h"
#include "model/data/synth.h"
#include "model/motion/kinematics.h"
#include "absl/strings/str_format.h"
#include "nlohmann/json.hpp"
#include "tests/test_util.h"

namespace motionedit::data {
namespace {

using nlohmann::json;

bool HavePythonDeps() {
  std::string out;
  return testing::RunCommand("/usr/bin/python3 -c 'import joblib, numpy'", &out) == 0;
}

json MotionJson(const motion::Motion& m) {
  auto joints = motion::ForwardKinematics(motion::Skeleton::Default(), m);
  return {{"rots", m.poses}, {"trans", m.trans}, {"joint_positions", *joints}, {"frames", m.num_frames}};
}

TEST(MotionFixConverterTest, ConvertsAndMatchesTheCppEncoder) {
  if (!HavePythonDeps()) GTEST_SKIP() << "/usr/bin/python3 with numpy and joblib is not installed";
  SynthOptions opt;
  opt.pairs = 3;
  opt.compute_softdtw = false;
  auto triplets = GenerateTriplets(opt);
  ASSERT_TRUE(triplets.ok());
  const std::string dir = testing::MakeTempDir("motionfix");
  // Motions placed somewhere else than the canonical start.
  json doc = json::object();
  std::vector<motion::Motion> sources, targets;
  for (int i = 0; i < 3; ++i) {
    const motion::Placement place{0.4 * i - 1.0, 1.5 * i, -2.0};
    auto s = motion::DecodeFeatures((*triplets)[i].source, place);
    auto t = motion::DecodeFeatures((*triplets)[i].target, place);
    ASSERT_TRUE(s.ok() && t.ok());
    sources.push_back(*s);
    targets.push_back(*t);
    doc[absl::StrFormat("%05d", 100 + i)] = {{"source", MotionJson(*s)}, {"target", MotionJson(*t)},
                                               {"text", (*triplets)[i].info.instruction}};
  }
  std::ofstream(dir + "/motions.json") << doc.dump();
  std::ofstream(dir + "/splits.json") << R"({"train": ["00100", "00101"], "test": ["00102"]})";
  // The MotionFix layout: joblib dict of id -> {motion_source, motion_target, text}.
  const std::string make = absl::StrFormat(
      "/usr/bin/python3 -c \"import json, joblib, numpy as np\n"
      "d = json.load(open('%s/motions.json'))\n"
      "def m(x):\n"
      "    n = x['frames']\n"
      "    return {'rots': np.array(x['rots']).reshape(n, 66), 'trans': np.array(x['trans']).reshape(n, 3),"
      " 'joint_positions': np.array(x['joint_positions']).reshape(n, 22, 3)}\n"
      "joblib.dump({k: {'motion_source': m(v['source']), 'motion_target': m(v['target']), 'text': v['text']}"
      " for k, v in d.items()}, '%s/motionfix.pth.tar')\"",
      dir, dir);
  std::string out;
  ASSERT_EQ(testing::RunCommand(make, &out), 0) << out;
  const std::string script = std::string(MOTIONEDIT_SOURCE_DIR) + "/scripts/convert_motionfix.py";
  ASSERT_EQ(testing::RunCommand(absl::StrFormat("/usr/bin/python3 %s %s/motionfix.pth.tar %s/splits.json %s/ds --targets %s",
                                                script, dir, dir, dir, testing::BinaryPath("motionedit-train")),
                                &out),
            0)
      << out;
  auto ds = Dataset::Load(dir + "/ds");
  ASSERT_TRUE(ds.ok()) << ds.status();
  ASSERT_EQ(ds->size(), 3u);
  EXPECT_EQ(ds->meta().origin, "motionfix");
  EXPECT_TRUE(ds->has_labels());
  EXPECT_TRUE(ds->has_softdtw());
  EXPECT_EQ(ds->info(2).split, "test");
  EXPECT_EQ(ds->info(0).split, "train");
  for (int i = 0; i < 3; ++i) {
    const Triplet t = ds->Get(i);
    EXPECT_EQ(t.info.instruction, (*triplets)[i].info.instruction);
    auto want = motion::EncodeFeatures(sources[i], motion::Skeleton::Default());
    ASSERT_TRUE(want.ok());
    ASSERT_EQ(t.source.data.size(), want->data.size());
    double worst = 0;
    for (size_t k = 0; k < want->data.size(); ++k) worst = std::max(worst, double(std::abs(t.source.data[k] - want->data[k])));
    EXPECT_LT(worst, 1e-4) << "python and C++ encoders disagree";
    EXPECT_EQ(t.target.num_frames, targets[i].num_frames);
    // Labels were derived; the converted raise/lower-arm sample changes some joint.
    int changed = 0;
    for (auto v : t.changed_joints) changed += v;
    EXPECT_GT(changed, 0) << t.info.instruction;
  }
  // A malformed file is a clear error, not a traceback.
  ASSERT_EQ(testing::RunCommand(absl::StrFormat(
                "/usr/bin/python3 -c \"import joblib, numpy as np; joblib.dump({'1': {'motion_source': {'rots': np.zeros((4, 65)),"
                " 'trans': np.zeros((4, 3)), 'joint_positions': np.zeros((4, 22, 3))}, 'motion_target': {}, 'text': 'x'}},"
                " '%s/bad.pth.tar')\"", dir), &out), 0) << out;
  EXPECT_EQ(testing::RunCommand(absl::StrFormat("/usr/bin/python3 %s %s/bad.pth.tar %s/splits.json %s/bad", script, dir, dir, dir), &out), 1);
  EXPECT_THAT(out, ::testing::HasSubstr("must be [T, 66], got [4, 65]"));
  EXPECT_THAT(out, ::testing::Not(::testing::HasSubstr("Traceback")));
}

}  // namespace
}  // namespace motionedit::data
