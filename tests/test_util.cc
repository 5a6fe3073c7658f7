#include "tests/test_util.h"

#include <poll.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace motionedit::testing {

std::string MakeTempDir(const std::string& name) {
  const char* base = std::getenv("TEST_TMPDIR");
  std::filesystem::path root = base ? base : std::filesystem::temp_directory_path();
  std::filesystem::path dir =
      root / ("motionedit-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

int RunCommand(const std::string& command, std::string* output) {
  std::string full = command + " 2>&1";
  FILE* pipe = ::popen(full.c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buf;
  output->clear();
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) output->append(buf.data(), n);
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string BinaryPath(const std::string& name) {
  return std::string(MOTIONEDIT_BINARY_DIR) + "/bin/" + name;
}

std::string TestDevice() {
  const char* d = std::getenv("MOTIONEDIT_TEST_DEVICE");
  return d != nullptr && *d != '\0' ? d : "cpu";
}

namespace {

// Milliseconds left until `deadline`, at least 0.
int MillisecondsLeft(std::chrono::steady_clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
  return static_cast<int>(std::max<int64_t>(0, left.count()));
}

}  // namespace

bool WaitForDirectoryEvent(const std::string& dir, const std::function<bool()>& ready,
                           std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  const int fd = inotify_init1(IN_CLOEXEC | IN_NONBLOCK);
  if (fd < 0) return ready();
  const bool watched =
      inotify_add_watch(fd, dir.c_str(), IN_CREATE | IN_MODIFY | IN_CLOSE_WRITE | IN_MOVED_TO) >= 0;
  // The watch is in place before the first check, so no change between the
  // check and the wait is missed.
  bool ok = ready();
  while (watched && !ok && MillisecondsLeft(deadline) > 0) {
    pollfd p = {fd, POLLIN, 0};
    if (::poll(&p, 1, MillisecondsLeft(deadline)) > 0) {
      std::array<char, 4096> events;
      while (::read(fd, events.data(), events.size()) > 0) {
      }
    }
    ok = ready();
  }
  ::close(fd);
  return ok;
}

bool ReadUntil(int fd, const std::string& text, std::string* seen, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (seen->find(text) == std::string::npos) {
    const int left = MillisecondsLeft(deadline);
    if (left == 0) return false;
    pollfd p = {fd, POLLIN, 0};
    if (::poll(&p, 1, left) <= 0) return false;
    std::array<char, 4096> buf;
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n <= 0) return seen->find(text) != std::string::npos;  // closed
    seen->append(buf.data(), static_cast<size_t>(n));
  }
  return true;
}

}  // namespace motionedit::testing
