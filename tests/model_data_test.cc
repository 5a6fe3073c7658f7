// Tests of the LibTorch side of the data layer: collating triplets into padded,
// normalised tensors with masks.
#include <array>
#include <cstdint>

#include <torch/torch.h>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/data/synth.h"
#include "model/data/tensor_batch.h"
#include "tests/test_util.h"

namespace motionedit::data {
namespace {

TEST(CollateTest, PadsMasksNormalisesAndStandardises) {
  SynthOptions opt;
  opt.pairs = 8;
  opt.seed = 3;
  auto all = GenerateTriplets(opt);
  ASSERT_TRUE(all.ok());
  const std::string dir = testing::MakeTempDir("collate") + "/ds";
  ASSERT_TRUE(WriteDataset(dir, *all, {}).ok());
  auto ds = Dataset::Load(dir);
  ASSERT_TRUE(ds.ok());
  auto fs = ComputeFeatureStats(*ds, "");
  auto ts = ComputeTargetStats(*ds, "divergence", "");
  ASSERT_TRUE(fs.ok() && ts.ok());

  std::vector<const Triplet*> items;
  for (const auto& t : *all) items.push_back(&t);
  BatchOptions bo;
  bo.feature_stats = &*fs;
  bo.target_stats = &*ts;
  bo.mode = softdtw::TargetMode::kDivergence;
  auto batch = Collate(items, bo);
  ASSERT_TRUE(batch.ok()) << batch.status();
  int max_src = 0, max_tgt = 0;
  for (const auto& t : *all) max_src = std::max(max_src, t.source.num_frames), max_tgt = std::max(max_tgt, t.target.num_frames);
  EXPECT_EQ(batch->source.sizes(), (std::vector<int64_t>{8, max_src, 207}));
  EXPECT_EQ(batch->target.sizes(), (std::vector<int64_t>{8, max_tgt, 207}));
  for (int k = 0; k < 8; ++k) {
    const auto& t = (*all)[k];
    EXPECT_EQ(batch->source_mask[k].sum().item<int64_t>(), t.source.num_frames);
    EXPECT_EQ(batch->target_mask[k].sum().item<int64_t>(), t.target.num_frames);
    // Padding is zero and its similarity label is ignored (-1).
    if (t.source.num_frames < max_src) {
      EXPECT_EQ(batch->source[k][t.source.num_frames].abs().sum().item<float>(), 0.0f);
      EXPECT_EQ(batch->similarity[k][t.source.num_frames].item<int64_t>(), -1);
    }
    // A value is normalised with the dataset statistics.
    const int d = 150;
    EXPECT_NEAR(batch->source[k][2][d].item<float>(), (t.source.Frame(2)[d] - fs->mean[d]) / fs->std[d], 1e-4);
    EXPECT_EQ(batch->instructions[k], t.info.instruction);
  }
  // Standardised targets: zero mean over the (whole-dataset) batch.
  EXPECT_LT(batch->sdtw.mean(0).abs().max().item<float>(), 1e-3);
  EXPECT_EQ(batch->changed_joints.sizes(), (std::vector<int64_t>{8, 22}));
  for (int k = 0; k < 8; ++k) EXPECT_EQ(batch->sides[k].item<int64_t>(), ChangedSide((*all)[k].changed_joints)) << k;

  EXPECT_FALSE(Collate({}, bo).ok());
  BatchOptions no_stats;
  EXPECT_THAT(std::string(Collate(items, no_stats).status().message()), ::testing::HasSubstr("statistics"));
}

// The side an edit changes alone: a left arm raise is left (0), a right
// kick right (1); both sides (a squat) or neither (a turn, the pelvis and
// spine only) is -1. A collated raise triplet carries its side.
TEST(CollateTest, ChangedSideNamesTheOneSideThatChanges) {
  std::array<uint8_t, motion::kNumJoints> none{}, left_arm{}, right_leg{}, both{}, spine{};
  for (int j : {16, 18, 20}) left_arm[j] = 1;           // left shoulder, elbow, wrist
  for (int j : {2, 5, 8}) right_leg[j] = 1;             // right hip, knee, ankle
  for (int j : {1, 2, 4, 5}) both[j] = 1;               // both hips and knees
  for (int j : {0, 3, 6, 9}) spine[j] = 1;              // pelvis, spine
  left_arm[9] = 1;                                      // a spine joint changing too keeps the side
  EXPECT_EQ(ChangedSide(left_arm), 0);
  EXPECT_EQ(ChangedSide(right_leg), 1);
  EXPECT_EQ(ChangedSide(both), -1);
  EXPECT_EQ(ChangedSide(spine), -1);
  EXPECT_EQ(ChangedSide(none), -1);

  SynthOptions opt;
  opt.pairs = 64;
  opt.seed = 3;
  auto all = GenerateTriplets(opt);
  ASSERT_TRUE(all.ok());
  int raises = 0;
  for (const Triplet& t : *all) {
    if (t.info.family != "raise_arm") continue;
    const bool left = t.info.instruction.find("left") != std::string::npos;
    EXPECT_EQ(ChangedSide(t.changed_joints), left ? 0 : 1) << t.info.instruction;
    ++raises;
  }
  EXPECT_GT(raises, 0);
}

}  // namespace
}  // namespace motionedit::data
