// The scheduler's batching policy (docs/api.md, "Scheduling"), parsed once
// from --batching. Plain values and functions; thread-safe.
#ifndef MOTIONEDIT_SERVER_BATCHING_H_
#define MOTIONEDIT_SERVER_BATCHING_H_

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace motionedit::server {

enum class Batching {
  kContinuous,  // requests join and leave the running batch between steps
  kRequest,     // whole requests batched: a batch starts full or after the queue delay
  kNone,        // one request at a time
};

// "continuous", "request" or "none"; InvalidArgument naming --batching otherwise.
absl::StatusOr<Batching> ParseBatching(absl::string_view name);
const char* BatchingName(Batching batching);

}  // namespace motionedit::server

#endif  // MOTIONEDIT_SERVER_BATCHING_H_
