#include "client/client.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <thread>

#include "absl/strings/str_format.h"
#include "client/backoff.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace motionedit::client {
namespace {

using SysClock = std::chrono::system_clock;

SysClock::time_point DeadlineOf(const CallOptions& call, double default_s) {
  const double s = call.timeout_s != 0 ? call.timeout_s : default_s;
  return s > 0 ? SysClock::now() + std::chrono::microseconds(static_cast<int64_t>(s * 1e6)) : SysClock::time_point::max();
}

}  // namespace

absl::Status FromGrpc(const grpc::Status& status) {
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
}

absl::StatusOr<std::unique_ptr<Client>> Client::Create(const ClientOptions& options) {
  if (options.target.empty()) return absl::InvalidArgumentError("the server address is empty");
  if (options.max_attempts < 1) return absl::InvalidArgumentError("max_attempts must be >= 1");
  if (options.backoff_jitter < 0 || options.backoff_jitter > 1)
    return absl::InvalidArgumentError("backoff_jitter must be in [0, 1]");
  if (options.keepalive_time_s < 0 || options.keepalive_timeout_s <= 0)
    return absl::InvalidArgumentError("keepalive_time_s must be >= 0 and keepalive_timeout_s > 0");
  if (options.client_cert_pem.empty() != options.client_key_pem.empty())
    return absl::InvalidArgumentError("a client certificate needs its key (and the other way round)");
  std::shared_ptr<grpc::ChannelCredentials> creds;
  if (options.tls) {
    grpc::SslCredentialsOptions o;
    o.pem_root_certs = options.root_certs_pem;
    o.pem_cert_chain = options.client_cert_pem;
    o.pem_private_key = options.client_key_pem;
    creds = grpc::SslCredentials(o);
  } else {
    if (!options.client_cert_pem.empty()) return absl::InvalidArgumentError("a client certificate needs TLS");
    creds = grpc::InsecureChannelCredentials();
  }
  if (!options.load_balancing.empty() && options.load_balancing != "round_robin" &&
      options.load_balancing != "pick_first")
    return absl::InvalidArgumentError(absl::StrFormat(
        "load-balancing policy '%s' is not round_robin or pick_first", options.load_balancing));
  grpc::ChannelArguments args;
  if (!options.load_balancing.empty()) args.SetLoadBalancingPolicyName(options.load_balancing);
  args.SetMaxReceiveMessageSize(options.max_message_bytes);
  args.SetMaxSendMessageSize(options.max_message_bytes);
  // The channel's own reconnect backoff (gRPC's default grows to 120 s) must
  // not outlast ours: a retry after the server came back would otherwise fail
  // at once on a channel still waiting out its reconnect timer.
  const auto ms = [](double s) { return static_cast<int>(std::max(1.0, s * 1000)); };
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, ms(options.initial_backoff_s));
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, ms(options.initial_backoff_s));
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, ms(options.max_backoff_s));
  if (options.keepalive_time_s > 0) {  // pings only while calls are open (the server allows >= 10 s)
    args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, ms(std::max(10.0, options.keepalive_time_s)));
    args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, ms(options.keepalive_timeout_s));
    args.SetInt(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 0);
    args.SetInt(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);  // go on pinging through a long edit
  }
  auto channel = grpc::CreateCustomChannel(options.target, creds, args);
  return std::unique_ptr<Client>(new Client(options, std::move(channel)));
}

Client::Client(const ClientOptions& options, std::shared_ptr<grpc::Channel> channel)
    : options_(options), channel_(std::move(channel)), stub_(v1::MotionEditor::NewStub(channel_)) {}

void Client::Prepare(grpc::ClientContext* context, SysClock::time_point deadline) const {
  if (deadline != SysClock::time_point::max()) context->set_deadline(deadline);
  if (!options_.token.empty()) context->AddMetadata("authorization", "Bearer " + options_.token);
}

grpc::Status Client::Retrying(SysClock::time_point deadline, PendingEdit* pending,
                              const std::function<grpc::Status(grpc::ClientContext*, bool*)>& attempt) {
  Backoff backoff(options_.initial_backoff_s, options_.max_backoff_s, options_.backoff_jitter);
  const grpc::Status cancelled(grpc::StatusCode::CANCELLED, "the edit was cancelled");
  for (int n = 1;; ++n) {
    grpc::ClientContext context;
    Prepare(&context, deadline);
    if (pending) {
      std::lock_guard<std::mutex> l(pending->mu_);
      if (pending->cancelled_) return cancelled;
      pending->context_ = &context;
    }
    bool may_retry = true;
    const grpc::Status status = attempt(&context, &may_retry);
    if (pending) {
      std::lock_guard<std::mutex> l(pending->mu_);
      pending->context_ = nullptr;
    }
    if (status.ok() || status.error_code() != grpc::StatusCode::UNAVAILABLE || !may_retry ||
        n >= options_.max_attempts)
      return status;
    const double wait_s = backoff.Next();
    const auto wake = SysClock::now() + std::chrono::microseconds(static_cast<int64_t>(wait_s * 1e6));
    if (wake >= deadline) return status;
    if (options_.on_retry) options_.on_retry(FromGrpc(status), n, wait_s);
    if (pending) {
      std::unique_lock<std::mutex> l(pending->mu_);
      if (pending->cv_.wait_until(l, wake, [&] { return pending->cancelled_.load(); })) return cancelled;
    } else {
      std::this_thread::sleep_until(wake);
    }
  }
}

absl::StatusOr<v1::EditResult> Client::EditImpl(const v1::EditRequest& request, const EditCallbacks& callbacks,
                                                const CallOptions& call, PendingEdit* pending) {
  std::optional<v1::EditResult> result;
  const grpc::Status status = Retrying(
      DeadlineOf(call, options_.edit_timeout_s), pending, [&](grpc::ClientContext* context, bool* may_retry) {
        std::unique_ptr<grpc::ClientReader<v1::EditEvent>> reader = stub_->Edit(context, request);
        v1::EditEvent ev;
        while (reader->Read(&ev)) {
          *may_retry = false;  // the server took the edit: a retry would run it twice
          switch (ev.event_case()) {
            case v1::EditEvent::kQueued:
              if (callbacks.on_queued) callbacks.on_queued(ev.queued());
              break;
            case v1::EditEvent::kProgress:
              if (callbacks.on_progress) callbacks.on_progress(ev.progress());
              break;
            case v1::EditEvent::kPreview:
              if (callbacks.on_preview) callbacks.on_preview(ev.preview());
              break;
            case v1::EditEvent::kResult:
              result = ev.result();
              break;
            default:
              break;
          }
        }
        return reader->Finish();
      });
  if (!status.ok()) return FromGrpc(status);
  if (!result) return absl::InternalError("the server ended the stream without a result");
  return *std::move(result);
}

absl::StatusOr<v1::EditResult> Client::Edit(const v1::EditRequest& request, const EditCallbacks& callbacks,
                                            const CallOptions& call) {
  return EditImpl(request, callbacks, call, nullptr);
}

std::unique_ptr<Client::PendingEdit> Client::EditAsync(v1::EditRequest request, EditCallbacks callbacks,
                                                       CallOptions call) {
  std::unique_ptr<PendingEdit> p(new PendingEdit());
  PendingEdit* raw = p.get();
  p->result_ = std::async(std::launch::async, [this, raw, request = std::move(request),
                                               callbacks = std::move(callbacks), call] {
    return EditImpl(request, callbacks, call, raw);
  });
  return p;
}

Client::PendingEdit::~PendingEdit() {
  if (result_.valid()) {
    Cancel();
    result_.wait();
  }
}

void Client::PendingEdit::Cancel() {
  std::lock_guard<std::mutex> l(mu_);
  cancelled_ = true;
  if (context_) context_->TryCancel();
  cv_.notify_all();  // a backoff wait ends now
}

absl::StatusOr<v1::EditResult> Client::PendingEdit::Wait() {
  if (!result_.valid()) return absl::FailedPreconditionError("Wait was already called");
  return result_.get();
}

absl::StatusOr<v1::ModelInfo> Client::GetModelInfo(const CallOptions& call) {
  v1::ModelInfo info;
  const grpc::Status s =
      Retrying(DeadlineOf(call, options_.unary_timeout_s), nullptr,
               [&](grpc::ClientContext* context, bool*) { return stub_->GetModelInfo(context, {}, &info); });
  if (!s.ok()) return FromGrpc(s);
  return info;
}

absl::Status Client::Health(const std::string& service, const CallOptions& call) {
  auto stub = grpc::health::v1::Health::NewStub(channel_);
  grpc::health::v1::HealthCheckRequest req;
  req.set_service(service);
  grpc::health::v1::HealthCheckResponse resp;
  // Retried only when the server cannot be reached: NOT_SERVING is an answer.
  const grpc::Status s = Retrying(DeadlineOf(call, options_.unary_timeout_s), nullptr,
                                  [&](grpc::ClientContext* context, bool*) { return stub->Check(context, req, &resp); });
  if (!s.ok()) return FromGrpc(s);
  if (resp.status() != grpc::health::v1::HealthCheckResponse::SERVING)
    return absl::UnavailableError(absl::StrFormat(
        "%s is %s", service.empty() ? "the server" : service,
        grpc::health::v1::HealthCheckResponse::ServingStatus_Name(resp.status())));
  return absl::OkStatus();
}

}  // namespace motionedit::client
