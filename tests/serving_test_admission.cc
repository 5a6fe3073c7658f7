// Admission: fairness across callers, the per-caller queue share, the
// memory bound, the engine's out-of-memory back-off and the drain's idle wait — on the FakeEngine,
// each step released by the test.
#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "server/fair_queue.h"
#include "tests/serving_test_harness.h"

namespace motionedit::testing {
namespace {

using server::Clock;
using server::FairQueue;
using server::Job;
using server::JobEvent;
using server::Scheduler;
using ::testing::HasSubstr;

std::shared_ptr<Job> MakeJob(const std::string& id, const std::string& caller) {
  return std::make_shared<Job>(FakeRequest(id), caller);
}

std::vector<std::string> Drain(FairQueue& q) {
  std::vector<std::string> order;
  while (!q.empty()) order.push_back(q.Pop()->request().id);
  return order;
}

TEST(FairQueueTest, CallersTakeTurnsAndPositionsPredictTheOrder) {
  FairQueue q;
  // "a" sends four at once, then "b" and "c" one or two each.
  std::vector<int> positions;
  for (const char* id : {"a1", "a2", "a3", "a4"}) positions.push_back(q.Push(MakeJob(id, "a")));
  positions.push_back(q.Push(MakeJob("b1", "b")));
  positions.push_back(q.Push(MakeJob("c1", "c")));
  positions.push_back(q.Push(MakeJob("b2", "b")));
  EXPECT_EQ(q.size(), 7);
  EXPECT_EQ(q.waiting("a"), 4);
  const std::vector<std::string> order = Drain(q);
  EXPECT_EQ(order, std::vector<std::string>({"a1", "b1", "c1", "a2", "b2", "a3", "a4"}));
  // Each Push's answer is where that job left (nothing arrived after it).
  const std::vector<std::string> pushed = {"a1", "a2", "a3", "a4", "b1", "c1", "b2"};
  for (size_t i = 4; i < pushed.size(); ++i) {  // a's were pushed before b and c arrived
    const auto at = std::find(order.begin(), order.end(), pushed[i]) - order.begin();
    EXPECT_EQ(positions[i], at) << pushed[i];
  }
  EXPECT_EQ(positions[0], 0);
  EXPECT_EQ(positions[3], 3);  // alone in the queue then, behind its own three
  EXPECT_TRUE(q.empty());
  EXPECT_EQ(q.Front(), nullptr);
}

TEST(FairQueueTest, PushFrontResumesFirstAndRemoveIfKeepsTheRest) {
  FairQueue q;
  q.Push(MakeJob("a1", "a"));
  q.Push(MakeJob("b1", "b"));
  q.Push(MakeJob("a2", "a"));
  q.PushFront(MakeJob("b0", "b"));  // given back by the engine: before everyone
  EXPECT_EQ(q.Front()->request().id, "b0");
  const auto removed = q.RemoveIf([](const Job& j) { return j.request().id == "a1"; });
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_EQ(removed[0]->request().id, "a1");
  EXPECT_EQ(Drain(q), std::vector<std::string>({"b0", "a2", "b1"}));
}

TEST(SchedulerFairnessTest, AQuietCallerIsNotStuckBehindABusyOne) {
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 1, .max_queue = 16});
  auto first = Enqueue(*h.scheduler, FakeRequest("busy-0", 1), "busy");
  EXPECT_EQ(h.fake->WaitForStep(1), Batch({"busy-0"}));
  std::vector<std::shared_ptr<Job>> jobs = {first};
  for (int i = 1; i <= 5; ++i) jobs.push_back(Enqueue(*h.scheduler, FakeRequest("busy-" + std::to_string(i), 1), "busy"));
  auto quiet = Enqueue(*h.scheduler, FakeRequest("quiet", 1), "quiet");
  JobWatcher wq(quiet);
  wq.Drain();
  // Queued events: the quiet caller's edit is second in line, not sixth.
  ASSERT_GE(wq.events().size(), 1u);
  EXPECT_EQ(wq.events().front().kind, JobEvent::Kind::kQueued);
  EXPECT_EQ(wq.events().front().position, 1);
  h.fake->FreeRun();
  ASSERT_TRUE(wq.WaitForEnd());
  for (auto& j : jobs) ASSERT_TRUE(JobWatcher(j).WaitForEnd());
  const std::vector<std::string> added = h.fake->added();
  ASSERT_EQ(added.size(), 7u);
  EXPECT_EQ(added[0], "busy-0");
  EXPECT_EQ(added[1], "busy-1");
  EXPECT_EQ(added[2], "quiet");  // FIFO would have run it last
}

TEST(SchedulerFairnessTest, ACallerMayHoldOnlyItsShareOfTheQueue) {
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 1, .max_queue = 8, .max_queue_per_caller = 2});
  auto running = Enqueue(*h.scheduler, FakeRequest("a0", 1), "a");
  EXPECT_EQ(h.fake->WaitForStep(1), Batch({"a0"}));
  Enqueue(*h.scheduler, FakeRequest("a1", 1), "a");
  Enqueue(*h.scheduler, FakeRequest("a2", 1), "a");
  auto third = h.scheduler->Enqueue(FakeRequest("a3", 1), "a");
  ASSERT_FALSE(third.ok());
  EXPECT_EQ(third.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(third.status().message()), HasSubstr("max_queue_per_caller"));
  // Another caller still gets in.
  auto other = h.scheduler->Enqueue(FakeRequest("b1", 1), "b");
  EXPECT_TRUE(other.ok()) << other.status();
  h.fake->FreeRun();
  EXPECT_TRUE(h.scheduler->WaitIdle(Clock::now() + std::chrono::seconds(20)));
}

TEST(SchedulerFairnessTest, TheMemoryBoundRefusesWhatWouldNotFit) {
  const int64_t one = Scheduler::EstimateBytes(FakeRequest("x", 1), 1000);
  // The estimate grows with the frames and the wire message.
  EXPECT_GT(Scheduler::EstimateBytes(FakeRequest("x", 1, 40), 1000), one);
  EXPECT_EQ(Scheduler::EstimateBytes(FakeRequest("x", 1), 2000), one + 1000);
  // Room for two such edits, not three.
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 1, .max_queue = 8, .max_memory_bytes = 2 * one + one / 2});
  auto a = Enqueue(*h.scheduler, FakeRequest("a", 1), "", 1000);
  EXPECT_EQ(h.fake->WaitForStep(1), Batch({"a"}));
  Enqueue(*h.scheduler, FakeRequest("b", 1), "", 1000);
  auto c = h.scheduler->Enqueue(FakeRequest("c", 1), "", 1000);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(c.status().message()), HasSubstr("--max_memory"));
  // One that could never fit is a bad request, not "retry later".
  auto huge = h.scheduler->Enqueue(FakeRequest("huge", 1, 2000), "", 1000);
  ASSERT_FALSE(huge.ok());
  EXPECT_EQ(huge.status().code(), absl::StatusCode::kInvalidArgument);
  h.fake->FreeRun();
  EXPECT_TRUE(h.scheduler->WaitIdle(Clock::now() + std::chrono::seconds(20)));
  // Once they end, their memory is free again.
  JobWatcher w(Enqueue(*h.scheduler, FakeRequest("d", 1), "", 1000));
  ASSERT_TRUE(w.WaitForEnd());
  EXPECT_TRUE(w.end()->ok());
}

TEST(SchedulerFairnessTest, OutOfMemoryReformsTheBatchSmallerAndEveryEditFinishes) {
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 4, .max_queue = 8});
  std::vector<std::shared_ptr<Job>> jobs;
  // Queue all four before the first step: hold the engine with a first job.
  jobs.push_back(Enqueue(*h.scheduler, FakeRequest("big", 2)));
  EXPECT_EQ(h.fake->WaitForStep(1), Batch({"big"}));
  auto oom = Enqueue(*h.scheduler, [] {
    engine::EditRequest r = FakeRequest("oom", 2);
    r.instruction = "oom when batched";
    return r;
  }());
  jobs.push_back(oom);
  jobs.push_back(Enqueue(*h.scheduler, FakeRequest("c", 2)));
  jobs.push_back(Enqueue(*h.scheduler, FakeRequest("d", 2)));
  h.fake->Release();  // big's first step (alone) is done; the other three join
  EXPECT_EQ(h.fake->WaitForStep(2), Batch({"big", "oom", "c", "d"}));
  h.fake->Release();  // out of memory with four: all four come back, at most two run
  auto third = h.fake->WaitForStep(3);
  ASSERT_TRUE(third.has_value());
  EXPECT_EQ(third->size(), 2u);
  EXPECT_EQ(h.scheduler->batch_cap(), 2);
  h.fake->FreeRun();
  for (auto& j : jobs) {
    JobWatcher w(j);
    ASSERT_TRUE(w.WaitForEnd());
    EXPECT_TRUE(w.end()->ok()) << j->request().id << ": " << *w.end();
  }
  // The oom edit ran alone in the end, and the cap lifted once idle.
  bool alone = false;
  for (const Batch& b : h.fake->batches()) alone |= b == Batch({"oom"});
  EXPECT_TRUE(alone);
  EXPECT_TRUE(h.scheduler->WaitIdle(Clock::now() + std::chrono::seconds(20)));
  EXPECT_EQ(h.scheduler->batch_cap(), 4);
}

TEST(SchedulerFairnessTest, AnEditThatDoesNotFitAloneFailsWithItsOwnMessage) {
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 4});
  engine::EditRequest r = FakeRequest("huge", 2);
  r.instruction = "oom alone";
  auto job = Enqueue(*h.scheduler, r);
  JobWatcher w(job);
  h.fake->FreeRun();
  ASSERT_TRUE(w.WaitForEnd());
  EXPECT_EQ(w.end()->code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(w.end()->message()), HasSubstr("out of memory for this edit alone"));
  EXPECT_THAT(std::string(w.end()->message()), ::testing::Not(HasSubstr("queue")));
  // The replica goes on: the next edit finishes.
  JobWatcher next(Enqueue(*h.scheduler, FakeRequest("next", 2)));
  ASSERT_TRUE(next.WaitForEnd());
  EXPECT_TRUE(next.end()->ok());
}

TEST(SchedulerFaultTest, AStepThatHangsTurnsHealthOffUntilItReturns) {
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 2, .step_timeout_s = 0.05});
  std::mutex mu;
  std::condition_variable cv;
  std::vector<bool> changes;
  h.scheduler->SetHealthCallback([&](bool healthy) {
    std::lock_guard<std::mutex> l(mu);
    changes.push_back(healthy);
    cv.notify_all();
  });
  auto wait_for = [&](size_t n) {
    std::unique_lock<std::mutex> l(mu);
    return cv.wait_for(l, std::chrono::seconds(20), [&] { return changes.size() >= n; });
  };
  auto a = Enqueue(*h.scheduler, FakeRequest("a", 2));
  EXPECT_EQ(h.fake->WaitForStep(1), Batch({"a"}));  // the step now hangs: the test does not release it
  ASSERT_TRUE(wait_for(1)) << "the watchdog never fired";
  EXPECT_EQ(changes, std::vector<bool>({false}));
  a->Cancel();  // its client gives up meanwhile
  h.fake->Release();  // the step returns: healthy again, and the cancelled edit leaves
  ASSERT_TRUE(wait_for(2));
  EXPECT_EQ(changes, std::vector<bool>({false, true}));
  JobWatcher w(a);
  ASSERT_TRUE(w.WaitForEnd());
  EXPECT_EQ(w.end()->code(), absl::StatusCode::kCancelled);
  // The next edit runs normally (the watchdog stays quiet while steps are quick).
  h.fake->FreeRun();
  JobWatcher next(Enqueue(*h.scheduler, FakeRequest("b", 2)));
  ASSERT_TRUE(next.WaitForEnd());
  EXPECT_TRUE(next.end()->ok());
}

TEST(SchedulerFairnessTest, WaitIdleReturnsWhenTheLastEditEndsOrAtTheDeadline) {
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 2});
  EXPECT_TRUE(h.scheduler->WaitIdle(Clock::now()));  // nothing to wait for
  auto a = Enqueue(*h.scheduler, FakeRequest("a", 2));
  EXPECT_EQ(h.fake->WaitForStep(1), Batch({"a"}));
  EXPECT_FALSE(h.scheduler->WaitIdle(Clock::now() + std::chrono::milliseconds(1)));  // a is running
  h.fake->FreeRun();
  EXPECT_TRUE(h.scheduler->WaitIdle(Clock::now() + std::chrono::seconds(20)));
  JobWatcher w(a);
  ASSERT_TRUE(w.WaitForEnd());
  EXPECT_TRUE(w.end()->ok());
}

}  // namespace
}  // namespace motionedit::testing
