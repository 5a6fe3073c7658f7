// Tests of LargestDeviation (how far a motion lies outside the statistics'
// data) and of the feature dimensions' names it is reported with.
#include <cmath>

#include "gtest/gtest.h"
#include "model/data/stats.h"
#include "model/motion/features.h"

namespace motionedit::data {
namespace {

TEST(DeviationTest, FindsTheFarthestValueAndNamesItsDimension) {
  FeatureStats st;
  for (int d = 0; d < motion::kFeatureDims; ++d) st.mean[d] = 0.1 * (d % 7), st.std[d] = 0.5 + 0.01 * d;
  st.first_frame = true;
  st.first_mean = {0, 0, 0.9};
  st.first_std = {1, 1, 0.05};
  motion::Features f;
  f.num_frames = 4;
  f.data.assign(static_cast<size_t>(4) * motion::kFeatureDims, 0.0f);
  for (int t = 0; t < 4; ++t)
    for (int d = 0; d < motion::kFeatureDims; ++d) f.Frame(t)[d] = static_cast<float>(st.Mean(t, d));
  EXPECT_NEAR(LargestDeviation(st, f).z, 0.0, 1e-6);
  // Frame 0's height is judged by its own statistics: 0.95 is 1 std.
  f.Frame(0)[2] = 0.95f;
  const int shoulder = motion::RotationChannel(16, 2);
  f.Frame(2)[shoulder] = static_cast<float>(st.mean[shoulder] - 4 * st.std[shoulder]);
  const FeatureDeviation dev = LargestDeviation(st, f);
  EXPECT_NEAR(dev.z, 4.0, 1e-5);
  EXPECT_EQ(dev.dim, shoulder);
  EXPECT_EQ(dev.frame, 2);
  EXPECT_EQ(motion::FeatureDimName(dev.dim), "left_shoulder rotation 6D[2]");
  EXPECT_EQ(LargestDeviation(st, motion::Features{}).dim, -1);
}

TEST(DeviationTest, DimensionNamesCoverTheLayout) {
  EXPECT_EQ(motion::FeatureDimName(1), "translation delta y");
  EXPECT_EQ(motion::FeatureDimName(3), "root tilt 6D[0]");
  EXPECT_EQ(motion::FeatureDimName(14), "heading change 6D[5]");
  EXPECT_EQ(motion::FeatureDimName(15), "left_hip rotation 6D[0]");
  EXPECT_EQ(motion::FeatureDimName(140), "right_wrist rotation 6D[5]");
  EXPECT_EQ(motion::FeatureDimName(141), "pelvis position x");
  EXPECT_EQ(motion::FeatureDimName(206), "right_wrist position z");
  EXPECT_EQ(motion::FeatureDimName(207), "dimension 207 (out of range)");
}

}  // namespace
}  // namespace motionedit::data
