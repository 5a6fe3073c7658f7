// Tests of the LibTorch side of the data layer: collating triplets into padded,
// normalised tensors with masks.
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

  EXPECT_FALSE(Collate({}, bo).ok());
  BatchOptions no_stats;
  EXPECT_THAT(std::string(Collate(items, no_stats).status().message()), ::testing::HasSubstr("statistics"));
}

}  // namespace
}  // namespace motionedit::data
