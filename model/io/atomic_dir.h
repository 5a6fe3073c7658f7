// Atomic replacement of a whole directory (datasets, checkpoints): write into a
// staging directory beside the target, then swap it in with one rename, so a
// crash or SIGKILL at any moment leaves either the complete old or the complete
// new directory under the target's name — never a half-written or missing one.
// Thread-safe (no shared state); concurrent writers of one target must be
// serialised by the caller.
#ifndef MOTIONEDIT_MODEL_IO_ATOMIC_DIR_H_
#define MOTIONEDIT_MODEL_IO_ATOMIC_DIR_H_

#include <string>

#include "absl/status/statusor.h"

namespace motionedit::io {

// Creates an empty staging directory "<dir>.tmp-<pid>" (removing a stale one).
absl::StatusOr<std::string> CreateStagingDirectory(const std::string& dir);

// Moves `staging` to `dir`. When `dir` exists, the two are exchanged atomically
// (renameat2 RENAME_EXCHANGE) and the old contents are then removed.
absl::Status CommitStagingDirectory(const std::string& staging, const std::string& dir);

}  // namespace motionedit::io

#endif  // MOTIONEDIT_MODEL_IO_ATOMIC_DIR_H_
