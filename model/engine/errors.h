// Engine errors the scheduler must tell apart: an out-of-memory on the
// device is RESOURCE_EXHAUSTED like a full queue, but it is marked with a
// payload so that the scheduler can re-form a smaller batch instead of
// failing the requests (docs/reliability.md).
//
// Thread-safety: free functions on values.
#ifndef MOTIONEDIT_MODEL_ENGINE_ERRORS_H_
#define MOTIONEDIT_MODEL_ENGINE_ERRORS_H_

#include <exception>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace motionedit::engine {

// RESOURCE_EXHAUSTED with `message`, marked as an out-of-memory.
absl::Status OutOfMemoryError(absl::string_view message);
// Whether `status` came from OutOfMemoryError.
bool IsOutOfMemory(const absl::Status& status);
// Whether an exception from LibTorch or the allocator reports an
// out-of-memory (std::bad_alloc, "out of memory", "can't allocate memory").
bool IsOutOfMemoryException(const std::exception& e);

}  // namespace motionedit::engine

#endif  // MOTIONEDIT_MODEL_ENGINE_ERRORS_H_
