// Internal: a fork-join loop over independent jobs on a few std::threads.
#ifndef MOTIONEDIT_MODEL_SOFTDTW_PARALLEL_FOR_H_
#define MOTIONEDIT_MODEL_SOFTDTW_PARALLEL_FOR_H_

#include <functional>

namespace motionedit::softdtw::internal {

// `requested` threads, or std::thread::hardware_concurrency() (at least 1)
// when `requested` is 0. Thread-safe.
int ResolveThreadCount(int requested);

// Calls fn(job, worker) once for every job in [0, num_jobs), on
// min(num_threads, num_jobs) workers numbered 0.. (worker 0 is the calling
// thread; the others are started here and joined before returning). Jobs are
// handed out in order, one at a time, to whichever worker is free, so uneven
// jobs balance. fn must be safe to call concurrently for different jobs and
// workers; a worker's calls are sequential, so per-worker scratch indexed by
// `worker` needs no locking. Thread-safe.
void ParallelFor(int num_jobs, int num_threads,
                 const std::function<void(int job, int worker)>& fn);

}  // namespace motionedit::softdtw::internal

#endif  // MOTIONEDIT_MODEL_SOFTDTW_PARALLEL_FOR_H_
