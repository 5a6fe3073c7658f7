#include "server/scheduler.h"

#include <algorithm>

#include "absl/strings/str_format.h"
#include "model/engine/errors.h"
#include "model/motion/features.h"
#include "model/motion/skeleton.h"
#include "server/log.h"

namespace motionedit::server {
namespace {

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

absl::StatusOr<std::unique_ptr<Scheduler>> Scheduler::Create(std::unique_ptr<engine::EditEngine> engine,
                                                             const SchedulerOptions& options, Metrics* metrics) {
  if (!engine) return absl::InvalidArgumentError("scheduler needs an engine");
  if (options.max_active < 1) return absl::InvalidArgumentError("--max_active must be >= 1");
  if (options.max_queue < 0) return absl::InvalidArgumentError("--max_queue must be >= 0");
  if (options.max_tokens < 0) return absl::InvalidArgumentError("--max_tokens must be >= 0");
  if (options.max_queue_delay_s < 0) return absl::InvalidArgumentError("--max_queue_delay must be >= 0");
  return std::unique_ptr<Scheduler>(new Scheduler(std::move(engine), options, metrics));
}

Scheduler::Scheduler(std::unique_ptr<engine::EditEngine> engine, const SchedulerOptions& options, Metrics* metrics)
    : engine_(std::move(engine)),
      limits_(engine_->limits()),
      description_(engine_->description()),
      options_(options),
      metrics_(metrics) {
  thread_ = std::thread([this] { Run(); });
  if (options_.step_timeout_s > 0) watchdog_ = std::thread([this] { Watch(); });
}

Scheduler::~Scheduler() { Stop(absl::UnavailableError("the server is shutting down")); }

int64_t Scheduler::Tokens(const engine::EditRequest& r) {
  return r.source.num_frames + (r.target_frames > 0 ? r.target_frames : r.source.num_frames);
}

int64_t Scheduler::EstimateBytes(const engine::EditRequest& r, int64_t wire_bytes) {
  const int64_t source = r.source.num_frames, target = r.target_frames > 0 ? r.target_frames : source;
  const int64_t frame = motion::kFeatureDims * int64_t{sizeof(float)};
  const int64_t joints = motion::kNumJoints * 3 * int64_t{sizeof(float)};
  const int64_t slot = 4 * target * frame;  // x, the anchor, the lock mask, the guided output
  const int64_t previews = Job::kMaxPendingPreviews * target * frame;
  const int64_t result = 2 * target * (frame + joints);  // native and its wire message
  return wire_bytes + source * frame + slot + previews + result;
}

absl::StatusOr<std::shared_ptr<Job>> Scheduler::Enqueue(engine::EditRequest request, std::string caller,
                                                        int64_t wire_bytes) {
  if (options_.max_tokens > 0 && Tokens(request) > options_.max_tokens)
    return absl::InvalidArgumentError(absl::StrFormat(
        "the edit needs %d frames (source + target), more than the server's token budget %d", Tokens(request),
        options_.max_tokens));
  const int64_t bytes = EstimateBytes(request, wire_bytes);
  if (options_.max_memory_bytes > 0 && bytes > options_.max_memory_bytes)
    return absl::InvalidArgumentError(absl::StrFormat(
        "the edit needs about %d MiB while it runs, more than the server's memory bound (--max_memory, %d MiB)",
        bytes >> 20, options_.max_memory_bytes >> 20));
  auto job = std::make_shared<Job>(std::move(request), std::move(caller), bytes);
  int position = 0;
  absl::Status refused;
  std::vector<std::shared_ptr<Job>> gave_up;
  {
    std::lock_guard<std::mutex> l(mu_);
    if (draining_ || stopping_) return absl::UnavailableError("the server is draining; retry on another replica");
    // Requests that gave up while queued (cancel, deadline) hold no place.
    gave_up = queue_.RemoveIf([](const Job& j) { return j.cancelled(); });
    const int64_t held = options_.max_memory_bytes > 0 ? HeldBytesLocked() : 0;
    if (queue_.size() >= options_.max_queue &&
        !(queue_.empty() && static_cast<int>(active_.size()) < LimitLocked())) {
      refused = absl::ResourceExhaustedError(absl::StrFormat(
          "the queue is full (%d waiting, %d active); retry later", queue_.size(), active_.size()));
    } else if (options_.max_memory_bytes > 0 && held + bytes > options_.max_memory_bytes) {
      refused = absl::ResourceExhaustedError(absl::StrFormat(
          "the server's memory bound is taken (%d of %d MiB by %d waiting and %d active edits, --max_memory); "
          "retry later",
          held >> 20, options_.max_memory_bytes >> 20, queue_.size(), active_.size()));
    } else if (options_.max_queue_per_caller > 0 && queue_.waiting(job->caller()) >= options_.max_queue_per_caller) {
      refused = absl::ResourceExhaustedError(absl::StrFormat(
          "this client already has %d edits waiting, its share of the queue (--max_queue_per_caller); retry "
          "when one has started",
          queue_.waiting(job->caller())));
    } else {
      position = queue_.Push(job);
    }
    if (metrics_) metrics_->SetQueued(queue_.size());
  }
  for (auto& j : gave_up) j->Fail(absl::CancelledError("cancelled by the client (or its deadline) while queued"));
  if (!refused.ok()) return refused;
  job->PostQueued(position);
  cv_.notify_all();
  return job;
}

void Scheduler::StartDrain() {
  std::lock_guard<std::mutex> l(mu_);
  draining_ = true;
}

bool Scheduler::Idle() const {
  std::lock_guard<std::mutex> l(mu_);
  return queue_.empty() && active_.empty();
}

bool Scheduler::WaitIdle(Clock::time_point deadline) const {
  std::unique_lock<std::mutex> l(mu_);
  return idle_cv_.wait_until(l, deadline, [&] { return queue_.empty() && active_.empty(); });
}

void Scheduler::NotifyIfIdleLocked() {
  if (!queue_.empty() || !active_.empty()) return;
  oom_cap_ = 0;  // an idle engine has its memory back
  idle_cv_.notify_all();
}

int64_t Scheduler::HeldBytesLocked() const {
  int64_t sum = queue_.memory_bytes();
  for (const auto& [slot, job] : active_) sum += job->memory_bytes();
  return sum;
}

int Scheduler::LimitLocked() const {
  const int limit = options_.batching == Batching::kNone ? 1 : options_.max_active;
  return oom_cap_ > 0 ? std::min(limit, oom_cap_) : limit;
}

int Scheduler::batch_cap() const {
  std::lock_guard<std::mutex> l(mu_);
  return LimitLocked();
}

int Scheduler::queued() const {
  std::lock_guard<std::mutex> l(mu_);
  return queue_.size();
}

int Scheduler::active() const {
  std::lock_guard<std::mutex> l(mu_);
  return static_cast<int>(active_.size());
}

void Scheduler::Stop(const absl::Status& status) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
  }
  cv_.notify_all();
  watch_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (watchdog_.joinable()) watchdog_.join();
  std::vector<std::shared_ptr<Job>> failed;
  {
    std::lock_guard<std::mutex> l(mu_);
    failed = queue_.Clear();
    for (auto& [slot, job] : active_) failed.push_back(job);
    active_.clear();
    active_tokens_ = 0;
    idle_cv_.notify_all();
  }
  for (auto& job : failed) job->Fail(status);
  if (metrics_) metrics_->SetQueued(0), metrics_->SetActive(0);
}

bool Scheduler::CanAdmit(const Job& job) const {
  if (static_cast<int>(active_.size()) >= LimitLocked()) return false;
  if (options_.max_tokens > 0 && !active_.empty() && active_tokens_ + Tokens(job.request()) > options_.max_tokens)
    return false;
  return true;
}

void Scheduler::Admit(std::unique_lock<std::mutex>& lock, Posts& posts) {
  if (options_.batching == Batching::kRequest) {
    if (!active_.empty() && !batch_open_) return;  // the formed batch runs to completion
    if (active_.empty()) {
      // Form a batch when it is full or the oldest request has waited long enough.
      if (queue_.empty()) return;
      const bool full = queue_.size() >= LimitLocked();
      if (!full && Since(queue_.oldest()) < options_.max_queue_delay_s) return;
      batch_open_ = true;
    }
  } else if (options_.batching == Batching::kNone && !active_.empty()) {
    return;
  }
  while (!queue_.empty() && CanAdmit(*queue_.Front())) {
    std::shared_ptr<Job> job = queue_.Pop();
    if (metrics_) metrics_->SetQueued(queue_.size());
    if (job->cancelled()) {
      posts.push_back([job] { job->Fail(absl::CancelledError("cancelled by the client (or its deadline) while queued")); });
      continue;
    }
    active_tokens_ += Tokens(job->request());
    lock.unlock();
    absl::StatusOr<int64_t> slot = AddToEngine(job->request());  // encodes the conditions
    lock.lock();
    if (!slot.ok()) {
      active_tokens_ -= Tokens(job->request());
      if (engine::IsOutOfMemory(slot.status())) {
        BackOffAfterOutOfMemory({job}, slot.status(), /*in_step=*/false, posts);
        break;
      }
      posts.push_back([job, status = slot.status()] { job->Fail(status); });
      continue;
    }
    job->MarkAdmitted();
    if (metrics_) metrics_->QueueTime(Since(job->created()));
    active_[*slot] = job;
    if (metrics_) metrics_->SetActive(static_cast<int>(active_.size()));
  }
  if (options_.batching == Batching::kRequest) batch_open_ = false;
}

void Scheduler::DropCancelled(Posts& posts) {
  std::lock_guard<std::mutex> l(mu_);
  for (auto it = active_.begin(); it != active_.end();) {
    if (it->second->cancelled()) {
      engine_->Cancel(it->first);
      posts.push_back([job = it->second] { job->Fail(absl::CancelledError("cancelled by the client (or its deadline)")); });
      active_tokens_ -= Tokens(it->second->request());
      it = active_.erase(it);
    } else {
      ++it;
    }
  }
  if (metrics_) metrics_->SetActive(static_cast<int>(active_.size()));
}

void Scheduler::StepOnce(Posts& posts) {
  const auto start = Clock::now();
  const int slots = engine_->active();
  std::vector<engine::SlotEvent> events;
  {
    std::lock_guard<std::mutex> l(mu_);
    step_started_ = start;
  }
  watch_cv_.notify_all();
  // The step's end, however it ends: the watchdog stands down, and a step
  // that had hung gives health back.
  auto step_ended = [&] {
    std::function<void()> change;
    {
      std::lock_guard<std::mutex> l(mu_);
      step_started_.reset();
      if (hung_) {
        hung_ = false;
        LogJson({{"event", "engine_step_done"}, {"seconds", Since(start)}}, LogLevel::kWarning);
        change = HealthChangeLocked();
      }
    }
    watch_cv_.notify_all();
    if (change) posts.push_back(change);
  };
  try {
    events = engine_->Step();  // the engine thread alone touches the engine
    step_ended();
  } catch (const std::exception& e) {
    step_ended();
    // An engine that throws: fail the batch it was running, free its slots.
    const absl::Status failed =
        absl::InternalError(absl::StrFormat("the engine failed a denoising step: %s", e.what()));
    {
      std::lock_guard<std::mutex> l(mu_);
      for (auto& [slot, job] : active_) {
        try {
          engine_->Cancel(slot);
        } catch (const std::exception&) {
        }
        posts.push_back([job = job, failed] { job->Fail(failed); });
      }
      LogJson({{"event", "engine_error"}, {"message", std::string(failed.message())}, {"slots", active_.size()}},
              LogLevel::kError);
      active_.clear();
      active_tokens_ = 0;
      if (metrics_) metrics_->SetActive(0);
      NotifyIfIdleLocked();
    }
    NoteStep(true, posts);
    return;
  }
  if (metrics_) metrics_->Step(slots, Since(start));
  int errors = 0;
  for (const engine::SlotEvent& ev : events)
    if (!ev.error.ok() && !engine::IsOutOfMemory(ev.error)) {
      ++errors;
      LogJson({{"event", "engine_error"}, {"request_id", ev.id}, {"message", std::string(ev.error.message())}},
              LogLevel::kError);
    }
  NoteStep(!events.empty() && errors == static_cast<int>(events.size()), posts);
  std::lock_guard<std::mutex> l(mu_);
  std::vector<std::shared_ptr<Job>> out_of_memory;
  absl::Status oom;
  for (engine::SlotEvent& ev : events) {
    auto it = active_.find(ev.slot);
    if (it == active_.end()) continue;
    std::shared_ptr<Job> job = it->second;
    if (ev.step == 1 && metrics_) metrics_->FirstProgress(Since(job->created()));  // its first step done
    const bool leaves = !ev.error.ok() || ev.result;
    if (engine::IsOutOfMemory(ev.error)) {
      out_of_memory.push_back(job);  // back to the queue below, or failed if it was alone
      oom = ev.error;
    } else if (!ev.error.ok()) {
      posts.push_back([job, status = ev.error] { job->Fail(status); });
    } else {
      if (ev.step > 0) posts.push_back([job, step = ev.step, total = ev.total_steps] { job->PostProgress(step, total); });
      if (ev.preview)
        posts.push_back([job, step = ev.step, preview = std::make_shared<motion::Features>(std::move(*ev.preview))] {
          job->PostPreview(step, std::move(*preview));
        });
      if (ev.result) {
        const engine::EditResult& r = *ev.result;
        if (metrics_) metrics_->SourceDistance(r.source_distance.group[r.source_distance.worst()]);
        posts.push_back([job, result = std::make_shared<engine::EditResult>(std::move(*ev.result)),
                         seconds = Since(job->created())] { job->Finish(std::move(*result), seconds); });
      }
    }
    if (leaves) {
      active_tokens_ -= Tokens(job->request());
      active_.erase(it);
    }
  }
  if (!out_of_memory.empty()) BackOffAfterOutOfMemory(std::move(out_of_memory), oom, /*in_step=*/true, posts);
  if (metrics_) metrics_->SetActive(static_cast<int>(active_.size()));
  NotifyIfIdleLocked();
}

void Scheduler::BackOffAfterOutOfMemory(std::vector<std::shared_ptr<Job>> jobs, const absl::Status& oom,
                                        bool in_step, Posts& posts) {
  // The batch that ran out: the jobs given back plus those still running.
  const int batch = static_cast<int>(jobs.size() + active_.size());
  if (batch <= 1) {
    for (auto& job : jobs) {
      const absl::Status failed = absl::ResourceExhaustedError(absl::StrFormat(
          "the device ran out of memory for this edit alone (%d source frames); retry with fewer frames or on a "
          "larger device (%s)",
          job->request().source.num_frames, oom.message()));
      posts.push_back([job, failed] { job->Fail(failed); });
    }
    LogJson({{"event", "engine_oom"}, {"message", std::string(oom.message())}, {"batch", batch}, {"failed", jobs.size()}},
            LogLevel::kError);
    return;
  }
  // A step that ran out halves the batch; an admission that ran out adds
  // nothing to the slots already running.
  oom_cap_ = std::max(1, in_step ? batch / 2 : static_cast<int>(active_.size()));
  // Given back in reverse, so that they leave the queue in the order they ran.
  for (auto it = jobs.rbegin(); it != jobs.rend(); ++it) queue_.PushFront(*it);
  if (metrics_) metrics_->SetQueued(queue_.size());
  LogJson({{"event", "engine_oom"}, {"message", std::string(oom.message())}, {"batch", batch},
           {"requeued", jobs.size()}, {"batch_cap", oom_cap_}},
          LogLevel::kWarning);
}

absl::StatusOr<int64_t> Scheduler::AddToEngine(const engine::EditRequest& request) {
  try {
    return engine_->Add(request);
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrFormat("the engine could not admit the edit: %s", e.what()));
  }
}

void Scheduler::SetHealthCallback(std::function<void(bool healthy)> callback) {
  std::lock_guard<std::mutex> l(mu_);
  health_callback_ = std::move(callback);
}

void Scheduler::NoteStep(bool failed, Posts& posts) {
  std::function<void()> change;
  {
    std::lock_guard<std::mutex> l(mu_);
    failed_steps_ = failed ? failed_steps_ + 1 : 0;
    change = HealthChangeLocked();
  }
  if (change) posts.push_back(change);
}

std::function<void()> Scheduler::HealthChangeLocked() {
  const bool healthy = failed_steps_ < kUnhealthyAfterFailedSteps && !hung_;
  if (healthy == healthy_) return {};
  healthy_ = healthy;
  LogJson({{"event", healthy ? "engine_healthy" : "engine_unhealthy"},
           {"failed_steps_in_a_row", failed_steps_},
           {"step_running_past_timeout", hung_}},
          healthy ? LogLevel::kInfo : LogLevel::kError);
  std::function<void(bool)> callback = health_callback_;
  if (!callback) return {};
  return [callback, healthy] { callback(healthy); };
}

void Scheduler::Watch() {
  const auto timeout = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.step_timeout_s));
  std::unique_lock<std::mutex> l(mu_);
  while (!stopping_) {
    if (!step_started_ || hung_) {
      watch_cv_.wait(l);  // until a step begins or ends, or Stop
      continue;
    }
    const Clock::time_point started = *step_started_;
    if (watch_cv_.wait_until(l, started + timeout, [&] { return stopping_ || step_started_ != started; })) continue;
    hung_ = true;
    LogJson({{"event", "engine_hung"}, {"step_seconds", Since(started)}, {"step_timeout_s", options_.step_timeout_s},
             {"slots", active_.size()}},
            LogLevel::kError);
    std::function<void()> change = HealthChangeLocked();
    l.unlock();
    if (change) change();
    l.lock();
  }
}

void Scheduler::Run() {
  std::unique_lock<std::mutex> lock(mu_);
  Posts posts;
  auto deliver = [&] {  // with the lock released
    for (auto& post : posts) post();
    posts.clear();
  };
  while (!stopping_) {
    Admit(lock, posts);
    if (!posts.empty()) {
      lock.unlock();
      deliver();
      lock.lock();
    }
    if (stopping_) break;
    if (active_.empty()) {
      NotifyIfIdleLocked();
      // Nothing to run: sleep until work arrives (the request policy also
      // wakes up when its queue delay runs out).
      if (options_.batching == Batching::kRequest) {
        const double left = queue_.empty() ? 1.0 : options_.max_queue_delay_s - Since(queue_.oldest());
        cv_.wait_for(lock, std::chrono::duration<double>(std::max(left, 1e-4)));
      } else {
        cv_.wait_for(lock, std::chrono::seconds(1), [&] { return stopping_ || !queue_.empty(); });
      }
      continue;
    }
    lock.unlock();
    DropCancelled(posts);
    if (engine_->active() > 0) StepOnce(posts);  // not when every slot was just cancelled
    deliver();
    lock.lock();
    NotifyIfIdleLocked();
  }
}

}  // namespace motionedit::server
