#include "server/job.h"

#include <tuple>
#include <utility>

namespace motionedit::server {

Job::Job(engine::EditRequest request, std::string caller, int64_t memory_bytes)
    : request_(std::move(request)), caller_(std::move(caller)), memory_bytes_(memory_bytes), created_(Clock::now()) {}

void Job::MarkAdmitted() {
  std::lock_guard<std::mutex> l(mu_);
  if (!admitted_) admitted_ = Clock::now();
}

double Job::QueueSecondsLocked() const {
  return std::chrono::duration<double>(admitted_.value_or(Clock::now()) - created_).count();
}

double Job::queue_seconds() const {
  std::lock_guard<std::mutex> l(mu_);
  return QueueSecondsLocked();
}

void Job::PostQueued(int position) {
  {
    std::lock_guard<std::mutex> l(mu_);
    queued_ = position;
  }
  Notify();
}

void Job::PostProgress(int step, int total_steps) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (done_) return;
    progress_ = {step, total_steps};  // replaces an unsent one: progress coalesces
  }
  Notify();
}

void Job::PostPreview(int step, motion::Features preview) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (done_) return;
    previews_.emplace_back(step, std::move(preview));
    while (previews_.size() > kMaxPendingPreviews) previews_.pop_front();
  }
  Notify();
}

void Job::Finish(engine::EditResult result, double total_seconds) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (done_) return;
    done_ = true;
    JobEvent ev;
    ev.kind = JobEvent::Kind::kResult;
    ev.result = std::move(result);
    ev.total_seconds = total_seconds;
    ev.queue_seconds = QueueSecondsLocked();
    result_ = std::move(ev);
  }
  Notify();
}

void Job::Fail(absl::Status status) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (done_) return;
    done_ = true;
    error_ = std::move(status);
  }
  Notify();
}

bool Job::finished() const {
  std::lock_guard<std::mutex> l(mu_);
  return done_;
}

void Job::SetNotify(std::function<void()> notify) {
  {
    std::lock_guard<std::mutex> l(notify_mu_);
    notify_ = std::move(notify);
  }
  Notify();
}

void Job::Notify() {
  std::lock_guard<std::mutex> l(notify_mu_);
  if (notify_) notify_();
}

std::optional<JobEvent> Job::TakeEvent(bool* final) {
  std::lock_guard<std::mutex> l(mu_);
  *final = false;
  JobEvent ev;
  if (queued_) {
    ev.kind = JobEvent::Kind::kQueued;
    ev.position = *queued_;
    queued_.reset();
    return ev;
  }
  if (error_) return std::nullopt;  // an error ends the stream without further events
  if (!previews_.empty()) {
    ev.kind = JobEvent::Kind::kPreview;
    ev.step = previews_.front().first;
    ev.preview = std::move(previews_.front().second);
    previews_.pop_front();
    return ev;
  }
  if (progress_) {
    ev.kind = JobEvent::Kind::kProgress;
    std::tie(ev.step, ev.total_steps) = *progress_;
    progress_.reset();
    return ev;
  }
  if (result_ && !result_taken_) {
    result_taken_ = true;
    *final = true;
    return std::move(*result_);
  }
  return std::nullopt;
}

std::optional<absl::Status> Job::TakeEnd() {
  std::lock_guard<std::mutex> l(mu_);
  if (error_) return *error_;
  if (result_taken_) return absl::OkStatus();
  return std::nullopt;
}

}  // namespace motionedit::server
