// Server configuration: Abseil flags (declared in config.cc), each also read
// from an environment variable MOTIONEDIT_<FLAG IN UPPER CASE> when it is not
// given on the command line (command line > environment > default), and the
// effective configuration as one log line (no secrets: the token file's path,
// never its contents).
// Functions are called from main's thread before the server starts.
#ifndef MOTIONEDIT_SERVER_CONFIG_H_
#define MOTIONEDIT_SERVER_CONFIG_H_

#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/batching.h"

namespace motionedit::server {

struct ServerConfig {
  std::string listen, metrics_listen, model, device, default_sampler;
  Batching batching = Batching::kContinuous;
  int cpu_workers = 0, chunk_rows = 0;  // CPU chunks (engine/edit_engine.h); 0 = automatic
  int threads = 0, max_active = 0, max_queue = 0, max_frames = 0, max_steps = 0, max_instruction_bytes = 0;
  int64_t max_tokens = 0, max_message_bytes = 0;
  double max_queue_delay_s = 0, drain_timeout_s = 0;
  bool anchor_to_floor = true;
  std::string tls_cert, tls_key, tls_client_ca, token_file;
  int max_queue_per_caller = 0, max_streams = 100;
  int64_t max_memory_bytes = 0, grpc_memory_bytes = 0;
  double keepalive_time_s = 60, keepalive_timeout_s = 20, step_timeout_s = 300;
  std::string log_level = "info";
  bool allow_insecure = false;  // plaintext beyond loopback
  bool reflection = true;
};

// Applies MOTIONEDIT_* variables to flags not on `argv`, then reads every flag.
absl::StatusOr<ServerConfig> LoadServerConfig(int argc, char** argv);
std::string DescribeConfig(const ServerConfig& config);
// Non-empty lines of the token file (one token per line; '#' comments).
absl::StatusOr<std::set<std::string>> ReadTokens(const std::string& path);
// Whether a --listen address ("host:port", "[v6]:port", "unix:path") only
// reaches this machine: localhost, 127.0.0.0/8, ::1 or a Unix socket.
bool IsLoopback(const std::string& listen);
// The bundled default model folder.
std::string DefaultModelDir();

}  // namespace motionedit::server

#endif  // MOTIONEDIT_SERVER_CONFIG_H_
