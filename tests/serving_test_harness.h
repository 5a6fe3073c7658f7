// A scheduler on a FakeEngine for the scheduler tests: the test keeps a raw
// pointer to the fake (owned by the scheduler) to release its steps.
// Not thread-safe; one test thread drives a harness.
#ifndef MOTIONEDIT_TESTS_SERVING_TEST_HARNESS_H_
#define MOTIONEDIT_TESTS_SERVING_TEST_HARNESS_H_

#include <memory>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "server/scheduler.h"
#include "tests/fake_engine.h"
#include "tests/serving_test_util.h"

namespace motionedit::testing {

using Batch = std::set<std::string>;

struct Harness {
  FakeEngine* fake = nullptr;
  std::unique_ptr<server::Scheduler> scheduler;
};

inline Harness Start(server::SchedulerOptions options, engine::Limits limits = {}) {
  auto engine = std::make_unique<FakeEngine>(limits);
  Harness h;
  h.fake = engine.get();
  auto s = server::Scheduler::Create(std::move(engine), options, nullptr);
  EXPECT_TRUE(s.ok()) << s.status();
  if (s.ok()) h.scheduler = *std::move(s);
  return h;
}

// Enqueues (as `caller`, in a wire message of `wire_bytes`) and expects it
// accepted; nullptr otherwise.
inline std::shared_ptr<server::Job> Enqueue(server::Scheduler& s, engine::EditRequest r, std::string caller = "",
                                            int64_t wire_bytes = 0) {
  auto job = s.Enqueue(std::move(r), std::move(caller), wire_bytes);
  EXPECT_TRUE(job.ok()) << job.status();
  return job.ok() ? *job : nullptr;
}

}  // namespace motionedit::testing

#endif  // MOTIONEDIT_TESTS_SERVING_TEST_HARNESS_H_
