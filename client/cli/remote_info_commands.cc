#include "client/cli/remote_info_commands.h"

#include <cstdio>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/cli/connection.h"
#include "google/protobuf/util/json_util.h"

namespace motionedit::cli {
namespace {

constexpr char kInfoUsage[] =
    "usage: motionedit info [--server HOST:PORT] [--json]\n"
    "\n"
    "Prints the server's model (name, architecture, frame rate, device), its\n"
    "limits, samplers and batching policy; --json prints the ModelInfo message.\n";

constexpr char kHealthUsage[] =
    "usage: motionedit health [--server HOST:PORT] [--service NAME]\n"
    "\n"
    "grpc.health.v1 check. Exit 0 when SERVING, 1 when not serving or\n"
    "unreachable (the message says which), 2 on bad arguments.\n";

int Info(const std::vector<std::string>& args) {
  constexpr absl::string_view kFlags[] = {"json"};
  ParsedArgs parsed;
  if (absl::Status s = ParseFlags("info", {kConnectionFlagNames, kFlags}, args, &parsed); !s.ok())
    return UsageError(std::string(s.message()));
  const std::vector<std::string>& positional = parsed.positional;
  const ConnectionFlags conn = ReadConnectionFlags(parsed);
  const bool json = absl::GetFlag(FLAGS_json);
  if (parsed.help) return std::fputs(kInfoUsage, stdout), std::fputs(kConnectionUsage, stdout), kExitOk;
  if (!positional.empty()) return UsageError("info: unexpected argument '" + positional[0] + "'");
  auto client = Connect(conn);
  if (!client.ok()) return Failure(client.status());
  client::CallOptions call;
  call.timeout_s = conn.timeout_s > 0 ? conn.timeout_s : 10;
  auto info = (*client)->GetModelInfo(call);
  if (!info.ok())
    return Failure(absl::StrFormat("%s: %s: %s", conn.server, absl::StatusCodeToString(info.status().code()),
                                   info.status().message()));
  if (json) {
    std::string out;
    google::protobuf::util::JsonPrintOptions o;
    o.add_whitespace = true;
    (void)google::protobuf::util::MessageToJsonString(*info, &out, o);
    std::printf("%s", out.c_str());
    return kExitOk;
  }
  std::vector<std::string> samplers(info->samplers().begin(), info->samplers().end());
  std::printf(
      "server      %s\nmodel       %s (%s) from %s\nfps         %g\ndevice      %s\nbatching    %s\n"
      "samplers    %s (default %s)\nguidance    text %.2g, motion %.2g\n"
      "limits      %d frames, %d steps, %d instruction bytes, %d active, %d queued, %lld message bytes\n",
      conn.server.c_str(), info->name().c_str(), info->architecture().c_str(), info->checkpoint().c_str(),
      info->fps(), info->device().c_str(), info->batching().c_str(), absl::StrJoin(samplers, ", ").c_str(),
      info->default_sampler().c_str(), info->guidance_text(), info->guidance_motion(), info->limits().max_frames(),
      info->limits().max_steps(), info->limits().max_instruction_bytes(), info->limits().max_active(),
      info->limits().max_queue(), static_cast<long long>(info->limits().max_message_bytes()));
  return kExitOk;
}

int Health(const std::vector<std::string>& args) {
  constexpr absl::string_view kFlags[] = {"service"};
  ParsedArgs parsed;
  if (absl::Status s = ParseFlags("health", {kConnectionFlagNames, kFlags}, args, &parsed); !s.ok())
    return UsageError(std::string(s.message()));
  const std::vector<std::string>& positional = parsed.positional;
  const ConnectionFlags conn = ReadConnectionFlags(parsed);
  const std::string service = absl::GetFlag(FLAGS_service);
  if (parsed.help) return std::fputs(kHealthUsage, stdout), std::fputs(kConnectionUsage, stdout), kExitOk;
  if (!positional.empty()) return UsageError("health: unexpected argument '" + positional[0] + "'");
  auto client = Connect(conn);
  if (!client.ok()) return Failure(client.status());
  client::CallOptions call;
  call.timeout_s = conn.timeout_s > 0 ? conn.timeout_s : 5;
  absl::Status s = (*client)->Health(service, call);
  if (!s.ok())
    return Failure(absl::StrFormat("%s: %s: %s", conn.server, absl::StatusCodeToString(s.code()), s.message()));
  std::printf("%s: SERVING\n", conn.server.c_str());
  return kExitOk;
}

}  // namespace

const Command& InfoCommand() {
  static const Command c{"info", "show the server's model, limits and policy", kInfoUsage, Info};
  return c;
}

const Command& HealthCommand() {
  static const Command c{"health", "check that a server is serving (exit 0 / 1)", kHealthUsage, Health};
  return c;
}

}  // namespace motionedit::cli
