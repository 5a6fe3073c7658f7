// Job: native events, coalescing progress, bounded previews, one end, and a
// notify that stops when it is removed.
#include <gtest/gtest.h>

#include "server/job.h"
#include "tests/serving_test_util.h"

namespace motionedit::testing {
namespace {

using server::Job;
using server::JobEvent;

TEST(JobTest, EventsComeInOrderAndProgressCoalesces) {
  Job job(FakeRequest("j"));
  int notified = 0;
  job.SetNotify([&] { ++notified; });
  job.PostQueued(2);
  job.PostProgress(1, 5);
  job.PostProgress(2, 5);
  job.PostProgress(3, 5);  // replaces the unsent 1 and 2
  for (int step : {1, 2, 3}) job.PostPreview(step, StillSource(4));  // only the last two are kept
  EXPECT_EQ(notified, 1 + 1 + 3 + 3);  // SetNotify's own, then one per post
  bool final = true;
  auto e = job.TakeEvent(&final);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->kind, JobEvent::Kind::kQueued);
  EXPECT_EQ(e->position, 2);
  EXPECT_FALSE(final);
  e = job.TakeEvent(&final);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->kind, JobEvent::Kind::kPreview);
  EXPECT_EQ(e->step, 2);
  e = job.TakeEvent(&final);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->step, 3);
  e = job.TakeEvent(&final);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->kind, JobEvent::Kind::kProgress);
  EXPECT_EQ(e->step, 3);
  EXPECT_EQ(e->total_steps, 5);
  EXPECT_FALSE(job.TakeEvent(&final));
  EXPECT_FALSE(job.TakeEnd());  // not finished yet

  engine::EditResult r;
  r.id = "j";
  r.steps = 5;
  job.Finish(r, 1.5);
  job.Fail(absl::InternalError("too late"));  // the first end wins
  EXPECT_TRUE(job.finished());
  e = job.TakeEvent(&final);
  ASSERT_TRUE(e);
  EXPECT_TRUE(final);
  EXPECT_EQ(e->kind, JobEvent::Kind::kResult);
  EXPECT_EQ(e->result.steps, 5);
  EXPECT_DOUBLE_EQ(e->total_seconds, 1.5);
  ASSERT_TRUE(job.TakeEnd());
  EXPECT_TRUE(job.TakeEnd()->ok());
  job.PostProgress(9, 9);  // after the end: ignored
  EXPECT_FALSE(job.TakeEvent(&final));

  job.SetNotify(nullptr);
  const int before = notified;
  job.PostQueued(0);
  EXPECT_EQ(notified, before);
}

TEST(JobTest, AnErrorEndsTheStreamWithoutFurtherEvents) {
  Job job(FakeRequest("e"));
  job.PostProgress(1, 3);
  job.Fail(absl::CancelledError("the client went away"));
  job.PostProgress(2, 3);
  bool final = false;
  EXPECT_FALSE(job.TakeEvent(&final));  // the pending progress is dropped
  ASSERT_TRUE(job.TakeEnd());
  EXPECT_EQ(job.TakeEnd()->code(), absl::StatusCode::kCancelled);
  EXPECT_FALSE(job.cancelled());
  job.Cancel();
  EXPECT_TRUE(job.cancelled());
}

}  // namespace
}  // namespace motionedit::testing
