// motionedit-server: loads the edit model once and serves MotionEditor over
// gRPC (docs/api.md): continuous batching on one engine thread, health
// checking, reflection, Prometheus metrics, TLS and bearer tokens, graceful
// drain on SIGTERM/SIGINT. Flags (and MOTIONEDIT_* variables): server/config.cc.
#include <signal.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <thread>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/resource_quota.h>
#include <grpcpp/health_check_service_interface.h>

#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/strings/match.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "model/diffusion/sampler_names.h"
#include "model/engine/engine_factory.h"
#include "server/config.h"
#include "server/log.h"
#include "server/metrics.h"
#include "server/scheduler.h"
#include "server/service.h"
#include "server/token_auth.h"

namespace {

using namespace motionedit;

using server::Log;

absl::StatusOr<std::string> ReadFile(const std::string& path, const char* what) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return absl::NotFoundError(absl::StrFormat("cannot read %s %s", what, path));
  std::string data;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) data.append(buf, n);
  std::fclose(f);
  return data;
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> Credentials(const server::ServerConfig& c,
                                                                      const std::set<std::string>& tokens) {
  if (c.tls_cert.empty()) return grpc::InsecureServerCredentials();
  auto cert = ReadFile(c.tls_cert, "the TLS certificate");
  auto key = ReadFile(c.tls_key, "the TLS key");
  if (!cert.ok()) return cert.status();
  if (!key.ok()) return key.status();
  grpc::SslServerCredentialsOptions o;
  o.pem_key_cert_pairs.push_back({*key, *cert});
  if (!c.tls_client_ca.empty()) {
    auto ca = ReadFile(c.tls_client_ca, "the client CA bundle");
    if (!ca.ok()) return ca.status();
    o.pem_root_certs = *ca;
    o.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  std::shared_ptr<grpc::ServerCredentials> creds = grpc::SslServerCredentials(o);
  // Tokens are checked in the transport, before any handler or message.
  if (!tokens.empty()) creds->SetAuthMetadataProcessor(std::make_shared<server::TokenAuthProcessor>(tokens));
  return creds;
}

v1::ModelInfo MakeInfo(const engine::EditEngine& e, const server::ServerConfig& c) {
  v1::ModelInfo info;
  const engine::ModelDescription& m = e.description();
  info.set_name(m.name);
  info.set_architecture(m.architecture);
  info.set_config_json(m.config_json);
  info.set_fps(static_cast<float>(engine::kModelFps));
  v1::Limits* l = info.mutable_limits();
  l->set_max_frames(e.limits().max_frames);
  l->set_max_steps(e.limits().max_steps);
  l->set_max_instruction_bytes(e.limits().max_instruction_bytes);
  l->set_max_active(c.max_active);
  l->set_max_queue(c.max_queue);
  l->set_max_message_bytes(c.max_message_bytes);
  for (const std::string& s : diffusion::SamplerNames()) info.add_samplers(s);
  info.set_default_sampler(c.default_sampler);
  info.set_device(c.device);
  info.set_batching(server::BatchingName(c.batching));
  // The model folder's name, not its path on the server (no filesystem layout leaks).
  std::filesystem::path dir = std::filesystem::path(c.model).lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();  // "models/default/"
  info.set_checkpoint(dir.filename().string());
  info.set_guidance_text(static_cast<float>(m.guidance_text));
  info.set_guidance_motion(static_cast<float>(m.guidance_motion));
  return info;
}

// SIGTERM/SIGINT (blocked in every thread since main began) are taken by
// one thread from the start: while the model loads they stop the process
// at once (nothing is in flight, and a load can take minutes); once the
// server is ready they start the drain.
class ShutdownSignal {
 public:
  ShutdownSignal() {
    std::thread([this] {
      sigset_t set;
      sigemptyset(&set);
      sigaddset(&set, SIGTERM);
      sigaddset(&set, SIGINT);
      int sig = 0;
      sigwait(&set, &sig);
      std::lock_guard<std::mutex> l(mu_);
      if (!serving_) {
        Log(absl::StrFormat("%s while loading the model: stopping", sig == SIGTERM ? "SIGTERM" : "SIGINT"));
        std::_Exit(0);
      }
      sig_ = sig;
      cv_.notify_all();
    }).detach();  // it ends with the first signal (or with the process)
  }
  // From now on a signal starts the drain instead of stopping the process.
  void Serving() {
    std::lock_guard<std::mutex> l(mu_);
    serving_ = true;
  }
  // Waits for the signal; returns it.
  int Wait() {
    std::unique_lock<std::mutex> l(mu_);
    cv_.wait(l, [&] { return sig_ != 0; });
    return sig_;
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool serving_ = false;
  int sig_ = 0;
};

int Run(const server::ServerConfig& config) {
  // Leaked on purpose: its thread may still be waiting when Run returns.
  ShutdownSignal* signals = new ShutdownSignal();
  server::ServiceOptions so;
  so.default_sampler = config.default_sampler;
  if (!config.token_file.empty()) {
    auto tokens = server::ReadTokens(config.token_file);
    if (!tokens.ok()) return Log("error: " + std::string(tokens.status().message())), 1;
    so.tokens = *tokens;
    if (config.tls_cert.empty())
      Log("warning: bearer tokens without TLS travel in clear text; serve with --tls_cert/--tls_key "
          "(docs/api.md)");
  }
  auto metrics = server::Metrics::Create(config.metrics_listen);
  if (!metrics.ok()) return Log("error: " + std::string(metrics.status().message())), 1;
  auto creds = Credentials(config, so.tokens);
  if (!creds.ok()) return Log("error: " + std::string(creds.status().message())), 1;

  server::MotionEditorService service(so, metrics->get());
  grpc::EnableDefaultHealthCheckService(true);
  if (config.reflection) grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(config.listen, *creds, &port);
  builder.RegisterService(&service);
  builder.SetMaxReceiveMessageSize(static_cast<int>(config.max_message_bytes));
  builder.SetMaxSendMessageSize(static_cast<int>(config.max_message_bytes));
  // Bounded resources (docs/reliability.md): gRPC's own buffers, calls per
  // connection, and keepalive pings that close half-open connections (a
  // reactor would otherwise wait mid-write forever).
  if (config.grpc_memory_bytes > 0) {
    grpc::ResourceQuota quota("motionedit-server");
    quota.Resize(static_cast<size_t>(config.grpc_memory_bytes));
    builder.SetResourceQuota(quota);
  }
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS, config.max_streams);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, static_cast<int>(config.keepalive_time_s * 1000));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, static_cast<int>(config.keepalive_timeout_s * 1000));
  // Clients may ping idle connections every 10 s or more (the motionedit
  // client pings every 30 s); faster pingers get GOAWAY "too_many_pings".
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 10000);
  std::unique_ptr<grpc::Server> grpc_server = builder.BuildAndStart();
  if (!grpc_server || port == 0) return Log("error: cannot listen on " + config.listen), 1;
  grpc::HealthCheckServiceInterface* health = grpc_server->GetHealthCheckService();
  const std::string kService = "motionedit.v1.MotionEditor";
  health->SetServingStatus(false);
  health->SetServingStatus(kService, false);
  const std::string host = config.listen.substr(0, config.listen.rfind(':'));
  Log(absl::StrFormat("listening on %s:%d (metrics on %s), loading the model", host, port,
                      config.metrics_listen.empty() ? "(off)"
                                                    : absl::StrFormat("%s:%d", config.metrics_listen.substr(
                                                                                   0, config.metrics_listen.rfind(':')),
                                                                      (*metrics)->port())));

  const auto t0 = std::chrono::steady_clock::now();
  engine::EngineOptions eo;
  eo.device = config.device;
  eo.limits = {config.max_frames, config.max_steps, config.max_instruction_bytes};  // the one place limits are set
  eo.threads = config.threads;
  eo.cpu_workers = config.cpu_workers;
  eo.chunk_rows = config.chunk_rows;
  eo.anchor_to_floor = config.anchor_to_floor;
  auto eng = engine::LoadEngine(config.model, eo);
  if (!eng.ok()) {
    Log("error: cannot load the model: " + std::string(eng.status().message()));
    grpc_server->Shutdown();
    return 1;
  }
  const v1::ModelInfo info = MakeInfo(**eng, config);
  server::SchedulerOptions sched_options{config.batching,         config.max_active,
                                         config.max_queue,        config.max_tokens,
                                         config.max_queue_delay_s, config.max_queue_per_caller,
                                         config.max_memory_bytes, config.step_timeout_s};
  auto sched = server::Scheduler::Create(*std::move(eng), sched_options, metrics->get());
  if (!sched.ok()) {
    Log("error: " + std::string(sched.status().message()));
    grpc_server->Shutdown();
    return 1;
  }
  (*metrics)->SetModelInfo({{"name", info.name()}, {"architecture", info.architecture()},
                            {"device", info.device()}, {"batching", info.batching()}});
  // An engine whose steps keep failing takes the replica out of rotation
  // (NOT_SERVING) until a step succeeds again; a drain keeps it out.
  auto draining = std::make_shared<std::atomic<bool>>(false);
  (*sched)->SetHealthCallback([health, kService, draining](bool healthy) {
    if (draining->load()) return;
    health->SetServingStatus(healthy);
    health->SetServingStatus(kService, healthy);
  });
  signals->Serving();  // before the first edit can arrive: a signal now drains
  service.SetScheduler(sched->get(), info);
  health->SetServingStatus(true);
  health->SetServingStatus(kService, true);
  Log(absl::StrFormat("ready: model %s (%s) from %s in %.1f s", info.name(), info.architecture(), config.model,
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));

  const int sig = signals->Wait();
  Log(absl::StrFormat("%s: draining (up to %.0f s for %d active and %d queued edits)", sig == SIGTERM ? "SIGTERM" : "SIGINT",
                      config.drain_timeout_s, (*sched)->active(), (*sched)->queued()));
  draining->store(true);
  (*sched)->StartDrain();  // first: once health says NOT_SERVING, no new edit is admitted
  health->SetServingStatus(false);
  health->SetServingStatus(kService, false);
  // GOAWAY at once: clients open no new call on this replica's connections
  // and reconnect elsewhere, while the calls in flight go on. gRPC cancels
  // what is still open at the drain deadline plus a grace for the final
  // statuses (a health Watch, say).
  const auto drain = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::duration<double>(config.drain_timeout_s));
  const auto deadline = server::Clock::now() + drain;
  std::thread goaway([&grpc_server, drain] {
    grpc_server->Shutdown(std::chrono::system_clock::now() + drain + std::chrono::seconds(5));  // 5 s of grace
  });
  if (!(*sched)->WaitIdle(deadline)) {
    Log(absl::StrFormat("drain deadline passed: cancelling %d active and %d queued edits", (*sched)->active(),
                        (*sched)->queued()));
  }
  (*sched)->Stop(absl::UnavailableError("the server is shutting down (drain deadline passed); retry on another replica"));
  goaway.join();  // the handlers have written their final statuses
  service.SetScheduler(nullptr, info);
  sched->reset();
  Log("stopped");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Block the shutdown signals before any thread starts, so that only sigwait sees them.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  // --help lists this tool's own flags (they live in several files).
  absl::FlagsUsageConfig usage;
  usage.contains_help_flags = [](absl::string_view file) { return absl::StrContains(file, "server/"); };
  usage.contains_helpshort_flags = usage.contains_help_flags;
  absl::SetFlagsUsageConfig(usage);
  absl::SetProgramUsageMessage("motionedit-server [--flags]: serves motion edits over gRPC (docs/api.md)");
  absl::ParseCommandLine(argc, argv);
  auto config = server::LoadServerConfig(argc, argv);
  if (!config.ok()) {
    std::fprintf(stderr, "motionedit-server: error: %s\n", std::string(config.status().message()).c_str());
    return 2;
  }
  server::SetLogLevel(*server::ParseLogLevel(config->log_level));  // checked by LoadServerConfig
  Log("starting: " + server::DescribeConfig(*config));
  return Run(*config);
}
