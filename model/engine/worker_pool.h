// A small pool of worker threads that runs one step's denoiser chunks on the
// CPU's cores (docs/engine.md "CPU chunks"). Run() hands out the tasks, takes
// some itself on the calling thread, and returns when all are done; an
// exception in a task is rethrown by Run (the first one) after the rest
// finished. Torch-free.
//
// Ownership: the engine owns its pool; the threads live as long as it does.
// Thread-safety: Run must be called from one thread at a time (the engine's).
#ifndef MOTIONEDIT_MODEL_ENGINE_WORKER_POOL_H_
#define MOTIONEDIT_MODEL_ENGINE_WORKER_POOL_H_

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace motionedit::engine {

class WorkerPool {
 public:
  // `threads` workers in all, the caller of Run included (>= 1).
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  void Run(std::vector<std::function<void()>>& tasks);

 private:
  void Work();
  // Takes and runs tasks of the current batch until none is left.
  void Drain(std::unique_lock<std::mutex>& lock);

  std::mutex mu_;
  std::condition_variable wake_, done_;
  std::vector<std::function<void()>>* tasks_ = nullptr;  // the batch being run, under mu_
  size_t next_ = 0, running_ = 0;
  std::exception_ptr error_;
  bool stop_ = false;
  std::vector<std::thread> workers_;
};

// Sets the BLAS library's own threads (OpenBLAS: openblas_set_num_threads,
// found at run time); false when the library offers no such call.
bool SetBlasThreads(int threads);

}  // namespace motionedit::engine

#endif  // MOTIONEDIT_MODEL_ENGINE_WORKER_POOL_H_
