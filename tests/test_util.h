// Helpers shared by the test binaries: temporary directories and running the
// project's command-line tools. Not thread-safe; tests call them from one thread.
#ifndef MOTIONEDIT_TESTS_TEST_UTIL_H_
#define MOTIONEDIT_TESTS_TEST_UTIL_H_

#include <string>

namespace motionedit::testing {

// A fresh, empty directory under the test's temporary root, removed by the
// test's TearDown of the caller or left for inspection on failure.
std::string MakeTempDir(const std::string& name);

// Runs a shell command, returns its exit status; stdout+stderr go to *output.
int RunCommand(const std::string& command, std::string* output);

// Path of a binary built by this project (e.g. "motionedit").
std::string BinaryPath(const std::string& name);
// The device the engine tests run on: $MOTIONEDIT_TEST_DEVICE ("cuda" under
// scripts/gpu_check), default "cpu".
std::string TestDevice();

}  // namespace motionedit::testing

#endif  // MOTIONEDIT_TESTS_TEST_UTIL_H_
