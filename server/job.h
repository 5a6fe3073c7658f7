// One accepted edit, shared by the gRPC handler that streams it and the
// engine thread that computes it. The engine thread posts native events
// (queued, progress, previews, the result or an error: no protobuf); the
// handler takes the next one whenever its previous write is done and converts
// it to the wire on its own (gRPC) thread. Progress coalesces: a slow reader
// sees only the latest step, so it never holds up the batch.
//
// Ownership: shared (std::shared_ptr) by the scheduler and the handler.
// Thread-safety: every method may be called from any thread. The notify
// callback runs on the posting thread, outside the job's lock, and must not
// block or call back into the job's poster (the reactor only schedules its
// pump there); SetNotify(nullptr) returns once no notify is running.
#ifndef MOTIONEDIT_SERVER_JOB_H_
#define MOTIONEDIT_SERVER_JOB_H_

#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "model/engine/edit_request.h"

namespace motionedit::server {

using Clock = std::chrono::steady_clock;

// What a job's stream carries, in native types.
struct JobEvent {
  enum class Kind { kQueued, kProgress, kPreview, kResult };
  Kind kind = Kind::kQueued;
  int position = 0;                // kQueued: requests ahead of it
  int step = 0, total_steps = 0;   // kProgress; kPreview: its step
  motion::Features preview;        // kPreview: the x0 estimate (raw features)
  engine::EditResult result;       // kResult
  double total_seconds = 0;        // kResult: from acceptance to the result
  double queue_seconds = 0;        // kResult: from acceptance to admission
};

class Job {
 public:
  // `caller`: who sent it, for fair admission (a token's name or a host);
  // `memory_bytes`: what it holds while accepted (Scheduler::EstimateBytes).
  explicit Job(engine::EditRequest request, std::string caller = "", int64_t memory_bytes = 0);

  const engine::EditRequest& request() const { return request_; }
  const std::string& caller() const { return caller_; }
  int64_t memory_bytes() const { return memory_bytes_; }
  Clock::time_point created() const { return created_; }
  // The engine took it (the scheduler calls this once at admission).
  void MarkAdmitted();
  // Seconds from acceptance to admission (to now while it is still queued).
  double queue_seconds() const;

  // --- Engine side. ---
  void PostQueued(int position);
  void PostProgress(int step, int total_steps);
  void PostPreview(int step, motion::Features preview);  // at most kMaxPendingPreviews kept (oldest dropped)
  // The final event; exactly one of Finish/Fail takes effect.
  void Finish(engine::EditResult result, double total_seconds);
  void Fail(absl::Status status);
  bool finished() const;

  // --- Handler side. ---
  // Called (from the posting thread) whenever something new can be taken.
  void SetNotify(std::function<void()> notify);
  // The next event to write, if any; *final is set when it is the result.
  std::optional<JobEvent> TakeEvent(bool* final);
  // The end status once everything is written (OK after the result).
  std::optional<absl::Status> TakeEnd();
  // The client went away or its deadline passed; the engine frees the slot.
  void Cancel() { cancelled_ = true; }
  bool cancelled() const { return cancelled_; }

  static constexpr int kMaxPendingPreviews = 2;

 private:
  void Notify();
  double QueueSecondsLocked() const;  // with mu_ held

  const engine::EditRequest request_;
  const std::string caller_;
  const int64_t memory_bytes_;
  const Clock::time_point created_;
  std::optional<Clock::time_point> admitted_;  // under mu_
  std::atomic<bool> cancelled_{false};
  mutable std::mutex mu_;
  std::mutex notify_mu_;  // held while notify_ runs and while it is replaced
  std::function<void()> notify_;
  std::optional<int> queued_;
  std::optional<std::pair<int, int>> progress_;
  std::deque<std::pair<int, motion::Features>> previews_;
  std::optional<JobEvent> result_;
  std::optional<absl::Status> error_;
  bool done_ = false;  // result or error posted
  bool result_taken_ = false;
};

}  // namespace motionedit::server

#endif  // MOTIONEDIT_SERVER_JOB_H_
