// The server's log on stderr: timestamped lines for people, and one JSON
// object per line for machines (the request log: one line per finished
// request, docs/api.md "Request log"). Never logs tokens or request payloads.
// Thread-safe (one write per line).
#ifndef MOTIONEDIT_SERVER_LOG_H_
#define MOTIONEDIT_SERVER_LOG_H_

#include <string>

#include "nlohmann/json.hpp"

namespace motionedit::server {

// "2026-12-17T05:37:51.123Z motionedit-server: <line>"
void Log(const std::string& line);
// The same prefix, then `fields` as one line of JSON (with "time" added).
void LogJson(nlohmann::json fields);

}  // namespace motionedit::server

#endif  // MOTIONEDIT_SERVER_LOG_H_
