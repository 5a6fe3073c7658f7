#include "server/metrics.h"

#include <exception>

#include "absl/strings/str_format.h"

namespace motionedit::server {
namespace {

prometheus::Histogram::BucketBoundaries LatencyBuckets() {
  return {0.05, 0.1, 0.25, 0.5, 1, 2, 5, 10, 20, 30, 60, 120, 300};
}

}  // namespace

std::string StatusCodeName(absl::StatusCode code) {
  switch (code) {
    case absl::StatusCode::kOk: return "OK";
    case absl::StatusCode::kCancelled: return "CANCELLED";
    case absl::StatusCode::kUnknown: return "UNKNOWN";
    case absl::StatusCode::kInvalidArgument: return "INVALID_ARGUMENT";
    case absl::StatusCode::kDeadlineExceeded: return "DEADLINE_EXCEEDED";
    case absl::StatusCode::kNotFound: return "NOT_FOUND";
    case absl::StatusCode::kAlreadyExists: return "ALREADY_EXISTS";
    case absl::StatusCode::kPermissionDenied: return "PERMISSION_DENIED";
    case absl::StatusCode::kResourceExhausted: return "RESOURCE_EXHAUSTED";
    case absl::StatusCode::kFailedPrecondition: return "FAILED_PRECONDITION";
    case absl::StatusCode::kAborted: return "ABORTED";
    case absl::StatusCode::kOutOfRange: return "OUT_OF_RANGE";
    case absl::StatusCode::kUnimplemented: return "UNIMPLEMENTED";
    case absl::StatusCode::kInternal: return "INTERNAL";
    case absl::StatusCode::kUnavailable: return "UNAVAILABLE";
    case absl::StatusCode::kDataLoss: return "DATA_LOSS";
    case absl::StatusCode::kUnauthenticated: return "UNAUTHENTICATED";
    default: return "UNKNOWN";
  }
}

absl::StatusOr<std::unique_ptr<Metrics>> Metrics::Create(const std::string& listen) {
  std::unique_ptr<Metrics> m(new Metrics());
  m->registry_ = std::make_shared<prometheus::Registry>();
  auto& reg = *m->registry_;
  m->requests_ = &prometheus::BuildCounter()
                      .Name("motionedit_requests_total")
                      .Help("Finished Edit requests by final gRPC status")
                      .Register(reg);
  auto hist = [&](const std::string& name, const std::string& help, prometheus::Histogram::BucketBoundaries b) {
    return &prometheus::BuildHistogram().Name(name).Help(help).Register(reg).Add({}, std::move(b));
  };
  m->latency_ = hist("motionedit_request_latency_seconds", "End-to-end Edit latency (accepted to final event)",
                     LatencyBuckets());
  m->queue_seconds_ = hist("motionedit_queue_seconds", "Time from acceptance to joining the batch", LatencyBuckets());
  m->first_progress_ = hist("motionedit_time_to_first_progress_seconds",
                            "Time from acceptance to the first denoising step done", LatencyBuckets());
  m->batch_size_ = hist("motionedit_batch_size", "Edits (slots) denoised together per step",
                        {1, 2, 4, 8, 16, 32, 64, 128});
  m->step_seconds_ = hist("motionedit_step_seconds", "Wall time of one batched denoising step",
                          {0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5});
  m->source_distance_ = hist("motionedit_source_distance",
                             "How far finished edits' sources lie from the training data (worst joint group)",
                             {0.5, 1, 1.5, 2, 3, 4, 6, 8, 12, 20});
  m->queued_ = &prometheus::BuildGauge().Name("motionedit_queued_requests").Help("Edits waiting for a slot").Register(reg).Add({});
  m->active_ = &prometheus::BuildGauge().Name("motionedit_active_requests").Help("Edits being denoised").Register(reg).Add({});
  m->steps_ = &prometheus::BuildCounter()
                   .Name("motionedit_denoising_steps_total")
                   .Help("Batched denoising steps run")
                   .Register(reg)
                   .Add({});
  m->slot_steps_ = &prometheus::BuildCounter()
                        .Name("motionedit_slot_steps_total")
                        .Help("Denoising steps summed over the edits in each batch")
                        .Register(reg)
                        .Add({});
  m->model_info_ = &prometheus::BuildGauge()
                        .Name("motionedit_model_info")
                        .Help("The loaded model (labels); value 1")
                        .Register(reg);
  if (!listen.empty()) {
    try {
      m->exposer_ = std::make_unique<prometheus::Exposer>(listen);
    } catch (const std::exception& e) {
      return absl::UnavailableError(absl::StrFormat("cannot serve metrics on %s: %s", listen, e.what()));
    }
    m->exposer_->RegisterCollectable(m->registry_);
  }
  return m;
}

void Metrics::RequestDone(absl::StatusCode code, double seconds) {
  requests_->Add({{"status", StatusCodeName(code)}}).Increment();
  latency_->Observe(seconds);
}

void Metrics::Step(int slots, double seconds) {
  batch_size_->Observe(slots);
  step_seconds_->Observe(seconds);
  steps_->Increment();
  slot_steps_->Increment(slots);
}

void Metrics::SetModelInfo(const std::map<std::string, std::string>& labels) {
  model_info_->Add(labels).Set(1);
}

int Metrics::port() const {
  if (!exposer_) return 0;
  auto ports = exposer_->GetListeningPorts();
  return ports.empty() ? 0 : ports.front();
}

}  // namespace motionedit::server
