// The server's log on stderr: timestamped lines for people, and one JSON
// object per line for machines (the request log: one line per finished
// request, docs/api.md "Request log"). Never logs tokens or request payloads.
// Thread-safe (one write per line).
#ifndef MOTIONEDIT_SERVER_LOG_H_
#define MOTIONEDIT_SERVER_LOG_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "nlohmann/json.hpp"

namespace motionedit::server {

enum class LogLevel { kInfo = 0, kWarning = 1, kError = 2 };
// "info" | "warning" | "error".
absl::StatusOr<LogLevel> ParseLogLevel(absl::string_view name);
// Lines less severe than `level` are not written (default: info).
void SetLogLevel(LogLevel level);

// "2026-12-17T05:37:51.123Z motionedit-server: <line>". A line that starts
// with "error:" is an error, with "warning:" a warning, else info.
void Log(const std::string& line);
// The same prefix, then `fields` as one line of JSON (with "time" and
// "level" added).
void LogJson(nlohmann::json fields, LogLevel level = LogLevel::kInfo);

}  // namespace motionedit::server

#endif  // MOTIONEDIT_SERVER_LOG_H_
