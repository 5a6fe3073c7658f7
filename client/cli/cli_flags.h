// Every flag of the `motionedit` CLI, as typed absl flags (one registry,
// defined in cli_flags.cc), and the per-subcommand parse that routes a
// subcommand's arguments to the flags it accepts.
//
// A name may be written with dashes or underscores (`--features-fps` and
// `--features_fps` set the same flag). Flags whose default differs between
// subcommands (--fps, --concurrency, --instruction, --server from the
// environment) are read through ParsedArgs::Given, and each subcommand applies
// its own default.
//
// Everything here runs on the CLI's single thread; nothing is thread-safe.
#ifndef MOTIONEDIT_CLIENT_CLI_CLI_FLAGS_H_
#define MOTIONEDIT_CLIENT_CLI_CLI_FLAGS_H_

#include <cstdint>
#include <initializer_list>
#include <set>
#include <string>
#include <vector>

#include "absl/flags/declare.h"
#include "absl/flags/flag.h"
#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"

// Connection (edit, info, health, bench).
ABSL_DECLARE_FLAG(std::string, server);
ABSL_DECLARE_FLAG(bool, tls);
ABSL_DECLARE_FLAG(std::string, ca);
ABSL_DECLARE_FLAG(std::string, cert);
ABSL_DECLARE_FLAG(std::string, key);
ABSL_DECLARE_FLAG(std::string, token);
ABSL_DECLARE_FLAG(std::string, token_file);
ABSL_DECLARE_FLAG(double, timeout);
ABSL_DECLARE_FLAG(std::string, lb);
// Edits and load tests.
ABSL_DECLARE_FLAG(std::string, in);
ABSL_DECLARE_FLAG(std::string, out);
ABSL_DECLARE_FLAG(std::string, instruction);
ABSL_DECLARE_FLAG(std::string, sampler);
ABSL_DECLARE_FLAG(int64_t, steps);
ABSL_DECLARE_FLAG(uint64_t, seed);
ABSL_DECLARE_FLAG(double, guidance_text);
ABSL_DECLARE_FLAG(double, guidance_motion);
ABSL_DECLARE_FLAG(double, strength);
ABSL_DECLARE_FLAG(std::string, lock_joints);
ABSL_DECLARE_FLAG(std::string, lock_frames);
ABSL_DECLARE_FLAG(int64_t, target_frames);
ABSL_DECLARE_FLAG(std::string, id);
ABSL_DECLARE_FLAG(bool, json);
ABSL_DECLARE_FLAG(std::string, batch);
ABSL_DECLARE_FLAG(std::string, out_dir);
ABSL_DECLARE_FLAG(int64_t, concurrency);
ABSL_DECLARE_FLAG(double, rate);
ABSL_DECLARE_FLAG(int64_t, requests);
ABSL_DECLARE_FLAG(double, duration);
ABSL_DECLARE_FLAG(bool, soak);
ABSL_DECLARE_FLAG(std::string, service);
// Motion files (convert, render, edit).
ABSL_DECLARE_FLAG(double, features_fps);
ABSL_DECLARE_FLAG(std::string, joint_map);
ABSL_DECLARE_FLAG(std::string, skeleton);
ABSL_DECLARE_FLAG(double, fps);
ABSL_DECLARE_FLAG(bool, compress);
ABSL_DECLARE_FLAG(int64_t, frames);
ABSL_DECLARE_FLAG(std::string, view);
ABSL_DECLARE_FLAG(int64_t, width);
ABSL_DECLARE_FLAG(int64_t, height);

namespace motionedit::cli {

// What a subcommand's command line held besides its flags' values (which are
// in the absl flags).
struct ParsedArgs {
  std::vector<std::string> positional;
  bool help = false;  // -h or --help
  // Whether the flag `name` (its absl name, with underscores) was given.
  bool Given(absl::string_view name) const { return given.count(std::string(name)) > 0; }
  std::set<std::string> given;
};

// Parses `args` of `command`: `--name=value`, `--name value`, `--flag` (or
// `--flag=true|false`) for booleans; `--` ends the flags; everything else is
// positional. Only the flags named in `accepted` (absl names) are allowed.
// InvalidArgument with a one-line message naming the flag on an unknown flag,
// a missing or malformed value (a double must be finite).
absl::Status ParseFlags(absl::string_view command,
                        std::initializer_list<absl::Span<const absl::string_view>> accepted,
                        const std::vector<std::string>& args, ParsedArgs* parsed);

}  // namespace motionedit::cli

#endif  // MOTIONEDIT_CLIENT_CLI_CLI_FLAGS_H_
