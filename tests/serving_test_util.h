// Helpers of the serving tests: torch-free requests, and a watcher that
// collects a job's events as its notify fires (waits on events, with a
// generous limit only against a hang).
#ifndef MOTIONEDIT_TESTS_SERVING_TEST_UTIL_H_
#define MOTIONEDIT_TESTS_SERVING_TEST_UTIL_H_

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "model/engine/edit_request.h"
#include "model/engine/limits.h"
#include "server/job.h"

namespace motionedit::testing {

// A still source: `frames` frames of zeros (valid features) at the model's rate.
inline motion::Features StillSource(int frames) {
  motion::Features f;
  f.num_frames = frames;
  f.fps = engine::kModelFps;
  f.data.assign(static_cast<size_t>(frames) * motion::kFeatureDims, 0.0f);
  return f;
}

inline engine::EditRequest FakeRequest(const std::string& id, int steps = 3, int frames = 20) {
  engine::EditRequest r;
  r.id = id;
  r.source = StillSource(frames);
  r.instruction = "raise your left arm";
  r.sampler = "ddpm";
  r.steps = steps;
  return r;
}

// Collects every event of a job and its end status.
class JobWatcher {
 public:
  explicit JobWatcher(std::shared_ptr<server::Job> job) : job_(std::move(job)) {
    job_->SetNotify([this] {
      std::lock_guard<std::mutex> l(mu_);
      ++notifies_;
      cv_.notify_all();
    });
  }
  ~JobWatcher() { job_->SetNotify(nullptr); }

  // Takes everything available; true once the stream has ended.
  bool Drain() {
    bool final = false;
    while (std::optional<server::JobEvent> ev = job_->TakeEvent(&final)) events_.push_back(std::move(*ev));
    if (!end_) end_ = job_->TakeEnd();
    return end_.has_value();
  }
  // Waits until the stream has ended (false after `limit`: a hang).
  bool WaitForEnd(std::chrono::seconds limit = std::chrono::seconds(20)) {
    std::unique_lock<std::mutex> l(mu_);
    const auto deadline = std::chrono::steady_clock::now() + limit;
    for (;;) {
      const int seen = notifies_;
      l.unlock();
      if (Drain()) return true;
      l.lock();
      if (!cv_.wait_until(l, deadline, [&] { return notifies_ != seen; })) return false;
    }
  }
  const std::vector<server::JobEvent>& events() const { return events_; }
  const std::optional<absl::Status>& end() const { return end_; }
  int Count(server::JobEvent::Kind kind) const {
    int n = 0;
    for (const auto& e : events_) n += e.kind == kind;
    return n;
  }

 private:
  std::shared_ptr<server::Job> job_;
  std::mutex mu_;
  std::condition_variable cv_;
  int notifies_ = 0;
  std::vector<server::JobEvent> events_;
  std::optional<absl::Status> end_;
};

}  // namespace motionedit::testing

#endif  // MOTIONEDIT_TESTS_SERVING_TEST_UTIL_H_
