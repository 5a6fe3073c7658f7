// Training-curve PNG plots.
#include <cmath>
#include <fstream>
#include <sstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/train/loss_plot.h"
#include "tests/test_util.h"

namespace motionedit::train {
namespace {

TEST(LossPlotTest, WritesAPngOfTheRequestedSize) {
  const std::string path = testing::MakeTempDir("plot") + "/loss.png";
  CurveSeries a{"diffusion", {}}, b{"aux", {}};
  for (int s = 1; s <= 200; ++s) {
    a.points.push_back({double(s), 2.0 * std::exp(-s / 50.0) + 0.05});
    b.points.push_back({double(s), 0.5 / std::sqrt(double(s))});
  }
  b.points.push_back({201, NAN});  // skipped, not fatal
  PlotOptions o;
  o.width = 640;
  o.height = 360;
  ASSERT_TRUE(PlotCurves(path, {a, b}, o).ok());
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string png = ss.str();
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  auto be32 = [&](size_t at) {
    return (uint32_t(uint8_t(png[at])) << 24) | (uint32_t(uint8_t(png[at + 1])) << 16) |
           (uint32_t(uint8_t(png[at + 2])) << 8) | uint32_t(uint8_t(png[at + 3]));
  };
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(be32(16), 640u);
  EXPECT_EQ(be32(20), 360u);
}

TEST(LossPlotTest, ErrorsAreClear) {
  const std::string dir = testing::MakeTempDir("plot-errors");
  EXPECT_THAT(std::string(PlotCurves(dir + "/x.png", {{"empty", {}}}).message()), ::testing::HasSubstr("nothing to plot"));
  EXPECT_THAT(std::string(PlotCurves("/nonexistent/dir/x.png", {{"a", {{1, 1}, {2, 0.5}}}}).message()),
              ::testing::HasSubstr("/nonexistent/dir/x.png"));
}

}  // namespace
}  // namespace motionedit::train
