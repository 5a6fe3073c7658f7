#include "model/softdtw/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace motionedit::softdtw::internal {

int ResolveThreadCount(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

void ParallelFor(int num_jobs, int num_threads,
                 const std::function<void(int job, int worker)>& fn) {
  if (num_jobs <= 0) return;
  const int workers = std::max(1, std::min(num_threads, num_jobs));
  std::atomic<int> next{0};
  auto run = [&](int worker) {
    for (int job = next.fetch_add(1, std::memory_order_relaxed); job < num_jobs;
         job = next.fetch_add(1, std::memory_order_relaxed)) {
      fn(job, worker);
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(workers - 1);
  for (int w = 1; w < workers; ++w) threads.emplace_back(run, w);
  run(0);
  for (std::thread& t : threads) t.join();
}

}  // namespace motionedit::softdtw::internal
