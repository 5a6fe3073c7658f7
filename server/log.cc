#include "server/log.h"

#include <atomic>
#include <cstdio>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace motionedit::server {
namespace {

std::string Now() { return absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", absl::Now(), absl::UTCTimeZone()); }

std::atomic<int> g_level{static_cast<int>(LogLevel::kInfo)};

bool Enabled(LogLevel level) { return static_cast<int>(level) >= g_level.load(std::memory_order_relaxed); }

void Write(const std::string& line) {
  const std::string out = Now() + " motionedit-server: " + line + "\n";
  std::fwrite(out.data(), 1, out.size(), stderr);  // one write: lines from threads do not interleave
  std::fflush(stderr);
}

}  // namespace

absl::StatusOr<LogLevel> ParseLogLevel(absl::string_view name) {
  if (name == "info") return LogLevel::kInfo;
  if (name == "warning") return LogLevel::kWarning;
  if (name == "error") return LogLevel::kError;
  return absl::InvalidArgumentError(absl::StrCat("log level '", name, "' is not info, warning or error"));
}

void SetLogLevel(LogLevel level) { g_level.store(static_cast<int>(level), std::memory_order_relaxed); }

void Log(const std::string& line) {
  const LogLevel level = absl::StartsWith(line, "error:")     ? LogLevel::kError
                         : absl::StartsWith(line, "warning:") ? LogLevel::kWarning
                                                              : LogLevel::kInfo;
  if (Enabled(level)) Write(line);
}

void LogJson(nlohmann::json fields, LogLevel level) {
  if (!Enabled(level)) return;
  fields["time"] = Now();
  fields["level"] = level == LogLevel::kError ? "error" : level == LogLevel::kWarning ? "warning" : "info";
  Write(fields.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

}  // namespace motionedit::server
