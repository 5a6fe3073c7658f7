// Shared pieces of the `motionedit` CLI: the subcommand interface, exit codes,
// one-line error reporting and a small per-subcommand flag parser.
//
// Everything here runs on the CLI's single thread; nothing is thread-safe.
#ifndef MOTIONEDIT_CLIENT_CLI_CLI_COMMON_H_
#define MOTIONEDIT_CLIENT_CLI_CLI_COMMON_H_

#include <cstdint>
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

// Flags of one subcommand: `--name=value`, `--name value`, `--flag` for
// booleans, `--` ends the flags; everything else is positional. `-h`/`--help`
// sets *help_requested.
class FlagParser {
 public:
  explicit FlagParser(std::string command) : command_(std::move(command)) {}

  // Registers a flag; `*set` (optional) becomes true when it is given.
  void AddDouble(const std::string& name, double* value, bool* set = nullptr);
  // Whole numbers, parsed exactly (a seed past 2^53 keeps every digit).
  void AddInt(const std::string& name, int64_t* value, bool* set = nullptr);
  void AddUint(const std::string& name, uint64_t* value, bool* set = nullptr);
  void AddString(const std::string& name, std::string* value, bool* set = nullptr);
  void AddBool(const std::string& name, bool* value);

  // Parses `args`; InvalidArgument with a one-line message on an unknown flag,
  // a missing or malformed value.
  absl::Status Parse(const std::vector<std::string>& args, std::vector<std::string>* positional,
                     bool* help_requested) const;

 private:
  enum class Kind { kDouble, kInt, kUint, kString, kBool };
  struct Flag {
    std::string name;
    Kind kind;
    void* value;
    bool* set;
  };
  std::string command_;
  std::vector<Flag> flags_;
};

}  // namespace motionedit::cli

#endif  // MOTIONEDIT_CLIENT_CLI_CLI_COMMON_H_
