// The request scheduler: one engine thread owns the model and runs the
// batching policy (docs/api.md, "Scheduling"):
//   continuous  requests join the running batch between denoising steps and
//               leave when done or cancelled (iteration-level batching);
//   request     whole requests are batched: a batch starts when max_active
//               requests wait or the oldest has waited max_queue_delay, and
//               runs to completion before the next is formed (Triton-style
//               dynamic batching);
//   none        one request at a time.
// Admission is bounded by max_active slots and a token budget (source +
// target frames of the active slots); behind it a bounded queue, fair across
// callers (server/fair_queue.h), with an optional cap per caller. An engine
// that runs out of memory gives its batch back: the jobs wait first in line
// and the batch is re-formed at half the size (one edit alone that does not
// fit fails with its own message); the cap lifts once the engine is idle.
//
// The engine is reached through its torch-free interface
// (model/engine/edit_engine.h), so tests drive the scheduler with a fake.
// Jobs receive native events; the engine thread posts them after releasing
// the scheduler's lock and never calls into gRPC.
//
// Ownership: created by main, owns the engine and its thread; outlives the
// service's handlers (Stop first, then destroy). Thread-safety: Enqueue,
// StartDrain, Stop, the counters, limits() and description() may be called
// from any thread.
#ifndef MOTIONEDIT_SERVER_SCHEDULER_H_
#define MOTIONEDIT_SERVER_SCHEDULER_H_

#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "model/engine/edit_engine.h"
#include "server/batching.h"
#include "server/fair_queue.h"
#include "server/job.h"
#include "server/metrics.h"

namespace motionedit::server {

struct SchedulerOptions {
  Batching batching = Batching::kContinuous;
  int max_active = 16;
  int max_queue = 64;
  int64_t max_tokens = 0;               // 0 = no token budget
  double max_queue_delay_s = 0.01;      // request policy only
  int max_queue_per_caller = 0;         // 0 = a caller may take every queue place
  int64_t max_memory_bytes = 0;         // estimated bytes of the queued and active edits (0 = no bound)
  // A denoising step that runs longer than this turns health NOT_SERVING
  // (engine_hung) until it returns; 0 = no watchdog.
  double step_timeout_s = 0;
};

class Scheduler {
 public:
  static absl::StatusOr<std::unique_ptr<Scheduler>> Create(std::unique_ptr<engine::EditEngine> engine,
                                                           const SchedulerOptions& options, Metrics* metrics);
  ~Scheduler();

  // Accepts a validated request from `caller` (fair admission) that came in
  // a wire message of `wire_bytes`: RESOURCE_EXHAUSTED when the queue, the
  // caller's share of it or the memory bound is full, UNAVAILABLE while
  // draining. The job then receives its events.
  absl::StatusOr<std::shared_ptr<Job>> Enqueue(engine::EditRequest request, std::string caller = "",
                                               int64_t wire_bytes = 0);
  // What an accepted edit holds until it ends, estimated: its wire message
  // (pinned by gRPC until the stream ends), its source and target features,
  // the engine's per-slot tensors (on the CPU device), the previews a slow
  // reader may leave pending and its result, native and on the wire.
  static int64_t EstimateBytes(const engine::EditRequest& request, int64_t wire_bytes);
  // Stops admitting; queued and active jobs go on.
  void StartDrain();
  // True when nothing is queued or active.
  bool Idle() const;
  // Waits until Idle() or `deadline`; returns Idle().
  bool WaitIdle(Clock::time_point deadline) const;
  // The most slots the scheduler fills now: max_active (1 for the none
  // policy), lower after an out-of-memory until the engine is idle again.
  int batch_cap() const;
  // Fails every queued and active job with `status`, then stops the thread.
  void Stop(const absl::Status& status);

  int queued() const;
  int active() const;
  // Told when the engine turns unhealthy — this many denoising steps in a
  // row failed every slot they ran, or one step has run past step_timeout_s
  // (told on the watchdog's thread) — and when that is over (a step that
  // succeeds, the long step's end). Set before the first Enqueue.
  static constexpr int kUnhealthyAfterFailedSteps = 3;
  void SetHealthCallback(std::function<void(bool healthy)> callback);
  // The engine's, copied at creation.
  const engine::Limits& limits() const { return limits_; }
  const engine::ModelDescription& description() const { return description_; }
  const SchedulerOptions& options() const { return options_; }

 private:
  Scheduler(std::unique_ptr<engine::EditEngine> engine, const SchedulerOptions& options, Metrics* metrics);
  void Run();
  // Moves queued jobs into the engine as the policy allows (engine thread).
  // Events for jobs, posted once the lock is released.
  using Posts = std::vector<std::function<void()>>;
  void Admit(std::unique_lock<std::mutex>& lock, Posts& posts);
  void StepOnce(Posts& posts);
  void DropCancelled(Posts& posts);
  // Gives an out-of-memory batch (or admission) back to the queue at half
  // the size, or fails a job that does not fit alone (engine thread, mu_ held).
  void BackOffAfterOutOfMemory(std::vector<std::shared_ptr<Job>> jobs, const absl::Status& oom, bool in_step,
                               Posts& posts);
  int LimitLocked() const;
  int64_t HeldBytesLocked() const;
  void NotifyIfIdleLocked();
  // The engine's Add and Step, with any exception turned into an error.
  absl::StatusOr<int64_t> AddToEngine(const engine::EditRequest& request);
  // Counts a step that failed every slot (or a good one) toward health.
  void NoteStep(bool failed, Posts& posts);
  // Recomputes health (mu_ held): the callback to run outside the lock when
  // it changed, else an empty function.
  std::function<void()> HealthChangeLocked();
  // The watchdog thread: flags a step that runs past step_timeout_s.
  void Watch();
  bool CanAdmit(const Job& job) const;
  static int64_t Tokens(const engine::EditRequest& r);

  std::unique_ptr<engine::EditEngine> engine_;
  const engine::Limits limits_;
  const engine::ModelDescription description_;
  const SchedulerOptions options_;
  Metrics* metrics_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  mutable std::condition_variable idle_cv_;
  FairQueue queue_;
  bool draining_ = false, stopping_ = false;
  std::map<int64_t, std::shared_ptr<Job>> active_;  // engine slot -> job (engine thread; size under mu_)
  int64_t active_tokens_ = 0;
  bool batch_open_ = true;  // request policy: may the current batch still take jobs?
  int oom_cap_ = 0;         // > 0: the batch size an out-of-memory left (engine thread; under mu_)
  std::function<void(bool)> health_callback_;
  int failed_steps_ = 0;  // in a row (under mu_)
  bool healthy_ = true;   // under mu_
  std::condition_variable watch_cv_;               // a step began or ended, or Stop
  std::optional<Clock::time_point> step_started_;  // the running step's start (under mu_)
  bool hung_ = false;                              // it ran past step_timeout_s (under mu_)
  std::thread watchdog_;
  std::thread thread_;
};

}  // namespace motionedit::server

#endif  // MOTIONEDIT_SERVER_SCHEDULER_H_
