// The scheduler's waiting room: jobs wait in one FIFO per caller (its
// bearer token, or its host when the server has no tokens), and leave round
// robin across callers, so one client that sends many edits cannot starve
// the others (docs/reliability.md, "Fair admission").
//
// Ownership: holds shared references to its jobs. Thread-safety: none; the
// scheduler calls it under its own lock.
#ifndef MOTIONEDIT_SERVER_FAIR_QUEUE_H_
#define MOTIONEDIT_SERVER_FAIR_QUEUE_H_

#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "server/job.h"

namespace motionedit::server {

class FairQueue {
 public:
  // Appends to its caller's FIFO; returns how many jobs will leave before it
  // if nothing else arrives (its position in the round robin).
  int Push(std::shared_ptr<Job> job);
  // Puts a job back first in line (its caller first in the rotation): a job
  // the engine gave back (out of memory) resumes before anyone else's.
  void PushFront(std::shared_ptr<Job> job);
  // The job that leaves next (nullptr when empty), and its removal.
  const std::shared_ptr<Job>& Front() const;
  std::shared_ptr<Job> Pop();
  // Removes and returns every job `drop` selects, keeping the order of the rest.
  std::vector<std::shared_ptr<Job>> RemoveIf(const std::function<bool(const Job&)>& drop);
  // Removes and returns everything.
  std::vector<std::shared_ptr<Job>> Clear();

  int size() const { return size_; }
  bool empty() const { return size_ == 0; }
  int waiting(const std::string& caller) const;
  // The jobs' memory_bytes, summed.
  int64_t memory_bytes() const;
  // When the longest-waiting job was accepted (now when empty).
  Clock::time_point oldest() const;

 private:
  std::map<std::string, std::deque<std::shared_ptr<Job>>> by_caller_;
  std::deque<std::string> rotation_;  // callers with waiting jobs, next first
  int size_ = 0;
};

}  // namespace motionedit::server

#endif  // MOTIONEDIT_SERVER_FAIR_QUEUE_H_
