#include "client/cli/cli_flags.h"

#include <cmath>
#include <optional>

#include "absl/flags/commandlineflag.h"
#include "absl/flags/reflection.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"

// The help strings are short: each subcommand's usage text (`motionedit help
// COMMAND`, docs/cli.md) is the documentation.
ABSL_FLAG(std::string, server, "127.0.0.1:50051", "the motionedit server (or $MOTIONEDIT_SERVER)");
ABSL_FLAG(bool, tls, false, "use TLS");
ABSL_FLAG(std::string, ca, "", "the CA bundle for TLS");
ABSL_FLAG(std::string, cert, "", "a client certificate (with --key)");
ABSL_FLAG(std::string, key, "", "the client certificate's key");
ABSL_FLAG(std::string, token, "", "bearer token (or $MOTIONEDIT_TOKEN)");
ABSL_FLAG(std::string, token_file, "", "a file holding the bearer token");
ABSL_FLAG(double, timeout, 0, "deadline of the call in seconds (0 = none)");
ABSL_FLAG(std::string, lb, "", "load balancing policy (round_robin)");

ABSL_FLAG(std::string, in, "", "the source motion");
ABSL_FLAG(std::string, out, "", "the file to write");
ABSL_FLAG(std::string, instruction, "", "the edit instruction");
ABSL_FLAG(std::string, sampler, "", "sampler name (default: the server's)");
ABSL_FLAG(int64_t, steps, 0, "sampler steps (0 = the sampler's default)");
ABSL_FLAG(uint64_t, seed, 0, "noise seed (0 = random)");
ABSL_FLAG(double, guidance_text, 0, "text guidance scale (0 = the server's)");
ABSL_FLAG(double, guidance_motion, 0, "source guidance scale (0 = the server's)");
ABSL_FLAG(double, strength, 0, "edit strength in (0, 1] (0 = 1)");
ABSL_FLAG(std::string, lock_joints, "", "joints kept from the source");
ABSL_FLAG(std::string, lock_frames, "", "frames kept from the source");
ABSL_FLAG(int64_t, target_frames, 0, "length of the edit in frames (0 = the source's)");
ABSL_FLAG(std::string, id, "", "request id");
ABSL_FLAG(bool, json, false, "machine-readable output");
ABSL_FLAG(std::string, batch, "", "a JSONL manifest of edits");
ABSL_FLAG(std::string, out_dir, "", "where a batch writes its results");
ABSL_FLAG(int64_t, concurrency, 0, "edits in flight");
ABSL_FLAG(double, rate, 0, "open-loop arrival rate (edits per second)");
ABSL_FLAG(int64_t, requests, 20, "edits a load test sends");
ABSL_FLAG(double, duration, 0, "seconds a load test runs");
ABSL_FLAG(bool, soak, false, "soak test: checks every result");
ABSL_FLAG(std::string, service, "", "the health service to ask about");

ABSL_FLAG(double, features_fps, 30, "frame rate of a .npy features file");
ABSL_FLAG(std::string, joint_map, "", "JSON joint map for a BVH rig");
ABSL_FLAG(std::string, skeleton, "", "skeleton JSON");
ABSL_FLAG(double, fps, 0, "frame rate");
ABSL_FLAG(bool, compress, false, "deflate .npz members");
ABSL_FLAG(int64_t, frames, 8, "panels of a filmstrip");
ABSL_FLAG(std::string, view, "side", "camera: side, front or top");
ABSL_FLAG(int64_t, width, 200, "panel width in pixels");
ABSL_FLAG(int64_t, height, 300, "panel height in pixels");

namespace motionedit::cli {
namespace {

// The message for a value `flag` did not take, by its type.
std::string BadValue(const absl::CommandLineFlag& flag, const std::string& shown, const std::string& value) {
  const char* expected = "a valid value";
  if (flag.IsOfType<double>()) expected = "a number";
  if (flag.IsOfType<int64_t>()) expected = "a whole number";
  if (flag.IsOfType<uint64_t>()) expected = "a whole number >= 0";
  if (flag.IsOfType<bool>()) expected = "true or false";
  return absl::StrFormat("flag '--%s' expects %s, got '%s'", shown, expected, value);
}

}  // namespace

absl::Status ParseFlags(absl::string_view command,
                        std::initializer_list<absl::Span<const absl::string_view>> accepted,
                        const std::vector<std::string>& args, ParsedArgs* parsed) {
  auto accepts = [&](const std::string& name) {
    for (absl::Span<const absl::string_view> group : accepted)
      for (absl::string_view a : group)
        if (a == name) return true;
    return false;
  };
  bool flags_done = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (flags_done || arg.size() < 2 || arg[0] != '-') {
      parsed->positional.push_back(arg);
      continue;
    }
    if (arg == "--") {
      flags_done = true;
      continue;
    }
    if (arg == "-h" || arg == "--help") {
      parsed->help = true;
      continue;
    }
    if (arg.rfind("--", 0) != 0)
      return absl::InvalidArgumentError(absl::StrFormat(
          "unknown option '%s' for '%s' (see 'motionedit help %s')", arg, command, command));
    const size_t eq = arg.find('=');
    const std::string shown = arg.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
    const std::string name = absl::StrReplaceAll(shown, {{"-", "_"}});
    absl::CommandLineFlag* flag = accepts(name) ? absl::FindCommandLineFlag(name) : nullptr;
    if (flag == nullptr)
      return absl::InvalidArgumentError(absl::StrFormat(
          "unknown flag '--%s' for '%s' (see 'motionedit help %s')", shown, command, command));
    std::string value;
    if (eq != std::string::npos) {
      value = arg.substr(eq + 1);
    } else if (flag->IsOfType<bool>()) {
      value = "true";
    } else if (i + 1 < args.size()) {
      value = args[++i];
    } else {
      return absl::InvalidArgumentError(absl::StrFormat("flag '--%s' needs a value", shown));
    }
    std::string error;
    if (!flag->ParseFrom(value, &error)) return absl::InvalidArgumentError(BadValue(*flag, shown, value));
    if (flag->IsOfType<double>()) {
      const auto v = flag->TryGet<double>();
      if (!v || !std::isfinite(*v)) return absl::InvalidArgumentError(BadValue(*flag, shown, value));
    }
    parsed->given.insert(name);
  }
  return absl::OkStatus();
}

}  // namespace motionedit::cli
