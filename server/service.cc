#include "server/service.h"

#include <algorithm>
#include <memory>
#include <mutex>
#include <vector>

#include <grpcpp/alarm.h>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/log.h"

namespace motionedit::server {
namespace {

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The request log: one JSON line per finished (or refused) Edit.
void LogRequest(const std::string& id, const std::string& peer, const grpc::Status& status, double total_s,
                nlohmann::json fields = nlohmann::json::object()) {
  fields["event"] = "edit";
  fields["request_id"] = id;
  fields["peer"] = peer;
  fields["status"] = absl::StatusCodeToString(static_cast<absl::StatusCode>(status.error_code()));
  if (!status.ok()) fields["message"] = status.error_message();
  fields["total_seconds"] = total_s;
  LogJson(std::move(fields));
}

// Streams one job: a write at a time, the next event taken (and converted to
// the wire, on a gRPC thread) when the previous write is done, the status
// once the final event is out. The job's notify comes from the engine thread:
// it only arms an alarm (grpc::Alarm with a callback), whose callback pumps
// on one of gRPC's threads, so no gRPC call and no conversion runs on the
// engine thread. Deletes itself when gRPC is done with it (OnDone) and no
// alarm callback is still to run; Pump touches no member after Finish, in
// case OnDone runs inline.
class EditReactor final : public grpc::ServerWriteReactor<v1::EditEvent> {
 public:
  EditReactor(std::shared_ptr<Job> job, Metrics* metrics, std::string peer)
      : job_(std::move(job)), metrics_(metrics), peer_(std::move(peer)) {}

  // Called once, before the reactor is returned to gRPC.
  void Start() {
    job_->SetNotify([this] { Wake(); });
  }

  void OnWriteDone(bool ok) override {
    {
      std::lock_guard<std::mutex> l(mu_);
      writing_ = false;
      if (!ok) broken_ = true;  // the client is gone; OnCancel follows
    }
    Pump();
  }

  void OnCancel() override {
    job_->Cancel();  // the engine frees the slot at its next step
    {
      std::lock_guard<std::mutex> l(mu_);
      broken_ = true;
    }
    Pump();
  }

  void OnDone() override {
    job_->SetNotify(nullptr);  // returns once no Wake is running; none follows
    bool last;
    {
      std::lock_guard<std::mutex> l(mu_);
      done_ = true;
      last = !alarm_armed_;
    }
    if (last) delete this;
  }

 private:
  // From the job's notify (any thread, often the engine's): arms the alarm,
  // or asks the armed one's callback to pump once more.
  void Wake() {
    std::lock_guard<std::mutex> l(mu_);
    if (done_) return;
    wake_again_ = true;
    if (alarm_armed_) return;
    alarm_armed_ = true;
    alarms_.push_back(std::make_unique<grpc::Alarm>());
    alarms_.back()->Set(gpr_now(GPR_CLOCK_MONOTONIC), [this](bool) { OnAlarm(); });
  }

  // On a gRPC thread: pumps while wakes keep coming, then disarms; deletes
  // the reactor if gRPC was done with it meanwhile (OnDone left that to us).
  void OnAlarm() {
    for (;;) {
      bool pump, last = false;
      {
        std::lock_guard<std::mutex> l(mu_);
        pump = wake_again_ && !done_;
        wake_again_ = false;
        if (!pump) {
          alarm_armed_ = false;
          last = done_;
        }
      }
      if (!pump) {
        if (last) delete this;
        return;
      }
      Pump();
    }
  }

  // Writes the next event or finishes.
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
      if (std::optional<JobEvent> ev = job_->TakeEvent(&final)) {
        event_ = ToProto(*ev, job_->request());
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
    const double total = Since(job_->created());
    if (metrics_) metrics_->RequestDone(end_code, total);
    const engine::EditRequest& r = job_->request();
    LogRequest(r.id, peer_, end_status, total,
               {{"source_frames", r.source.num_frames},
                {"target_frames", r.target_frames > 0 ? r.target_frames : r.source.num_frames},
                {"sampler", r.sampler},
                {"steps", r.steps},
                {"queue_seconds", job_->queue_seconds()}});
    Finish(end_status);  // may run OnDone (and delete this): nothing after it
  }

  std::shared_ptr<Job> job_;
  Metrics* metrics_;
  const std::string peer_;
  std::mutex mu_;
  v1::EditEvent event_;
  bool writing_ = false, finished_ = false, broken_ = false;
  bool done_ = false;         // OnDone ran
  bool alarm_armed_ = false;  // an alarm callback is still to run (or running)
  bool wake_again_ = false;   // a Wake since the callback last looked
  // Every alarm armed so far (a fired grpc::Alarm is destroyed only with the
  // reactor, never from its own callback).
  std::vector<std::unique_ptr<grpc::Alarm>> alarms_;
};

// Fails an Edit before it is accepted.
class RejectReactor final : public grpc::ServerWriteReactor<v1::EditEvent> {
 public:
  explicit RejectReactor(const grpc::Status& status) { Finish(status); }
  void OnDone() override { delete this; }
};

}  // namespace

bool ConstantTimeEqual(absl::string_view a, absl::string_view b) {
  // Every byte of the longer string is looked at whatever matches: the time
  // depends on the lengths only, not on where the strings first differ.
  const size_t n = std::max(a.size(), b.size());
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= x ^ y;
  }
  return diff == 0;
}

int MatchToken(const std::set<std::string>& tokens, absl::string_view token) {
  int match = -1, i = 0;
  for (const std::string& t : tokens) {  // every token, no early exit
    const bool equal = ConstantTimeEqual(t, token);
    match = equal ? i : match;
    ++i;
  }
  return match;
}

bool TokenAccepted(const std::set<std::string>& tokens, absl::string_view token) {
  return MatchToken(tokens, token) >= 0;
}

std::string PeerHost(absl::string_view peer) {
  // "ipv4:127.0.0.1:5000", "ipv6:[::1]:5000", "unix:/path": drop the port.
  const size_t colon = peer.rfind(':');
  if (colon == absl::string_view::npos || colon == peer.find(':') || absl::StartsWith(peer, "unix:"))
    return std::string(peer);
  const absl::string_view port = peer.substr(colon + 1);
  const bool digits = !port.empty() && std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; });
  return std::string(digits ? peer.substr(0, colon) : peer);
}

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

grpc::Status CheckBearer(const std::set<std::string>& tokens, const absl::string_view* value, int* index) {
  if (!value)
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "missing 'authorization: Bearer <token>' metadata");
  constexpr absl::string_view kBearer = "Bearer ";
  if (!absl::StartsWithIgnoreCase(*value, kBearer))
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "the authorization metadata is not 'Bearer <token>'");
  const int token = MatchToken(tokens, value->substr(kBearer.size()));
  if (token < 0) return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "the bearer token is not valid");
  if (index) *index = token;
  return grpc::Status::OK;
}

grpc::Status MotionEditorService::Authenticate(const grpc::CallbackServerContext& context,
                                               std::string* caller) const {
  if (caller) *caller = PeerHost(context.peer());
  if (options_.tokens.empty()) return grpc::Status::OK;
  const auto& md = context.client_metadata();
  auto it = md.find("authorization");
  const absl::string_view value = it == md.end() ? absl::string_view() : absl::string_view(it->second.data(), it->second.size());
  int token = -1;
  if (grpc::Status s = CheckBearer(options_.tokens, it == md.end() ? nullptr : &value, &token); !s.ok()) return s;
  if (caller) *caller = absl::StrCat("token-", token);  // its place in the token file, never the token
  return grpc::Status::OK;
}

grpc::ServerWriteReactor<v1::EditEvent>* MotionEditorService::Edit(grpc::CallbackServerContext* context,
                                                                   const v1::EditRequest* request) {
  const auto start = Clock::now();
  const std::string peer = context->peer();
  auto reject = [&](const grpc::Status& status) {
    if (metrics_) metrics_->RequestDone(static_cast<absl::StatusCode>(status.error_code()), Since(start));
    LogRequest(request->request_id(), peer, status, Since(start));
    return new RejectReactor(status);
  };
  std::string caller;
  if (grpc::Status auth = Authenticate(*context, &caller); !auth.ok()) return reject(auth);
  Scheduler* scheduler = scheduler_.load();
  if (!scheduler) return reject(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the model is not loaded yet"));
  absl::StatusOr<engine::EditRequest> native = FromProto(*request, scheduler->limits(), options_.default_sampler);
  if (native.ok()) {
    absl::Status valid = engine::ValidateRequest(*native, scheduler->limits());  // the one validator
    if (!valid.ok()) native = valid;
  }
  if (!native.ok()) return reject(ToGrpc(native.status()));
  absl::StatusOr<std::shared_ptr<Job>> job =
      scheduler->Enqueue(*std::move(native), std::move(caller), static_cast<int64_t>(request->ByteSizeLong()));
  if (!job.ok()) return reject(ToGrpc(job.status()));
  auto* reactor = new EditReactor(*job, metrics_, peer);
  reactor->Start();
  return reactor;
}

grpc::ServerUnaryReactor* MotionEditorService::GetModelInfo(grpc::CallbackServerContext* context,
                                                            const v1::GetModelInfoRequest* request,
                                                            v1::ModelInfo* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  if (grpc::Status auth = Authenticate(*context, nullptr); !auth.ok()) {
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
