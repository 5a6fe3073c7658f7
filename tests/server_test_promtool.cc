// The real server's /metrics after one edit passes `promtool check metrics`
// (Prometheus' own parser and lint of the exposition format), so that the
// scrapes of deploy/ (Prometheus, the ServiceMonitor) read it as written.
// Skipped where promtool (Debian package prometheus) is not installed.
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/server_test_process.h"
#include "tests/test_util.h"
#include "tests/tiny_checkpoint.h"

namespace motionedit {
namespace {

using ::testing::HasSubstr;

TEST(ServerPromtoolTest, MetricsScrapePassesPromtoolCheckMetrics) {
  std::string out;
  if (testing::RunCommand("command -v promtool", &out) != 0)
    GTEST_SKIP() << "promtool is not installed (Debian package prometheus, scripts/packages.txt)";
  const std::string dir = testing::MakeTempDir("server_promtool");
  const std::string model = testing::WriteTinyCheckpoint(dir + "/ck", 128);
  testing::ServerProcess server;
  ASSERT_TRUE(server.Start({"--model=" + model, "--max_frames=128"})) << server.log();

  // One edit, so that the counters have a status label and the histograms samples.
  const std::string walk = std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/samples/walk.npz";
  ASSERT_EQ(testing::RunCommand(testing::BinaryPath("motionedit") + " edit --server " + server.address() + " --in " +
                                    walk + " --instruction 'raise your left arm' --out " + dir +
                                    "/edited.npz --sampler ddim --steps 3",
                                &out),
            0)
      << out << server.log();

  const std::string scrape = testing::ScrapeMetrics(server.metrics_port());
  EXPECT_EQ(testing::MetricValue(scrape, "motionedit_requests_total{status=\"OK\"}"), 1) << scrape;
  EXPECT_THAT(scrape, HasSubstr("motionedit_request_latency_seconds_bucket"));
  EXPECT_THAT(scrape, HasSubstr("motionedit_queued_requests"));
  const std::string file = dir + "/metrics.txt";
  {
    std::ofstream f(file, std::ios::binary);
    f << scrape;
    ASSERT_TRUE(f.good()) << file;
  }
  const int rc = testing::RunCommand("promtool check metrics < " + file, &out);
  EXPECT_EQ(rc, 0) << "promtool check metrics:\n" << out << "\nscrape:\n" << scrape;
}

}  // namespace
}  // namespace motionedit
