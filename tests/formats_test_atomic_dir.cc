// Atomic directory replacement (datasets, checkpoints).
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gtest/gtest.h"
#include "model/io/atomic_dir.h"
#include "tests/test_util.h"

namespace motionedit::motion {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(AtomicDirTest, CreatesThenReplacesWithoutLeftovers) {
  const fs::path root = testing::MakeTempDir("atomic");
  const std::string dir = (root / "out").string();
  for (const char* text : {"first", "second"}) {
    auto staging = io::CreateStagingDirectory(dir);
    ASSERT_TRUE(staging.ok()) << staging.status();
    std::ofstream(fs::path(*staging) / "file.txt") << text;
    if (std::string(text) == "second") {
      EXPECT_EQ(Read(fs::path(dir) / "file.txt"), "first") << "old kept until commit";
    }
    ASSERT_TRUE(io::CommitStagingDirectory(*staging, dir).ok());
    EXPECT_EQ(Read(fs::path(dir) / "file.txt"), text);
  }
  int entries = 0;
  for (const auto& e : fs::directory_iterator(root)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "out");
  }
  EXPECT_EQ(entries, 1);
  EXPECT_FALSE(io::CommitStagingDirectory((root / "missing").string(), (root / "other").string()).ok());
}

}  // namespace
}  // namespace motionedit::motion
