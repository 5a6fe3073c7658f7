#include "server/service.h"

#include <memory>
#include <mutex>

#include "absl/strings/match.h"
#include "absl/strings/str_format.h"

namespace motionedit::server {
namespace {

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Streams one job: a write at a time, the next event taken when the previous
// write is done, the status once the final event is out. Deletes itself in
// OnDone (the callback API's contract). The job reaches it through a Hook
// that OnDone clears under the hook's (recursive) mutex, so a notification
// from the engine thread never runs on a deleted reactor; Pump touches no
// member after Finish, in case OnDone runs inline.
class EditReactor final : public grpc::ServerWriteReactor<v1::EditEvent> {
 public:
  struct Hook {
    std::recursive_mutex mu;
    EditReactor* reactor = nullptr;
  };

  EditReactor(std::shared_ptr<Job> job, Metrics* metrics)
      : job_(std::move(job)), metrics_(metrics), hook_(std::make_shared<Hook>()) {
    hook_->reactor = this;
  }

  // Called once, before the reactor is returned to gRPC.
  void Start() {
    job_->SetNotify([hook = hook_] { Notify(hook); });
  }

  void OnWriteDone(bool ok) override {
    {
      std::lock_guard<std::mutex> l(mu_);
      writing_ = false;
      if (!ok) broken_ = true;  // the client is gone; OnCancel follows
    }
    Notify(hook_);
  }

  void OnCancel() override {
    job_->Cancel();  // the engine frees the slot at its next step
    {
      std::lock_guard<std::mutex> l(mu_);
      broken_ = true;
    }
    Notify(hook_);
  }

  void OnDone() override {
    job_->SetNotify(nullptr);
    {
      std::lock_guard<std::recursive_mutex> l(hook_->mu);
      hook_->reactor = nullptr;
    }
    delete this;
  }

 private:
  // Pumps the reactor behind `hook` unless OnDone has cleared it. Takes the
  // hook by value so it outlives a reactor deleted during the pump.
  static void Notify(std::shared_ptr<Hook> hook) {
    std::lock_guard<std::recursive_mutex> l(hook->mu);
    if (hook->reactor) hook->reactor->Pump();
  }

  // Writes the next event or finishes; call with the hook's mutex held.
  void Pump() {
    std::unique_lock<std::mutex> l(mu_);
    if (writing_ || finished_) return;
    grpc::Status end_status;
    absl::StatusCode end_code;
    if (broken_) {
      end_status = grpc::Status(grpc::StatusCode::CANCELLED, "cancelled by the client or its deadline");
      end_code = absl::StatusCode::kCancelled;
    } else {
      bool final = false;
      if (std::optional<v1::EditEvent> ev = job_->TakeEvent(&final)) {
        event_ = std::move(*ev);
        writing_ = true;
        l.unlock();
        StartWrite(&event_);
        return;
      }
      std::optional<absl::Status> end = job_->TakeEnd();
      if (!end) return;  // nothing new yet
      end_status = ToGrpc(*end);
      end_code = end->code();
    }
    finished_ = true;
    l.unlock();
    if (metrics_) metrics_->RequestDone(end_code, Since(job_->created()));
    Finish(end_status);  // may run OnDone (and delete this): nothing after it
  }

  std::shared_ptr<Job> job_;
  Metrics* metrics_;
  std::shared_ptr<Hook> hook_;
  std::mutex mu_;
  v1::EditEvent event_;
  bool writing_ = false, finished_ = false, broken_ = false;
};

// Fails an Edit before it is accepted.
class RejectReactor final : public grpc::ServerWriteReactor<v1::EditEvent> {
 public:
  explicit RejectReactor(const grpc::Status& status) { Finish(status); }
  void OnDone() override { delete this; }
};

}  // namespace

grpc::Status ToGrpc(const absl::Status& status) {
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), std::string(status.message()));
}

MotionEditorService::MotionEditorService(ServiceOptions options, Metrics* metrics)
    : options_(std::move(options)), metrics_(metrics), info_(options_.info) {}

void MotionEditorService::SetScheduler(Scheduler* scheduler, const v1::ModelInfo& info) {
  {
    std::lock_guard<std::mutex> l(info_mu_);
    info_ = info;
  }
  scheduler_.store(scheduler);
}

grpc::Status MotionEditorService::Authenticate(const grpc::CallbackServerContext& context) const {
  if (options_.tokens.empty()) return grpc::Status::OK;
  const auto& md = context.client_metadata();
  auto it = md.find("authorization");
  if (it == md.end())
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "missing 'authorization: Bearer <token>' metadata");
  const std::string value(it->second.data(), it->second.size());
  constexpr absl::string_view kBearer = "Bearer ";
  if (!absl::StartsWithIgnoreCase(value, kBearer))
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "the authorization metadata is not 'Bearer <token>'");
  if (!options_.tokens.count(value.substr(kBearer.size())))
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "the bearer token is not valid");
  return grpc::Status::OK;
}

grpc::ServerWriteReactor<v1::EditEvent>* MotionEditorService::Edit(grpc::CallbackServerContext* context,
                                                                   const v1::EditRequest* request) {
  const auto start = Clock::now();
  auto reject = [&](const grpc::Status& status) {
    if (metrics_) metrics_->RequestDone(static_cast<absl::StatusCode>(status.error_code()), Since(start));
    return new RejectReactor(status);
  };
  if (grpc::Status auth = Authenticate(*context); !auth.ok()) return reject(auth);
  Scheduler* scheduler = scheduler_.load();
  if (!scheduler) return reject(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the model is not loaded yet"));
  absl::StatusOr<engine::EditRequest> native = FromProto(*request, options_.limits);
  if (native.ok()) {
    absl::Status valid = scheduler->engine().Validate(*native);
    if (!valid.ok()) native = valid;
  }
  if (!native.ok()) return reject(ToGrpc(native.status()));
  absl::StatusOr<std::shared_ptr<Job>> job = scheduler->Enqueue(*std::move(native));
  if (!job.ok()) return reject(ToGrpc(job.status()));
  auto* reactor = new EditReactor(*job, metrics_);
  reactor->Start();
  return reactor;
}

grpc::ServerUnaryReactor* MotionEditorService::GetModelInfo(grpc::CallbackServerContext* context,
                                                            const v1::GetModelInfoRequest* request,
                                                            v1::ModelInfo* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  if (grpc::Status auth = Authenticate(*context); !auth.ok()) {
    reactor->Finish(auth);
    return reactor;
  }
  if (!scheduler_.load()) {
    reactor->Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the model is not loaded yet"));
    return reactor;
  }
  {
    std::lock_guard<std::mutex> l(info_mu_);
    *response = info_;
  }
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

}  // namespace motionedit::server
