#include "server/fair_queue.h"

#include <algorithm>

namespace motionedit::server {

int FairQueue::Push(std::shared_ptr<Job> job) {
  const std::string caller = job->caller();
  auto& fifo = by_caller_[caller];
  const int k = static_cast<int>(fifo.size());  // jobs of its own caller ahead of it
  // Each round of the rotation takes one job per caller: the callers before
  // this one in the rotation give min(len, k + 1) jobs ahead of it, those
  // after it min(len, k). A new caller joins at the end.
  auto self = std::find(rotation_.begin(), rotation_.end(), caller);
  int ahead = k;
  bool before = true;
  for (auto it = rotation_.begin(); it != rotation_.end(); ++it) {
    if (it == self) {
      before = false;
      continue;
    }
    const int len = static_cast<int>(by_caller_[*it].size());
    ahead += std::min(len, before ? k + 1 : k);
  }
  if (self == rotation_.end()) rotation_.push_back(caller);
  fifo.push_back(std::move(job));
  ++size_;
  return ahead;
}

void FairQueue::PushFront(std::shared_ptr<Job> job) {
  const std::string caller = job->caller();
  by_caller_[caller].push_front(std::move(job));
  rotation_.erase(std::remove(rotation_.begin(), rotation_.end(), caller), rotation_.end());
  rotation_.push_front(caller);
  ++size_;
}

const std::shared_ptr<Job>& FairQueue::Front() const {
  static const std::shared_ptr<Job>* const kNone = new std::shared_ptr<Job>();
  if (rotation_.empty()) return *kNone;
  return by_caller_.at(rotation_.front()).front();
}

std::shared_ptr<Job> FairQueue::Pop() {
  if (rotation_.empty()) return nullptr;
  const std::string caller = rotation_.front();
  rotation_.pop_front();
  auto it = by_caller_.find(caller);
  std::shared_ptr<Job> job = std::move(it->second.front());
  it->second.pop_front();
  if (it->second.empty()) {
    by_caller_.erase(it);
  } else {
    rotation_.push_back(caller);  // its next job waits for everyone else's turn
  }
  --size_;
  return job;
}

std::vector<std::shared_ptr<Job>> FairQueue::RemoveIf(const std::function<bool(const Job&)>& drop) {
  std::vector<std::shared_ptr<Job>> removed;
  for (auto it = by_caller_.begin(); it != by_caller_.end();) {
    auto& fifo = it->second;
    for (auto j = fifo.begin(); j != fifo.end();) {
      if (drop(**j)) {
        removed.push_back(std::move(*j));
        j = fifo.erase(j);
      } else {
        ++j;
      }
    }
    if (fifo.empty()) {
      rotation_.erase(std::remove(rotation_.begin(), rotation_.end(), it->first), rotation_.end());
      it = by_caller_.erase(it);
    } else {
      ++it;
    }
  }
  size_ -= static_cast<int>(removed.size());
  return removed;
}

std::vector<std::shared_ptr<Job>> FairQueue::Clear() {
  std::vector<std::shared_ptr<Job>> all;
  while (!empty()) all.push_back(Pop());
  return all;
}

int FairQueue::waiting(const std::string& caller) const {
  auto it = by_caller_.find(caller);
  return it == by_caller_.end() ? 0 : static_cast<int>(it->second.size());
}

int64_t FairQueue::memory_bytes() const {
  int64_t sum = 0;
  for (const auto& [caller, fifo] : by_caller_)
    for (const auto& job : fifo) sum += job->memory_bytes();
  return sum;
}

Clock::time_point FairQueue::oldest() const {
  Clock::time_point t = Clock::now();
  for (const auto& [caller, fifo] : by_caller_) t = std::min(t, fifo.front()->created());
  return t;
}

}  // namespace motionedit::server
