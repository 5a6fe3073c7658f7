// The MotionEditor gRPC service on the callback API. Edit converts the
// request at the edge (FromProto, wire shape), validates it once
// (engine::ValidateRequest under the scheduler's limits), enqueues it with
// the scheduler and streams the job's events with one write in flight
// (progress coalesces in the job meanwhile), converting each to the wire on a
// gRPC thread; GetModelInfo answers from the loaded model. Both check
// the bearer token when tokens are configured; the health service, separate,
// stays open for probes.
//
// Ownership: owned by main; holds non-owning pointers to the scheduler
// (installed once the model is loaded; until then Edit is UNAVAILABLE) and
// the metrics, which outlive the gRPC server. Thread-safety: gRPC calls the
// handlers from its own threads; every member is safe for that.
#ifndef MOTIONEDIT_SERVER_SERVICE_H_
#define MOTIONEDIT_SERVER_SERVICE_H_

#include <atomic>
#include <set>
#include <string>

#include "absl/strings/string_view.h"
#include "motionedit/v1/motionedit.grpc.pb.h"
#include "server/convert.h"
#include "server/metrics.h"
#include "server/scheduler.h"

namespace motionedit::server {

struct ServiceOptions {
  std::string default_sampler = "ddpm";  // for requests that name none
  std::set<std::string> tokens;  // empty = no authentication
  v1::ModelInfo info;            // filled once the model is loaded
};

class MotionEditorService final : public v1::MotionEditor::CallbackService {
 public:
  MotionEditorService(ServiceOptions options, Metrics* metrics);

  // Installs the scheduler (model loaded) with its ModelInfo; nullptr again
  // before the scheduler is destroyed.
  void SetScheduler(Scheduler* scheduler, const v1::ModelInfo& info);

  grpc::ServerWriteReactor<v1::EditEvent>* Edit(grpc::CallbackServerContext* context,
                                                const v1::EditRequest* request) override;
  grpc::ServerUnaryReactor* GetModelInfo(grpc::CallbackServerContext* context, const v1::GetModelInfoRequest* request,
                                         v1::ModelInfo* response) override;

 private:
  // OK, or UNAUTHENTICATED naming what is missing. `caller` (if given) is
  // set to who sent it, for fair admission: "token-<i>" (the token's place
  // in the token file, never the token) or, without tokens, the peer's host.
  grpc::Status Authenticate(const grpc::CallbackServerContext& context, std::string* caller) const;

  ServiceOptions options_;
  Metrics* metrics_;
  std::atomic<Scheduler*> scheduler_{nullptr};
  std::mutex info_mu_;
  v1::ModelInfo info_;
};

// Whether `token` is one of `tokens`, compared in constant time (every
// token, every byte; no early exit on the first difference).
bool TokenAccepted(const std::set<std::string>& tokens, absl::string_view token);
// The index of `token` in `tokens` (in their order), or -1; constant time as above.
int MatchToken(const std::set<std::string>& tokens, absl::string_view token);
// Checks an "authorization" metadata value (nullptr: none sent) against
// `tokens`: OK with *index (if given) set to the token's place, or
// UNAUTHENTICATED naming what is missing or wrong.
grpc::Status CheckBearer(const std::set<std::string>& tokens, const absl::string_view* value, int* index);
// A gRPC peer without its port ("ipv4:10.0.0.7:5000" -> "ipv4:10.0.0.7"):
// connections from one host are one caller.
std::string PeerHost(absl::string_view peer);
bool ConstantTimeEqual(absl::string_view a, absl::string_view b);

// absl::Status -> grpc::Status (same code and message).
grpc::Status ToGrpc(const absl::Status& status);

}  // namespace motionedit::server

#endif  // MOTIONEDIT_SERVER_SERVICE_H_
