// A scripted EditEngine for the scheduler, job and reactor tests: no model,
// no torch. Each slot runs request.steps steps (3 when 0), an x0 preview
// every preview_every steps, and finishes with a result whose features are
// its source's. Requests whose instruction is "fail to add" are refused;
// "throw in add" / "throw in step" make Add / every Step with that slot throw
// (a LibTorch-like fault); "oom when batched" makes a step that runs it with
// any other slot, and "oom alone" every step that runs it, fail all its
// slots out of memory (engine::OutOfMemoryError, the slots leave), as the
// real engine reports a device out of memory. Step() blocks until the test allows it, and reports to the
// test which requests it runs, so a test drives the engine thread one step
// at a time and waits on events, never on time.
//
// Ownership: owned by the scheduler (as its engine); the test keeps a raw
// pointer while the scheduler lives. Thread-safety: the EditEngine methods
// run on the scheduler's engine thread; the control methods (WaitForStep,
// Release, FreeRun, added, cancelled) may be called from any thread.
#ifndef MOTIONEDIT_TESTS_FAKE_ENGINE_H_
#define MOTIONEDIT_TESTS_FAKE_ENGINE_H_

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/engine/edit_engine.h"
#include "model/engine/errors.h"

namespace motionedit::testing {

class FakeEngine final : public engine::EditEngine {
 public:
  explicit FakeEngine(engine::Limits limits = {}) : limits_(limits) {
    description_ = {"fake", "fusion", "{}", 2.5, 1.5};
  }

  // --- EditEngine (engine thread). ---
  absl::StatusOr<int64_t> Add(const engine::EditRequest& request) override {
    if (absl::Status s = engine::ValidateRequest(request, limits_); !s.ok()) return s;
    if (request.instruction == "fail to add") return absl::InternalError("the fake refuses this request");
    if (request.instruction == "throw in add") throw std::runtime_error("the fake's device is lost in Add");
    std::lock_guard<std::mutex> l(mu_);
    const int64_t id = next_id_++;
    slots_[id] = {request, 0};
    added_.push_back(request.id);
    return id;
  }

  std::vector<engine::SlotEvent> Step() override {
    std::unique_lock<std::mutex> l(mu_);
    std::set<std::string> batch;
    for (const auto& [id, s] : slots_) batch.insert(s.request.id);
    batches_.push_back(batch);
    cv_.notify_all();
    cv_.wait(l, [&] { return free_run_ || allowed_ > 0; });
    if (!free_run_) --allowed_;
    bool oom = false;
    for (const auto& [id, s] : slots_) {
      if (s.request.instruction == "throw in step") throw std::runtime_error("the fake's device is lost in Step");
      oom |= s.request.instruction == "oom alone" || (s.request.instruction == "oom when batched" && slots_.size() > 1);
    }
    std::vector<engine::SlotEvent> events;
    if (oom) {
      for (const auto& [id, s] : slots_) {
        engine::SlotEvent ev;
        ev.slot = id;
        ev.id = s.request.id;
        ev.error = engine::OutOfMemoryError("the fake's device is out of memory");
        events.push_back(std::move(ev));
      }
      slots_.clear();
      return events;
    }
    for (auto it = slots_.begin(); it != slots_.end();) {
      Slot& s = it->second;
      const int total = s.request.steps > 0 ? s.request.steps : 3;
      engine::SlotEvent ev;
      ev.slot = it->first;
      ev.id = s.request.id;
      ev.step = ++s.step;
      ev.total_steps = total;
      if (s.step == total) {
        engine::EditResult r;
        r.id = s.request.id;
        r.features = s.request.source;
        r.steps = total;
        r.source_distance.overall = 1.0;
        ev.result = std::move(r);
      } else if (s.request.preview_every > 0 && s.step % s.request.preview_every == 0) {
        ev.preview = s.request.source;
      }
      events.push_back(std::move(ev));
      if (s.step == total) it = slots_.erase(it);
      else ++it;
    }
    return events;
  }

  bool Cancel(int64_t slot) override {
    std::lock_guard<std::mutex> l(mu_);
    auto it = slots_.find(slot);
    if (it == slots_.end()) return false;
    cancelled_.push_back(it->second.request.id);
    slots_.erase(it);
    return true;
  }

  int active() const override {
    std::lock_guard<std::mutex> l(mu_);
    return static_cast<int>(slots_.size());
  }
  const engine::Limits& limits() const override { return limits_; }
  const engine::ModelDescription& description() const override { return description_; }

  // --- Control (test thread). ---
  // Waits until the engine thread has entered its `n`-th Step (1-based) and
  // returns the ids of the requests that step runs. Fails the wait (empty
  // optional) only if that never happens within `limit` (a hung scheduler).
  std::optional<std::set<std::string>> WaitForStep(size_t n, std::chrono::seconds limit = std::chrono::seconds(20)) {
    std::unique_lock<std::mutex> l(mu_);
    if (!cv_.wait_for(l, limit, [&] { return batches_.size() >= n; })) return std::nullopt;
    return batches_[n - 1];
  }
  // Lets `n` more steps run.
  void Release(int n = 1) {
    std::lock_guard<std::mutex> l(mu_);
    allowed_ += n;
    cv_.notify_all();
  }
  // Every step runs without waiting from now on.
  void FreeRun() {
    std::lock_guard<std::mutex> l(mu_);
    free_run_ = true;
    cv_.notify_all();
  }
  std::vector<std::set<std::string>> batches() const {
    std::lock_guard<std::mutex> l(mu_);
    return batches_;
  }
  std::vector<std::string> added() const {
    std::lock_guard<std::mutex> l(mu_);
    return added_;
  }
  std::vector<std::string> cancelled() const {
    std::lock_guard<std::mutex> l(mu_);
    return cancelled_;
  }

 private:
  struct Slot {
    engine::EditRequest request;
    int step = 0;
  };
  const engine::Limits limits_;
  engine::ModelDescription description_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::map<int64_t, Slot> slots_;
  int64_t next_id_ = 1;
  int allowed_ = 0;
  bool free_run_ = false;
  std::vector<std::set<std::string>> batches_;
  std::vector<std::string> added_, cancelled_;
};

}  // namespace motionedit::testing

#endif  // MOTIONEDIT_TESTS_FAKE_ENGINE_H_
