#include "model/engine/worker_pool.h"

#include <dlfcn.h>

#include <algorithm>

namespace motionedit::engine {

WorkerPool::WorkerPool(int threads) {
  for (int i = 1; i < std::max(1, threads); ++i) workers_.emplace_back([this] { Work(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> l(mu_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void WorkerPool::Drain(std::unique_lock<std::mutex>& lock) {
  while (tasks_ != nullptr && next_ < tasks_->size()) {
    std::function<void()>& task = (*tasks_)[next_++];
    ++running_;
    lock.unlock();
    std::exception_ptr error;
    try {
      task();
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error && !error_) error_ = error;
    --running_;
  }
  if (running_ == 0) done_.notify_all();
}

void WorkerPool::Work() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    wake_.wait(lock, [&] { return stop_ || (tasks_ != nullptr && next_ < tasks_->size()); });
    if (stop_) return;
    Drain(lock);
  }
}

void WorkerPool::Run(std::vector<std::function<void()>>& tasks) {
  std::unique_lock<std::mutex> lock(mu_);
  tasks_ = &tasks;
  next_ = 0;
  error_ = nullptr;
  if (tasks.size() > 1) wake_.notify_all();
  Drain(lock);
  done_.wait(lock, [&] { return next_ >= tasks.size() && running_ == 0; });
  tasks_ = nullptr;
  std::exception_ptr error = error_;
  error_ = nullptr;
  lock.unlock();
  if (error) std::rethrow_exception(error);
}

bool SetBlasThreads(int threads) {
  using SetThreads = void (*)(int);
  auto set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (set == nullptr) return false;
  set(threads);
  return true;
}

}  // namespace motionedit::engine
