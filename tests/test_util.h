// Helpers shared by the test binaries: temporary directories and running the
// project's command-line tools. Not thread-safe; tests call them from one thread.
#ifndef MOTIONEDIT_TESTS_TEST_UTIL_H_
#define MOTIONEDIT_TESTS_TEST_UTIL_H_

#include <chrono>
#include <functional>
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

// Blocks until ready() holds, re-checking it whenever a file in the existing
// directory `dir` is created, written, closed or renamed into it (an inotify
// watch: no timer polling), or until `timeout` passes. Returns ready()'s
// last answer.
bool WaitForDirectoryEvent(const std::string& dir, const std::function<bool()>& ready,
                           std::chrono::milliseconds timeout);
// Reads the file descriptor `fd` (a child's stderr pipe), appending to
// *seen, until *seen contains `text`, the pipe closes or `timeout` passes
// (poll(2) on the descriptor). Returns whether the text was seen.
bool ReadUntil(int fd, const std::string& text, std::string* seen, std::chrono::milliseconds timeout);

}  // namespace motionedit::testing

#endif  // MOTIONEDIT_TESTS_TEST_UTIL_H_
