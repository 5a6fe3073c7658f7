#include "model/io/atomic_dir.h"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "absl/strings/str_format.h"

namespace motionedit::io {

namespace fs = std::filesystem;

absl::StatusOr<std::string> CreateStagingDirectory(const std::string& dir) {
  const std::string staging = fs::path(dir).lexically_normal().string() + ".tmp-" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(staging, ec);
  fs::create_directories(staging, ec);
  if (ec) return absl::InternalError(absl::StrFormat("cannot create '%s': %s", staging, ec.message()));
  return staging;
}

absl::Status CommitStagingDirectory(const std::string& staging, const std::string& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, dir.c_str(), RENAME_EXCHANGE) != 0)
      return absl::InternalError(
          absl::StrFormat("cannot swap '%s' into '%s': %s", staging, dir, std::strerror(errno)));
    fs::remove_all(staging, ec);  // now holds the old contents
    return absl::OkStatus();
  }
  if (auto parent = fs::path(dir).parent_path(); !parent.empty()) fs::create_directories(parent, ec);
  fs::rename(staging, dir, ec);
  if (ec) return absl::InternalError(absl::StrFormat("cannot move '%s' to '%s': %s", staging, dir, ec.message()));
  return absl::OkStatus();
}

}  // namespace motionedit::io
