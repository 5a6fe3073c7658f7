#include "server/config.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "absl/flags/flag.h"
#include "absl/flags/reflection.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "absl/time/time.h"
#include "model/diffusion/sampler_names.h"
#include "server/log.h"

ABSL_FLAG(std::string, listen, "127.0.0.1:50051", "gRPC address host:port (port 0 = any free port)");
ABSL_FLAG(std::string, metrics_listen, "127.0.0.1:9464", "Prometheus /metrics address host:port ('' = off)");
ABSL_FLAG(std::string, model, "", "checkpoint folder (default: the bundled model)");
ABSL_FLAG(std::string, device, "cpu", "cpu or cuda");
ABSL_FLAG(int, threads, 0, "LibTorch intra-op threads (0 = automatic: 1 on the CPU, see docs/performance.md)");
ABSL_FLAG(int, cpu_workers, 0, "CPU: threads that run a step's denoiser chunks (0 = one per core; docs/engine.md)");
ABSL_FLAG(int, chunk_rows, 0, "CPU: denoiser rows per chunk (0 = as many as fit the core's cache; docs/engine.md)");
ABSL_FLAG(std::string, batching, "continuous", "batching policy: continuous, request or none");
ABSL_FLAG(int, max_active, 16, "edits denoised together at most");
ABSL_FLAG(int, max_queue, 64, "edits waiting for a slot at most (more: RESOURCE_EXHAUSTED)");
ABSL_FLAG(int64_t, max_tokens, 0, "token budget: source + target frames of the active edits (0 = none)");
ABSL_FLAG(absl::Duration, max_queue_delay, absl::Milliseconds(10), "request batching: longest wait to fill a batch");
ABSL_FLAG(int, max_frames, 300, "longest source or target, frames at the model's rate");
ABSL_FLAG(int, max_steps, 1000, "most denoising steps a request may ask for");
ABSL_FLAG(int, max_instruction_bytes, 512, "longest instruction, bytes");
ABSL_FLAG(int64_t, max_message_bytes, 64 << 20, "largest gRPC message received or sent, bytes");
ABSL_FLAG(bool, anchor_to_floor, true, "stand every edit on its source's floor (docs/engine.md)");
ABSL_FLAG(std::string, default_sampler, "ddpm", "sampler when a request names none: ddpm, ddim or dpmpp2m");
ABSL_FLAG(absl::Duration, drain_timeout, absl::Seconds(30), "on SIGTERM: how long in-flight edits may finish");
ABSL_FLAG(std::string, tls_cert, "", "PEM server certificate (with --tls_key: serve TLS)");
ABSL_FLAG(std::string, tls_key, "", "PEM server private key");
ABSL_FLAG(std::string, tls_client_ca, "", "PEM CA bundle: require and verify client certificates");
ABSL_FLAG(int, max_queue_per_caller, 0,
          "edits one caller (token, or host without tokens) may have waiting at most (0 = all of --max_queue)");
ABSL_FLAG(int64_t, max_memory, int64_t{2} << 30,
          "bytes the queued and active edits may hold, estimated at admission (0 = no bound; docs/reliability.md)");
ABSL_FLAG(int64_t, grpc_memory, 0, "gRPC's ResourceQuota: bytes for its buffers across connections (0 = gRPC's default)");
ABSL_FLAG(int, max_streams, 100, "concurrent calls per client connection at most (HTTP/2 MAX_CONCURRENT_STREAMS)");
ABSL_FLAG(absl::Duration, keepalive_time, absl::Seconds(60),
          "ping an idle connection this often; one that does not answer within --keepalive_timeout is closed");
ABSL_FLAG(absl::Duration, keepalive_timeout, absl::Seconds(20), "how long a keepalive ping may go unanswered");
ABSL_FLAG(absl::Duration, step_timeout, absl::Minutes(5),
          "a denoising step running longer turns health NOT_SERVING until it returns (0 = no watchdog)");
ABSL_FLAG(bool, allow_insecure, false,
          "serve plaintext gRPC on a --listen address beyond loopback (without it, such an address needs TLS)");
ABSL_FLAG(std::string, reflection, "auto",
          "gRPC server reflection: on, off, or auto (on without --token_file; reflection is not authenticated)");
ABSL_FLAG(std::string, log_level, "info", "least severe log line written: info, warning or error");
ABSL_FLAG(std::string, token_file, "", "file of accepted bearer tokens, one per line (UNAUTHENTICATED without one)");

namespace motionedit::server {
namespace {

constexpr const char* kFlags[] = {"listen", "metrics_listen", "model", "device", "threads", "batching",
                                  "max_active", "max_queue", "max_tokens", "max_queue_delay", "max_frames",
                                  "max_steps", "max_instruction_bytes", "max_message_bytes", "anchor_to_floor", "default_sampler",
                                  "drain_timeout", "tls_cert", "tls_key", "tls_client_ca", "token_file",
                                  "max_queue_per_caller", "max_memory", "grpc_memory", "max_streams",
                                  "keepalive_time", "keepalive_timeout", "log_level", "allow_insecure",
                                  "reflection", "step_timeout", "cpu_workers", "chunk_rows"};

bool OnCommandLine(int argc, char** argv, const std::string& name) {
  for (int i = 1; i < argc; ++i) {
    absl::string_view a = argv[i];
    if (!absl::ConsumePrefix(&a, "--") && !absl::ConsumePrefix(&a, "-")) continue;
    if (a == name || absl::StartsWith(a, name + "=") || a == "no" + name) return true;
  }
  return false;
}

}  // namespace

bool IsLoopback(const std::string& listen) {
  if (absl::StartsWith(listen, "unix:")) return true;
  const size_t colon = listen.rfind(':');
  std::string host = colon == std::string::npos ? listen : listen.substr(0, colon);
  if (absl::StartsWith(host, "[") && absl::EndsWith(host, "]")) host = host.substr(1, host.size() - 2);
  host = absl::AsciiStrToLower(host);
  return host == "localhost" || host == "::1" || absl::StartsWith(host, "127.");
}

std::string DefaultModelDir() {
  if (const char* env = std::getenv("MOTIONEDIT_DEFAULT_MODEL"); env && *env) return env;
  return MOTIONEDIT_DEFAULT_MODEL_DIR;
}

absl::StatusOr<ServerConfig> LoadServerConfig(int argc, char** argv) {
  for (const char* name : kFlags) {
    const std::string var = "MOTIONEDIT_" + absl::AsciiStrToUpper(name);
    const char* value = std::getenv(var.c_str());
    if (!value || OnCommandLine(argc, argv, name)) continue;
    absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
    std::string error;
    if (!flag || !flag->ParseFrom(value, &error))
      return absl::InvalidArgumentError(absl::StrFormat("%s='%s': %s", var, value, error));
  }
  ServerConfig c;
  c.listen = absl::GetFlag(FLAGS_listen);
  c.metrics_listen = absl::GetFlag(FLAGS_metrics_listen);
  c.model = absl::GetFlag(FLAGS_model).empty() ? DefaultModelDir() : absl::GetFlag(FLAGS_model);
  c.device = absl::GetFlag(FLAGS_device);
  c.threads = absl::GetFlag(FLAGS_threads);
  c.cpu_workers = absl::GetFlag(FLAGS_cpu_workers);
  c.chunk_rows = absl::GetFlag(FLAGS_chunk_rows);
  if (absl::StatusOr<Batching> b = ParseBatching(absl::GetFlag(FLAGS_batching)); b.ok())
    c.batching = *b;
  else
    return b.status();
  c.max_active = absl::GetFlag(FLAGS_max_active);
  c.max_queue = absl::GetFlag(FLAGS_max_queue);
  c.max_tokens = absl::GetFlag(FLAGS_max_tokens);
  c.max_queue_delay_s = absl::ToDoubleSeconds(absl::GetFlag(FLAGS_max_queue_delay));
  c.max_frames = absl::GetFlag(FLAGS_max_frames);
  c.max_steps = absl::GetFlag(FLAGS_max_steps);
  c.max_instruction_bytes = absl::GetFlag(FLAGS_max_instruction_bytes);
  c.max_message_bytes = absl::GetFlag(FLAGS_max_message_bytes);
  c.anchor_to_floor = absl::GetFlag(FLAGS_anchor_to_floor);
  c.default_sampler = absl::GetFlag(FLAGS_default_sampler);
  c.drain_timeout_s = absl::ToDoubleSeconds(absl::GetFlag(FLAGS_drain_timeout));
  c.tls_cert = absl::GetFlag(FLAGS_tls_cert);
  c.tls_key = absl::GetFlag(FLAGS_tls_key);
  c.tls_client_ca = absl::GetFlag(FLAGS_tls_client_ca);
  c.token_file = absl::GetFlag(FLAGS_token_file);
  c.max_queue_per_caller = absl::GetFlag(FLAGS_max_queue_per_caller);
  c.max_memory_bytes = absl::GetFlag(FLAGS_max_memory);
  c.grpc_memory_bytes = absl::GetFlag(FLAGS_grpc_memory);
  c.max_streams = absl::GetFlag(FLAGS_max_streams);
  c.keepalive_time_s = absl::ToDoubleSeconds(absl::GetFlag(FLAGS_keepalive_time));
  c.keepalive_timeout_s = absl::ToDoubleSeconds(absl::GetFlag(FLAGS_keepalive_timeout));
  c.log_level = absl::AsciiStrToLower(absl::GetFlag(FLAGS_log_level));
  c.allow_insecure = absl::GetFlag(FLAGS_allow_insecure);
  c.step_timeout_s = absl::ToDoubleSeconds(absl::GetFlag(FLAGS_step_timeout));
  const std::string reflection = absl::AsciiStrToLower(absl::GetFlag(FLAGS_reflection));
  auto bad = [](const std::string& m) { return absl::InvalidArgumentError(m); };
  if (c.listen.empty()) return bad("--listen must be host:port");
  if (c.device != "cpu" && c.device != "cuda") return bad("--device must be cpu or cuda");
  if (c.max_frames < 2) return bad("--max_frames must be >= 2");
  if (c.max_steps < 1) return bad("--max_steps must be >= 1");
  if (c.max_instruction_bytes < 1) return bad("--max_instruction_bytes must be >= 1");
  if (c.max_message_bytes < 1024 || c.max_message_bytes > (int64_t{1} << 31) - 1)
    return bad("--max_message_bytes must be in [1024, 2^31-1]");
  if (auto name = diffusion::CanonicalSamplerName(c.default_sampler); name.ok())
    c.default_sampler = *name;
  else
    return bad(absl::StrCat("--default_sampler must be ", diffusion::SamplerNameList(), " (or an alias)"));
  if (c.drain_timeout_s < 0) return bad("--drain_timeout must be >= 0");
  if (c.max_queue_per_caller < 0) return bad("--max_queue_per_caller must be >= 0");
  if (c.max_memory_bytes < 0) return bad("--max_memory must be >= 0 bytes");
  if (c.grpc_memory_bytes < 0) return bad("--grpc_memory must be >= 0 bytes");
  if (c.max_streams < 1) return bad("--max_streams must be >= 1");
  if (c.step_timeout_s < 0) return bad("--step_timeout must be >= 0");
  if (c.cpu_workers < 0 || c.cpu_workers > 256) return bad("--cpu_workers must be in [0, 256]");
  if (c.chunk_rows < 0) return bad("--chunk_rows must be >= 0");
  if (c.keepalive_time_s < 1) return bad("--keepalive_time must be >= 1s");
  if (c.keepalive_timeout_s <= 0) return bad("--keepalive_timeout must be > 0");
  if (!ParseLogLevel(c.log_level).ok()) return bad("--log_level must be info, warning or error");
  if (reflection != "auto" && reflection != "on" && reflection != "off")
    return bad("--reflection must be on, off or auto");
  c.reflection = reflection == "on" || (reflection == "auto" && c.token_file.empty());
  if (c.tls_cert.empty() && !c.allow_insecure && !IsLoopback(c.listen))
    return bad(absl::StrFormat(
        "--listen %s reaches beyond this machine without TLS: serve with --tls_cert/--tls_key, or pass "
        "--allow_insecure where the network is trusted or encrypted elsewhere (a service mesh; docs/deploy.md)",
        c.listen));
  if (c.tls_cert.empty() != c.tls_key.empty()) return bad("--tls_cert and --tls_key go together");
  if (!c.tls_client_ca.empty() && c.tls_cert.empty()) return bad("--tls_client_ca needs --tls_cert and --tls_key");
  return c;
}

std::string DescribeConfig(const ServerConfig& c) {
  return absl::StrFormat(
      "listen=%s metrics_listen=%s model=%s device=%s threads=%d batching=%s max_active=%d max_queue=%d "
      "max_tokens=%d max_queue_delay=%gs max_frames=%d max_steps=%d max_instruction_bytes=%d max_message_bytes=%d "
      "anchor_to_floor=%s default_sampler=%s drain_timeout=%gs tls=%s client_ca=%s token_file=%s "
      "max_queue_per_caller=%d max_memory=%d grpc_memory=%d max_streams=%d keepalive_time=%gs "
      "keepalive_timeout=%gs log_level=%s allow_insecure=%s reflection=%s step_timeout=%gs cpu_workers=%d chunk_rows=%d",
      c.listen, c.metrics_listen.empty() ? "(off)" : c.metrics_listen, c.model, c.device, c.threads, BatchingName(c.batching),
      c.max_active, c.max_queue, c.max_tokens, c.max_queue_delay_s, c.max_frames, c.max_steps,
      c.max_instruction_bytes, c.max_message_bytes, c.anchor_to_floor ? "true" : "false", c.default_sampler, c.drain_timeout_s,
      c.tls_cert.empty() ? "off" : "on", c.tls_client_ca.empty() ? "(none)" : c.tls_client_ca,
      c.token_file.empty() ? "(none)" : c.token_file, c.max_queue_per_caller, c.max_memory_bytes,
      c.grpc_memory_bytes, c.max_streams, c.keepalive_time_s, c.keepalive_timeout_s, c.log_level,
      c.allow_insecure ? "true" : "false", c.reflection ? "on" : "off", c.step_timeout_s, c.cpu_workers, c.chunk_rows);
}

absl::StatusOr<std::set<std::string>> ReadTokens(const std::string& path) {
  std::ifstream f(path);
  if (!f) return absl::NotFoundError(absl::StrFormat("cannot read the token file %s", path));
  std::set<std::string> tokens;
  std::string line;
  while (std::getline(f, line)) {
    absl::string_view t = absl::StripAsciiWhitespace(line);
    if (t.empty() || t[0] == '#') continue;
    tokens.insert(std::string(t));
  }
  if (tokens.empty()) return absl::InvalidArgumentError(absl::StrFormat("the token file %s holds no token", path));
  return tokens;
}

}  // namespace motionedit::server
