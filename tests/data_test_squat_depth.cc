// SynthOptions::shared_squat_depth: the generator's squat edits start from
// squats of one depth range for both directions, so a model cannot read
// "deeper" or "shallower" off the source.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "model/data/dataset.h"
#include "model/data/edits.h"
#include "model/data/ops/posed.h"
#include "model/data/synth.h"
#include "model/motion/features.h"
#include "tests/test_util.h"

namespace motionedit::data {
namespace {

// The squat's bottom: the least height of the pelvis above the lower ankle, m.
double Bottom(const motion::Features& f) {
  const ops::PosedMotion p(*motion::DecodeFeatures(f), motion::Skeleton::Default());
  double low = 1e9;
  for (int i = 0; i < p.num_frames(); ++i)
    low = std::min(low, p.P(i, ops::kPelvis).z - std::min(p.P(i, ops::kLeftAnkle).z, p.P(i, ops::kRightAnkle).z));
  return low;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct SquatSources {
  std::vector<double> deeper, shallower;  // source bottoms, m
};

// The first `per_family` generator samples of each squat family: their
// source bottoms; asserts each target moves the bottom the asked way by 5 cm.
SquatSources Collect(const SynthOptions& options, int per_family) {
  const auto& families = AllEditFamilies();
  SquatSources out;
  for (int i = 0; static_cast<int>(out.deeper.size() + out.shallower.size()) < 2 * per_family; ++i) {
    const std::string family = families[GeneratorFamily(i)].name;
    if (family != "squat_deeper" && family != "squat_shallower") continue;
    auto t = GenerateTriplet(options, i);
    EXPECT_TRUE(t.ok()) << i << ": " << t.status();
    if (!t.ok()) continue;
    const double source = Bottom(t->source), target = Bottom(t->target);
    if (family == "squat_deeper") {
      EXPECT_LT(target, source - 0.05) << i << ": " << t->info.instruction;
      out.deeper.push_back(source);
    } else {
      EXPECT_GT(target, source + 0.05) << i << ": " << t->info.instruction;
      out.shallower.push_back(source);
    }
  }
  return out;
}

TEST(SynthTest, SharedSquatDepthTakesTheDirectionOutOfTheSource) {
  SynthOptions plain;
  plain.compute_softdtw = false;
  SynthOptions shared = plain;
  shared.shared_squat_depth = true;
  const SquatSources before = Collect(plain, 30), after = Collect(shared, 30);
  const double gap_before = Median(before.deeper) - Median(before.shallower);
  const double gap_after = Median(after.deeper) - Median(after.shallower);
  std::printf("source bottom, deeper minus shallower (median): %.3f m before, %.3f m shared\n", gap_before,
              gap_after);
  // Without the option a deeper edit's source squats clearly less deep.
  EXPECT_GT(gap_before, 0.08);
  EXPECT_LT(std::abs(gap_after), 0.04);
  // The ranges overlap: the deepest deeper-source is below the shallowest
  // shallower-source, and the other way round.
  EXPECT_LT(*std::min_element(after.deeper.begin(), after.deeper.end()),
            *std::max_element(after.shallower.begin(), after.shallower.end()));
  EXPECT_GT(*std::max_element(after.deeper.begin(), after.deeper.end()),
            *std::min_element(after.shallower.begin(), after.shallower.end()));
}

// Every other sample, the instruction and split of a squat one included, is
// the one drawn without the option.
TEST(SynthTest, SharedSquatDepthChangesOnlyTheSquatDepths) {
  SynthOptions plain;
  plain.compute_softdtw = false;
  SynthOptions shared = plain;
  shared.shared_squat_depth = true;
  const auto& families = AllEditFamilies();
  int squats = 0;
  for (int i = 0; i < 2 * static_cast<int>(families.size()); ++i) {
    auto a = GenerateTriplet(plain, i), b = GenerateTriplet(shared, i);
    ASSERT_TRUE(a.ok() && b.ok()) << i;
    EXPECT_EQ(a->info.instruction, b->info.instruction) << i;
    EXPECT_EQ(a->info.split, b->info.split) << i;
    const std::string family = families[GeneratorFamily(i)].name;
    if (family == "squat_deeper" || family == "squat_shallower") {
      ++squats;
      EXPECT_NE(a->source.data, b->source.data) << i;
    } else {
      EXPECT_EQ(a->source.data, b->source.data) << i << " " << family;
      EXPECT_EQ(a->target.data, b->target.data) << i << " " << family;
    }
  }
  EXPECT_EQ(squats, 4);
}

// The manifest records the option; a manifest without it reads as off.
TEST(SynthTest, SharedSquatDepthIsRecordedInTheManifest) {
  SynthOptions options;
  options.pairs = 2;
  options.shared_squat_depth = true;
  auto triplets = GenerateTriplets(options);
  ASSERT_TRUE(triplets.ok()) << triplets.status();
  for (const bool on : {true, false}) {
    DatasetMeta meta;
    meta.shared_squat_depth = on;
    const std::string dir = testing::MakeTempDir("squat-meta") + "/data";
    ASSERT_TRUE(WriteDataset(dir, *triplets, meta).ok());
    auto loaded = Dataset::Load(dir);
    ASSERT_TRUE(loaded.ok()) << loaded.status();
    EXPECT_EQ(loaded->meta().shared_squat_depth, on);
  }
}

}  // namespace
}  // namespace motionedit::data
