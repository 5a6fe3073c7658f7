// motionedit::Client: the thin C++ client of the motionedit gRPC service
// (docs/api.md). No LibTorch: it links the generated protos, gRPC and the
// plain motion library only.
//
//   auto client = motionedit::client::Client::Create({.target = "gpu-box:50051"});
//   v1::EditRequest r;  // see motion_proto.h to fill r.source from a file
//   auto result = (*client)->Edit(r, {.on_progress = [](const v1::Progress& p) { ... }});
//
// Every call retries with jittered exponential backoff (client/backoff.h) on
// UNAVAILABLE only (a server that is loading, draining or unreachable), never
// after an edit was accepted or on another error; Cancel ends a backoff wait
// at once. Calls without a deadline get the client's default ones, and
// keepalive pings close a half-open connection instead of hanging on it.
//
// Ownership: the caller owns the Client; PendingEdit handles own their call and
// must not outlive the Client. Thread-safety: a Client may be used from many
// threads at once (gRPC channels and stubs are thread-safe); callbacks run on
// the thread that runs the call (the caller's, or the PendingEdit's own).
#ifndef MOTIONEDIT_CLIENT_CLIENT_H_
#define MOTIONEDIT_CLIENT_CLIENT_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>

#include <grpcpp/grpcpp.h>

#include "absl/status/statusor.h"
#include "motionedit/v1/motionedit.grpc.pb.h"

namespace motionedit::client {

struct ClientOptions {
  std::string target = "127.0.0.1:50051";
  bool tls = false;
  std::string root_certs_pem;   // TLS: the CA bundle ("" = the system roots)
  std::string client_cert_pem;  // TLS: optional client certificate + key
  std::string client_key_pem;
  std::string token;            // sent as "authorization: Bearer <token>"
  // gRPC load-balancing policy: "" (gRPC's default, pick_first: one replica)
  // or "round_robin" (with a target such as dns:///motionedit-headless:50051,
  // calls spread over every resolved replica; docs/deploy.md).
  std::string load_balancing;
  int max_attempts = 4;         // total tries on UNAVAILABLE (every call)
  double initial_backoff_s = 0.2;
  double max_backoff_s = 5.0;
  double backoff_jitter = 0.2;  // each wait × a random factor in [1 - jitter, 1 + jitter]
  int max_message_bytes = 64 << 20;
  // Deadlines of calls that give none (CallOptions::timeout_s == 0): a whole
  // edit, all its attempts; GetModelInfo and Health.
  double edit_timeout_s = 600;
  double unary_timeout_s = 10;
  // Keepalive pings while calls are open: a connection whose ping goes
  // unanswered for keepalive_timeout_s is closed, and its calls fail
  // UNAVAILABLE instead of waiting forever (keepalive_time_s 0 = off).
  double keepalive_time_s = 30;
  double keepalive_timeout_s = 10;
  // Told before each wait between attempts, on the calling thread: the
  // attempt's status, its number (1-based) and the wait, seconds.
  std::function<void(const absl::Status& status, int attempt, double wait_s)> on_retry;
};

struct EditCallbacks {
  std::function<void(const v1::Queued&)> on_queued;
  std::function<void(const v1::Progress&)> on_progress;
  std::function<void(const v1::Preview&)> on_preview;
};

struct CallOptions {
  // > 0: a deadline for the whole call (all attempts); 0: the client's
  // default (edit_timeout_s, unary_timeout_s); < 0: none.
  double timeout_s = 0;
};

class Client {
 public:
  static absl::StatusOr<std::unique_ptr<Client>> Create(const ClientOptions& options);

  // A running asynchronous edit (EditAsync).
  class PendingEdit {
   public:
    ~PendingEdit();
    // Cancels the call; Wait then returns CANCELLED (unless it finished first).
    void Cancel();
    // Blocks until the edit ends.
    absl::StatusOr<v1::EditResult> Wait();

   private:
    friend class Client;
    PendingEdit() = default;
    std::mutex mu_;
    std::condition_variable cv_;              // Cancel wakes a backoff wait
    grpc::ClientContext* context_ = nullptr;  // the attempt in flight
    std::atomic<bool> cancelled_{false};
    std::future<absl::StatusOr<v1::EditResult>> result_;
  };

  // Streams the edit: callbacks for queued / progress / previews, the result
  // at the end, or the server's status (code and message).
  absl::StatusOr<v1::EditResult> Edit(const v1::EditRequest& request, const EditCallbacks& callbacks = {},
                                      const CallOptions& call = {});
  // The same on a thread of its own.
  std::unique_ptr<PendingEdit> EditAsync(v1::EditRequest request, EditCallbacks callbacks = {},
                                         CallOptions call = {});
  absl::StatusOr<v1::ModelInfo> GetModelInfo(const CallOptions& call = {});
  // grpc.health.v1 Check of `service` ("" = the whole server): OK when
  // SERVING, UNAVAILABLE naming the state otherwise, or the call's error.
  absl::Status Health(const std::string& service = "", const CallOptions& call = {});

  const ClientOptions& options() const { return options_; }

 private:
  Client(const ClientOptions& options, std::shared_ptr<grpc::Channel> channel);
  absl::StatusOr<v1::EditResult> EditImpl(const v1::EditRequest& request, const EditCallbacks& callbacks,
                                          const CallOptions& call, PendingEdit* pending);
  void Prepare(grpc::ClientContext* context, std::chrono::system_clock::time_point deadline) const;
  // Runs `attempt` on a fresh context until it succeeds or fails for good:
  // a status other than UNAVAILABLE, *may_retry set false, the attempts
  // spent, the next wait past `deadline`, or `pending` cancelled (which also
  // ends a wait at once). Returns the last attempt's status.
  grpc::Status Retrying(std::chrono::system_clock::time_point deadline, PendingEdit* pending,
                        const std::function<grpc::Status(grpc::ClientContext* context, bool* may_retry)>& attempt);

  ClientOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::MotionEditor::Stub> stub_;
};

// grpc::Status -> absl::Status (same code and message).
absl::Status FromGrpc(const grpc::Status& status);

}  // namespace motionedit::client

#endif  // MOTIONEDIT_CLIENT_CLIENT_H_
