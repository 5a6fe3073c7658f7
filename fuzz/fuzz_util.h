// Helpers shared by the libFuzzer targets of fuzz/.
#ifndef MOTIONEDIT_FUZZ_FUZZ_UTIL_H_
#define MOTIONEDIT_FUZZ_FUZZ_UTIL_H_

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

// An invariant of a successful parse: abort (libFuzzer reports a crash and
// writes the input) when it does not hold.
#define FUZZ_CHECK(cond)                                                             \
  do {                                                                               \
    if (!(cond)) {                                                                   \
      std::fprintf(stderr, "%s:%d: FUZZ_CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                  \
    }                                                                                \
  } while (0)

namespace motionedit::fuzz {

// A key fuzz_npz asks for to check that a missing key is an error. An archive
// may hold it too (the fuzzer writes any name; make_seeds writes one that
// does), and then it is read like any other.
inline constexpr std::string_view kAbsentNpzKey = "no such key, surely";

inline std::string_view AsText(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Equal values, or both NaN.
inline bool SameValue(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// A scratch file of this process, $TMPDIR (else /tmp)/motionedit-fuzz-<pid>-<tag>,
// for readers that take only a path. Rewritten on every Write; removed at exit.
class ScratchFile {
 public:
  explicit ScratchFile(std::string_view tag) {
    const char* dir = std::getenv("TMPDIR");
    path_ = std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/motionedit-fuzz-" +
            std::to_string(::getpid()) + "-" + std::string(tag);
  }
  ~ScratchFile() { std::remove(path_.c_str()); }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  // Writes `bytes` to the file (aborts when it cannot) and returns its path.
  // Overwrites in place and then cuts the file to size: truncating to zero
  // first (fopen "wb") costs milliseconds per call on ext4 (auto_da_alloc).
  const std::string& Write(std::string_view bytes) {
    const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0600);
    FUZZ_CHECK(fd >= 0);
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::pwrite(fd, bytes.data() + done, bytes.size() - done, static_cast<off_t>(done));
      FUZZ_CHECK(n > 0);
      done += static_cast<size_t>(n);
    }
    FUZZ_CHECK(::ftruncate(fd, static_cast<off_t>(bytes.size())) == 0);
    FUZZ_CHECK(::close(fd) == 0);
    return path_;
  }

 private:
  std::string path_;
};

}  // namespace motionedit::fuzz

#endif  // MOTIONEDIT_FUZZ_FUZZ_UTIL_H_
