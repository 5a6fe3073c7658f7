// The server's Prometheus metrics (prometheus-cpp), every name prefixed
// `motionedit_` (docs/api.md lists them), served at /metrics on their own
// port by prometheus-cpp's exposer.
//
// Ownership: one Metrics per server, created in main and outliving the
// scheduler and the service. Thread-safety: every method is thread-safe
// (prometheus-cpp metrics are).
#ifndef MOTIONEDIT_SERVER_METRICS_H_
#define MOTIONEDIT_SERVER_METRICS_H_

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "prometheus/counter.h"
#include "prometheus/exposer.h"
#include "prometheus/gauge.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"

namespace motionedit::server {

class Metrics {
 public:
  // listen: "host:port" for /metrics, or "" for no exposer (tests, embedding).
  static absl::StatusOr<std::unique_ptr<Metrics>> Create(const std::string& listen);

  // A finished request: its final status and end-to-end latency.
  void RequestDone(absl::StatusCode code, double seconds);
  void QueueTime(double seconds) { queue_seconds_->Observe(seconds); }
  void FirstProgress(double seconds) { first_progress_->Observe(seconds); }
  void Step(int slots, double seconds);
  // A finished edit's source distance (its worst joint group).
  void SourceDistance(double worst) { source_distance_->Observe(worst); }
  void SetQueued(int n) { queued_->Set(n); }
  void SetActive(int n) { active_->Set(n); }
  void SetModelInfo(const std::map<std::string, std::string>& labels);

  prometheus::Registry& registry() { return *registry_; }
  // The bound metrics port (0 without an exposer).
  int port() const;

 private:
  Metrics() = default;
  std::shared_ptr<prometheus::Registry> registry_;
  std::unique_ptr<prometheus::Exposer> exposer_;
  prometheus::Family<prometheus::Counter>* requests_ = nullptr;
  prometheus::Histogram* latency_ = nullptr;
  prometheus::Histogram* queue_seconds_ = nullptr;
  prometheus::Histogram* first_progress_ = nullptr;
  prometheus::Histogram* batch_size_ = nullptr;
  prometheus::Histogram* step_seconds_ = nullptr;
  prometheus::Histogram* source_distance_ = nullptr;
  prometheus::Gauge* queued_ = nullptr;
  prometheus::Gauge* active_ = nullptr;
  prometheus::Counter* steps_ = nullptr;
  prometheus::Counter* slot_steps_ = nullptr;
  prometheus::Family<prometheus::Gauge>* model_info_ = nullptr;
};

// The gRPC name of a status code ("OK", "INVALID_ARGUMENT", ...).
std::string StatusCodeName(absl::StatusCode code);

}  // namespace motionedit::server

#endif  // MOTIONEDIT_SERVER_METRICS_H_
