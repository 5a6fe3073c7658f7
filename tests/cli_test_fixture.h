// The fixture of the `motionedit` CLI tests: a fresh temporary folder per
// test, running the binary, and the one-line error check. Test thread only.
#ifndef MOTIONEDIT_TESTS_CLI_TEST_FIXTURE_H_
#define MOTIONEDIT_TESTS_CLI_TEST_FIXTURE_H_

#include <algorithm>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/test_util.h"

namespace motionedit::testing {

class CliFixture : public ::testing::Test {
 protected:
  explicit CliFixture(std::string subcommand = "") : subcommand_(std::move(subcommand)) {}
  void SetUp() override { dir_ = MakeTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  // Runs `motionedit [SUBCOMMAND] ARGS`; returns the exit status.
  int Run(const std::string& args) {
    return RunCommand(BinaryPath("motionedit") + (subcommand_.empty() ? "" : " " + subcommand_) + " " + args,
                      &output_);
  }
  // Asserts the output is exactly one "motionedit: error: ..." line.
  void ExpectOneLineError() {
    EXPECT_THAT(output_, ::testing::StartsWith("motionedit: error: "));
    EXPECT_EQ(std::count(output_.begin(), output_.end(), '\n'), 1) << output_;
  }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }

  std::string subcommand_;
  std::string dir_;
  std::string output_;
};

}  // namespace motionedit::testing

#endif  // MOTIONEDIT_TESTS_CLI_TEST_FIXTURE_H_
