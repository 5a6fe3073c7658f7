#include "server/log.h"

#include <cstdio>

#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace motionedit::server {
namespace {

std::string Now() { return absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", absl::Now(), absl::UTCTimeZone()); }

}  // namespace

void Log(const std::string& line) {
  const std::string out = Now() + " motionedit-server: " + line + "\n";
  std::fwrite(out.data(), 1, out.size(), stderr);  // one write: lines from threads do not interleave
  std::fflush(stderr);
}

void LogJson(nlohmann::json fields) {
  fields["time"] = Now();
  Log(fields.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

}  // namespace motionedit::server
