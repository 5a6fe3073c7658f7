#include "server/batching.h"

#include "absl/strings/str_format.h"

namespace motionedit::server {

absl::StatusOr<Batching> ParseBatching(absl::string_view name) {
  if (name == "continuous") return Batching::kContinuous;
  if (name == "request") return Batching::kRequest;
  if (name == "none") return Batching::kNone;
  return absl::InvalidArgumentError(absl::StrFormat("--batching '%s' is not continuous, request or none", name));
}

const char* BatchingName(Batching batching) {
  switch (batching) {
    case Batching::kContinuous:
      return "continuous";
    case Batching::kRequest:
      return "request";
    case Batching::kNone:
      return "none";
  }
  return "?";
}

}  // namespace motionedit::server
