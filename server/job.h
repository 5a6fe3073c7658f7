// One accepted edit, shared by the gRPC handler that streams it and the
// engine thread that computes it. The engine thread posts what happens
// (queued, progress, previews, the result or an error); the handler takes the
// next event to write whenever its previous write is done. Progress coalesces:
// a slow reader sees only the latest step, so it never holds up the batch.
//
// Ownership: shared (std::shared_ptr) by the scheduler and the handler.
// Thread-safety: every method may be called from any thread.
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
#include "motionedit/v1/motionedit.pb.h"

namespace motionedit::server {

using Clock = std::chrono::steady_clock;

class Job {
 public:
  explicit Job(engine::EditRequest request);

  const engine::EditRequest& request() const { return request_; }
  Clock::time_point created() const { return created_; }

  // --- Engine side. ---
  void PostQueued(int position);
  void PostProgress(int step, int total_steps);
  void PostPreview(v1::Preview preview);  // at most kMaxPendingPreviews kept (oldest dropped)
  // The final event; exactly one of Finish/Fail takes effect.
  void Finish(v1::EditResult result);
  void Fail(absl::Status status);
  bool finished() const;

  // --- Handler side. ---
  // Called (from the posting thread) whenever something new can be taken.
  void SetNotify(std::function<void()> notify);
  // The next event to write, if any; *final is set when it is the result.
  std::optional<v1::EditEvent> TakeEvent(bool* final);
  // The end status once everything is written (OK after the result).
  std::optional<absl::Status> TakeEnd();
  // The client went away or its deadline passed; the engine frees the slot.
  void Cancel() { cancelled_ = true; }
  bool cancelled() const { return cancelled_; }

  static constexpr int kMaxPendingPreviews = 2;

 private:
  void Notify();

  const engine::EditRequest request_;
  const Clock::time_point created_;
  std::atomic<bool> cancelled_{false};
  mutable std::mutex mu_;
  std::function<void()> notify_;
  std::optional<v1::Queued> queued_;
  std::optional<v1::Progress> progress_;
  std::deque<v1::Preview> previews_;
  std::optional<v1::EditResult> result_;
  std::optional<absl::Status> error_;
  bool done_ = false;       // result or error posted
  bool result_taken_ = false;
};

}  // namespace motionedit::server

#endif  // MOTIONEDIT_SERVER_JOB_H_
