// The progress bar's rate and ETA, including a run resumed part-way.
#include <chrono>
#include <string>
#include <thread>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/tools/progress_bar.h"

namespace motionedit::tools {
namespace {

using ::testing::HasSubstr;

// stderr is not a terminal under ctest, so each update past the first few
// seconds (and the last) prints a plain line.
std::string Draw(int64_t start, int64_t done, int64_t total) {
  ::testing::internal::CaptureStderr();
  {
    ProgressBar bar("train");
    bar.StartAt(start);
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    bar.Update(done, total, "loss 1");
  }
  return ::testing::internal::GetCapturedStderr();
}

TEST(ProgressBarTest, RateCountsOnlyWorkDoneSinceTheStart) {
  // 1 step in ~0.6 s after resuming at 1000: about 1.7/s, not 1600/s.
  const std::string line = Draw(1000, 1001, 2000);
  EXPECT_THAT(line, HasSubstr("train [")) << line;
  EXPECT_THAT(line, HasSubstr("1001/2000")) << line;
  EXPECT_THAT(line, HasSubstr("loss 1")) << line;
  const auto at = line.find("/s ETA");
  ASSERT_NE(at, std::string::npos) << line;
  const double rate = std::stod(line.substr(line.rfind(' ', at) + 1));
  EXPECT_GT(rate, 0.2) << line;
  EXPECT_LT(rate, 2.0) << line;
}

TEST(ProgressBarTest, FreshRunCountsFromZero) {
  const std::string line = Draw(0, 3, 6);  // 3 in ~0.6 s: ~5/s, ETA ~1 s
  const auto at = line.find("/s ETA");
  ASSERT_NE(at, std::string::npos) << line;
  const double rate = std::stod(line.substr(line.rfind(' ', at) + 1));
  EXPECT_GT(rate, 1.0) << line;
  EXPECT_LT(rate, 5.1) << line;
}

}  // namespace
}  // namespace motionedit::tools
