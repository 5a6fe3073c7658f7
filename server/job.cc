#include "server/job.h"

namespace motionedit::server {

Job::Job(engine::EditRequest request) : request_(std::move(request)), created_(Clock::now()) {}

void Job::PostQueued(int position) {
  {
    std::lock_guard<std::mutex> l(mu_);
    v1::Queued q;
    q.set_request_id(request_.id);
    q.set_position(position);
    queued_ = q;
  }
  Notify();
}

void Job::PostProgress(int step, int total_steps) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (done_) return;
    v1::Progress p;
    p.set_step(step);
    p.set_total_steps(total_steps);
    progress_ = p;  // replaces an unsent one: progress coalesces
  }
  Notify();
}

void Job::PostPreview(v1::Preview preview) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (done_) return;
    previews_.push_back(std::move(preview));
    while (previews_.size() > kMaxPendingPreviews) previews_.pop_front();
  }
  Notify();
}

void Job::Finish(v1::EditResult result) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (done_) return;
    done_ = true;
    result_ = std::move(result);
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
    std::lock_guard<std::mutex> l(mu_);
    notify_ = std::move(notify);
  }
  Notify();
}

void Job::Notify() {
  std::function<void()> n;
  {
    std::lock_guard<std::mutex> l(mu_);
    n = notify_;
  }
  if (n) n();
}

std::optional<v1::EditEvent> Job::TakeEvent(bool* final) {
  std::lock_guard<std::mutex> l(mu_);
  *final = false;
  v1::EditEvent ev;
  if (queued_) {
    *ev.mutable_queued() = *queued_;
    queued_.reset();
    return ev;
  }
  if (error_) return std::nullopt;  // an error ends the stream without further events
  if (!previews_.empty()) {
    *ev.mutable_preview() = std::move(previews_.front());
    previews_.pop_front();
    return ev;
  }
  if (progress_) {
    *ev.mutable_progress() = *progress_;
    progress_.reset();
    return ev;
  }
  if (result_ && !result_taken_) {
    *ev.mutable_result() = std::move(*result_);
    result_taken_ = true;
    *final = true;
    return ev;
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
