// Shared pieces of the `motionedit` CLI: the subcommand interface, exit codes,
// one-line error reporting. The flags are in cli_flags.h.
//
// Everything here runs on the CLI's single thread; nothing is thread-safe.
#ifndef MOTIONEDIT_CLIENT_CLI_CLI_COMMON_H_
#define MOTIONEDIT_CLIENT_CLI_CLI_COMMON_H_

#include <string>
#include <vector>

#include "absl/status/status.h"

namespace motionedit::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // the command ran and failed (I/O, bad data)
inline constexpr int kExitUsage = 2;    // bad command line

// A subcommand: `motionedit NAME ARGS...`. `run` gets the arguments after NAME
// and returns the exit code. Instances are static constants.
struct Command {
  const char* name;
  const char* summary;  // one line for `motionedit help`
  const char* usage;    // full help text for `motionedit help NAME`
  int (*run)(const std::vector<std::string>& args);
};

// Prints "motionedit: error: MESSAGE" (newlines folded) on stderr and returns
// kExitUsage / kExitFailure.
int UsageError(const std::string& message);
int Failure(const std::string& message);
// The same for a failed status: InvalidArgument from argument checks is the
// caller's to classify, so this always returns kExitFailure.
int Failure(const absl::Status& status);

}  // namespace motionedit::cli

#endif  // MOTIONEDIT_CLIENT_CLI_CLI_COMMON_H_
