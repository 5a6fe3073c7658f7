// The scheduler driven by a FakeEngine (tests/fake_engine.h): each batching
// policy, admission, queue and token limits, cancellation, drain and stop.
// No model, no LibTorch, no sleeps: every step of the engine thread is
// released by the test, and every wait is on an event.
#include <memory>
#include <mutex>
#include <vector>
#include <set>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/serving_test_harness.h"

namespace motionedit::testing {
namespace {

using server::JobEvent;
using server::Scheduler;
using server::SchedulerOptions;

TEST(SchedulerTest, ContinuousBatchingJoinsAndLeavesBetweenSteps) {
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 4});
  auto a = Enqueue(*h.scheduler, FakeRequest("a", 3));
  JobWatcher wa(a);
  EXPECT_EQ(h.fake->WaitForStep(1), Batch({"a"}));
  auto b = Enqueue(*h.scheduler, FakeRequest("b", 3));  // arrives while a's first step runs
  JobWatcher wb(b);
  h.fake->Release();
  EXPECT_EQ(h.fake->WaitForStep(2), Batch({"a", "b"}));  // b joined the running batch
  h.fake->Release();
  EXPECT_EQ(h.fake->WaitForStep(3), Batch({"a", "b"}));
  h.fake->Release();  // a's third step: a finishes and leaves
  EXPECT_EQ(h.fake->WaitForStep(4), Batch({"b"}));
  h.fake->Release();
  ASSERT_TRUE(wa.WaitForEnd());
  EXPECT_TRUE(wa.end()->ok()) << *wa.end();
  ASSERT_FALSE(wa.events().empty());
  EXPECT_EQ(wa.events().front().kind, JobEvent::Kind::kQueued);
  EXPECT_EQ(wa.events().back().kind, JobEvent::Kind::kResult);
  EXPECT_EQ(wa.events().back().result.id, "a");
  EXPECT_EQ(wa.events().back().result.steps, 3);
  EXPECT_GE(wa.Count(JobEvent::Kind::kProgress), 1);  // progress coalesces: at least the last
  ASSERT_TRUE(wb.WaitForEnd());
  EXPECT_TRUE(wb.end()->ok());
  EXPECT_TRUE(h.scheduler->Idle());
}

TEST(SchedulerTest, RequestBatchingRunsWholeBatchesToCompletion) {
  // A batch forms when max_active requests wait (the queue delay is never reached).
  Harness h = Start({.batching = server::Batching::kRequest, .max_active = 2, .max_queue_delay_s = 1e6});
  auto a = Enqueue(*h.scheduler, FakeRequest("a", 2));
  auto b = Enqueue(*h.scheduler, FakeRequest("b", 2));
  EXPECT_EQ(h.fake->WaitForStep(1), Batch({"a", "b"}));
  auto c = Enqueue(*h.scheduler, FakeRequest("c", 2));
  auto d = Enqueue(*h.scheduler, FakeRequest("d", 2));
  h.fake->Release();
  EXPECT_EQ(h.fake->WaitForStep(2), Batch({"a", "b"}));  // c and d do not join a formed batch
  h.fake->Release();
  EXPECT_EQ(h.fake->WaitForStep(3), Batch({"c", "d"}));
  h.fake->Release(2);
  for (auto& job : {a, b, c, d}) {
    JobWatcher w(job);
    ASSERT_TRUE(w.WaitForEnd());
    EXPECT_TRUE(w.end()->ok());
  }
  EXPECT_EQ(h.fake->batches().size(), 4u);
}

TEST(SchedulerTest, NoBatchingRunsOneRequestAtATime) {
  Harness h = Start({.batching = server::Batching::kNone, .max_active = 4});
  auto a = Enqueue(*h.scheduler, FakeRequest("a", 2));
  auto b = Enqueue(*h.scheduler, FakeRequest("b", 2));
  h.fake->FreeRun();
  JobWatcher wa(a), wb(b);
  ASSERT_TRUE(wa.WaitForEnd());
  ASSERT_TRUE(wb.WaitForEnd());
  const std::vector<Batch> want = {{"a"}, {"a"}, {"b"}, {"b"}};
  EXPECT_EQ(h.fake->batches(), want);
}

TEST(SchedulerTest, QueueLimitAndDrain) {
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 1, .max_queue = 1});
  auto a = Enqueue(*h.scheduler, FakeRequest("a", 2));
  EXPECT_EQ(h.fake->WaitForStep(1), Batch({"a"}));
  auto b = Enqueue(*h.scheduler, FakeRequest("b", 2));  // waits: the one slot is busy
  EXPECT_EQ(h.scheduler->queued(), 1);
  EXPECT_EQ(h.scheduler->active(), 1);
  auto c = h.scheduler->Enqueue(FakeRequest("c", 2));
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(c.status().message()), ::testing::HasSubstr("queue is full"));

  h.scheduler->StartDrain();
  auto d = h.scheduler->Enqueue(FakeRequest("d", 2));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_FALSE(h.scheduler->Idle());
  h.fake->FreeRun();  // what was accepted before the drain still finishes
  JobWatcher wa(a), wb(b);
  ASSERT_TRUE(wa.WaitForEnd());
  ASSERT_TRUE(wb.WaitForEnd());
  EXPECT_TRUE(wa.end()->ok());
  EXPECT_TRUE(wb.end()->ok());
  EXPECT_TRUE(h.scheduler->Idle());
  EXPECT_EQ(h.fake->added(), std::vector<std::string>({"a", "b"}));
}

TEST(SchedulerTest, TokenBudgetHoldsBackAndRejects) {
  // 20 source + 20 target frames = 40 tokens each: two do not fit in 60.
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 4, .max_tokens = 60});
  auto big = h.scheduler->Enqueue(FakeRequest("big", 2, 40));  // 80 tokens: never fits
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(big.status().message()), ::testing::HasSubstr("token budget 60"));
  auto a = Enqueue(*h.scheduler, FakeRequest("a", 2));
  EXPECT_EQ(h.fake->WaitForStep(1), Batch({"a"}));
  auto b = Enqueue(*h.scheduler, FakeRequest("b", 2));
  h.fake->Release();
  EXPECT_EQ(h.fake->WaitForStep(2), Batch({"a"}));  // b waits for the budget
  h.fake->Release();
  EXPECT_EQ(h.fake->WaitForStep(3), Batch({"b"}));
  h.fake->Release();
  EXPECT_EQ(h.fake->WaitForStep(4), Batch({"b"}));
  h.fake->Release();
  JobWatcher wb(b);
  ASSERT_TRUE(wb.WaitForEnd());
  EXPECT_TRUE(wb.end()->ok());
}

TEST(SchedulerTest, CancellationFreesTheSlotAndSkipsQueuedJobs) {
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 1});
  auto a = Enqueue(*h.scheduler, FakeRequest("a", 100));
  EXPECT_EQ(h.fake->WaitForStep(1), Batch({"a"}));
  auto b = Enqueue(*h.scheduler, FakeRequest("b", 100));  // queued behind a
  auto c = Enqueue(*h.scheduler, FakeRequest("c", 2));
  b->Cancel();  // while queued
  a->Cancel();  // while active
  h.fake->Release();
  EXPECT_EQ(h.fake->WaitForStep(2), Batch({"c"}));  // a left, b was skipped
  h.fake->FreeRun();
  JobWatcher wa(a), wb(b), wc(c);
  ASSERT_TRUE(wa.WaitForEnd());
  ASSERT_TRUE(wb.WaitForEnd());
  ASSERT_TRUE(wc.WaitForEnd());
  EXPECT_EQ(wa.end()->code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(wb.end()->code(), absl::StatusCode::kCancelled);
  EXPECT_THAT(std::string(wb.end()->message()), ::testing::HasSubstr("while queued"));
  EXPECT_TRUE(wc.end()->ok());
  EXPECT_EQ(h.fake->cancelled(), std::vector<std::string>({"a"}));
  EXPECT_EQ(h.fake->added(), std::vector<std::string>({"a", "c"}));  // b never reached the engine
}

TEST(SchedulerTest, AnEngineRefusalFailsOnlyThatJob) {
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 4});
  engine::EditRequest bad = FakeRequest("bad");
  bad.instruction = "fail to add";
  auto x = Enqueue(*h.scheduler, bad);
  auto ok = Enqueue(*h.scheduler, FakeRequest("ok", 1));
  h.fake->FreeRun();
  JobWatcher wx(x), wok(ok);
  ASSERT_TRUE(wx.WaitForEnd());
  ASSERT_TRUE(wok.WaitForEnd());
  EXPECT_EQ(wx.end()->code(), absl::StatusCode::kInternal);
  EXPECT_THAT(std::string(wx.end()->message()), ::testing::HasSubstr("the fake refuses"));
  EXPECT_TRUE(wok.end()->ok());
}

TEST(SchedulerTest, RequestsThatGaveUpWhileQueuedHoldNoPlace) {
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 1, .max_queue = 2});
  auto a = Enqueue(*h.scheduler, FakeRequest("a", 2));
  EXPECT_EQ(h.fake->WaitForStep(1), Batch({"a"}));
  auto b = Enqueue(*h.scheduler, FakeRequest("b", 2));
  auto c = Enqueue(*h.scheduler, FakeRequest("c", 2));
  b->Cancel();  // their deadlines passed while a runs
  c->Cancel();
  auto d = h.scheduler->Enqueue(FakeRequest("d", 2));
  ASSERT_TRUE(d.ok()) << d.status();  // the queue has room: b and c left it
  EXPECT_EQ(h.scheduler->queued(), 1);
  JobWatcher wb(b), wd(*d);
  ASSERT_TRUE(wb.WaitForEnd());  // told at once, not when it would have reached the front
  EXPECT_EQ(wb.end()->code(), absl::StatusCode::kCancelled);
  h.fake->FreeRun();
  ASSERT_TRUE(wd.WaitForEnd());
  EXPECT_TRUE(wd.end()->ok());
}

TEST(SchedulerTest, AnEngineThatThrowsFailsItsBatchAndTheSchedulerGoesOn) {
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 4});
  std::vector<bool> health;
  std::mutex health_mu;
  h.scheduler->SetHealthCallback([&](bool healthy) {
    std::lock_guard<std::mutex> l(health_mu);
    health.push_back(healthy);
  });
  engine::EditRequest bad_add = FakeRequest("bad-add");
  bad_add.instruction = "throw in add";
  auto x = Enqueue(*h.scheduler, bad_add);
  JobWatcher wx(x);
  ASSERT_TRUE(wx.WaitForEnd());
  EXPECT_EQ(wx.end()->code(), absl::StatusCode::kInternal);
  EXPECT_THAT(std::string(wx.end()->message()), ::testing::HasSubstr("device is lost in Add"));

  // Three batches in a row whose step throws: each fails exactly its own jobs.
  h.fake->FreeRun();
  for (int round = 0; round < Scheduler::kUnhealthyAfterFailedSteps; ++round) {
    engine::EditRequest bad = FakeRequest("bad" + std::to_string(round), 5);
    bad.instruction = "throw in step";
    auto job = Enqueue(*h.scheduler, bad);
    JobWatcher w(job);
    ASSERT_TRUE(w.WaitForEnd());
    EXPECT_EQ(w.end()->code(), absl::StatusCode::kInternal);
    EXPECT_THAT(std::string(w.end()->message()), ::testing::HasSubstr("device is lost in Step"));
  }
  EXPECT_EQ(h.scheduler->active(), 0);
  auto good = Enqueue(*h.scheduler, FakeRequest("good", 2));
  JobWatcher wg(good);
  ASSERT_TRUE(wg.WaitForEnd());
  EXPECT_TRUE(wg.end()->ok());  // the scheduler kept serving
  std::lock_guard<std::mutex> l(health_mu);
  EXPECT_EQ(health, std::vector<bool>({false, true}));  // unhealthy after 3 failed steps, healthy again after a good one
}

TEST(SchedulerTest, StopFailsEveryQueuedAndActiveJob) {
  // Edits that would run for ever: only Stop ends them.
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 1}, {.max_steps = 1 << 30});
  auto a = Enqueue(*h.scheduler, FakeRequest("a", 1 << 30));
  EXPECT_EQ(h.fake->WaitForStep(1), Batch({"a"}));
  auto b = Enqueue(*h.scheduler, FakeRequest("b", 1 << 30));
  h.fake->FreeRun();
  h.scheduler->Stop(absl::UnavailableError("shutting down for the test"));
  JobWatcher wa(a), wb(b);
  ASSERT_TRUE(wa.WaitForEnd());
  ASSERT_TRUE(wb.WaitForEnd());
  EXPECT_EQ(wa.end()->code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(wb.end()->code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(h.scheduler->queued(), 0);
  EXPECT_EQ(h.scheduler->active(), 0);
  EXPECT_FALSE(h.scheduler->Enqueue(FakeRequest("late")).ok());
}

TEST(SchedulerTest, PreviewsAndLimitsComeFromTheEngine) {
  Harness h = Start({.batching = server::Batching::kContinuous, .max_active = 2}, {.max_frames = 64, .max_steps = 50});
  EXPECT_EQ(h.scheduler->limits().max_frames, 64);
  EXPECT_EQ(h.scheduler->description().name, "fake");
  engine::EditRequest r = FakeRequest("p", 4);
  r.preview_every = 2;
  auto p = Enqueue(*h.scheduler, r);
  JobWatcher w(p);
  for (size_t step = 1; step <= 4; ++step) {
    ASSERT_TRUE(h.fake->WaitForStep(step).has_value());
    h.fake->Release();
  }
  ASSERT_TRUE(w.WaitForEnd());
  ASSERT_EQ(w.Count(JobEvent::Kind::kPreview), 1);  // after step 2 (step 4 is the result)
  for (const JobEvent& e : w.events())
    if (e.kind == JobEvent::Kind::kPreview) {
      EXPECT_EQ(e.step, 2);
      EXPECT_EQ(e.preview.num_frames, 20);
    }
  EXPECT_EQ(w.events().back().result.steps, 4);
  EXPECT_GT(w.events().back().total_seconds, 0);
}

TEST(SchedulerTest, BadOptionsAreRefused) {
  for (SchedulerOptions o : {SchedulerOptions{.max_active = 0}, SchedulerOptions{.max_queue = -1},
                             SchedulerOptions{.max_tokens = -5}}) {
    auto s = Scheduler::Create(std::make_unique<FakeEngine>(), o, nullptr);
    EXPECT_FALSE(s.ok());
    EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
  }
  EXPECT_FALSE(Scheduler::Create(nullptr, {}, nullptr).ok());
}

// The policy is parsed once, from its flag's words.
TEST(SchedulerTest, BatchingPolicyNamesRoundTrip) {
  for (server::Batching b : {server::Batching::kContinuous, server::Batching::kRequest, server::Batching::kNone})
    EXPECT_EQ(*server::ParseBatching(server::BatchingName(b)), b);
  absl::StatusOr<server::Batching> bad = server::ParseBatching("greedy");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(bad.status().message()).find("--batching 'greedy'"), std::string::npos);
}

}  // namespace
}  // namespace motionedit::testing
