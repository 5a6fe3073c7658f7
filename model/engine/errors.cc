#include "model/engine/errors.h"

#include <new>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/cord.h"
#include "absl/strings/match.h"

namespace motionedit::engine {
namespace {

constexpr absl::string_view kOutOfMemoryPayload = "type.motionedit/engine.OutOfMemory";

}  // namespace

absl::Status OutOfMemoryError(absl::string_view message) {
  absl::Status s = absl::ResourceExhaustedError(message);
  s.SetPayload(kOutOfMemoryPayload, absl::Cord("1"));
  return s;
}

bool IsOutOfMemory(const absl::Status& status) {
  return status.code() == absl::StatusCode::kResourceExhausted && status.GetPayload(kOutOfMemoryPayload).has_value();
}

bool IsOutOfMemoryException(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e)) return true;
  const std::string what = absl::AsciiStrToLower(e.what());
  // CUDA: "CUDA out of memory. Tried to allocate ..."; the CPU allocator:
  // "DefaultCPUAllocator: can't allocate memory: you tried to allocate ...".
  return absl::StrContains(what, "out of memory") || absl::StrContains(what, "can't allocate memory");
}

}  // namespace motionedit::engine
