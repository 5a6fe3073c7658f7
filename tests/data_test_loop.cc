// FramesLooped (model/data/ops/ops_internal.h): a clip continued past its end
// by its own last cycle, and the same-length faster edit it makes possible on
// windows that reach the clip's end.
#include <cmath>

#include "gtest/gtest.h"
#include "model/data/actions.h"
#include "model/data/ops/edit_operator.h"
#include "model/data/ops/ops_internal.h"
#include "model/motion/features.h"
#include "model/motion/rotation.h"

namespace motionedit::data {
namespace {

using motion::Motion;

Motion Walk(double turn, uint64_t seed) {
  Rng rng(seed);
  ActionParams p = RandomParams(Action::kWalk, rng);
  p.cycles = 8;
  p.turn = turn;
  auto m = Synthesize(p, Style::Random(rng), motion::Skeleton::Default(), 30);
  EXPECT_TRUE(m.ok()) << m.status();
  return *m;
}

double Heading(const Motion& m, int f) { return motion::HeadingOf(motion::AxisAngleToMatrix(m.Rotation(f, 0))); }
double Step(const Motion& m, int f) {
  const motion::Vec3 a = m.Translation(f - 1), b = m.Translation(f);
  return std::hypot(b.x - a.x, b.y - a.y);
}
double Path(const Motion& m, int from, int to) {
  double d = 0;
  for (int f = from + 1; f < to; ++f) d += Step(m, f);
  return d;
}

// Heading change per frame, radians, over frames [from, to).
double TurnRate(const Motion& m, int from, int to) {
  double h = 0;
  for (int f = from + 1; f < to; ++f) h += std::remainder(Heading(m, f) - Heading(m, f - 1), 2 * M_PI);
  return h / (to - from - 1);
}

// The continued frames keep the clip's frames, then walk on at the clip's
// pace without a jump at the seam; a curving walk keeps curving the same way.
TEST(FramesLoopedTest, AWalkWalksOnPastTheClipsEnd) {
  for (double turn : {0.0, 1.2}) {
    const Motion walk = Walk(turn, 3);
    const int n = walk.num_frames, from = n / 2, count = n;  // n/2 frames past the end
    auto out = ops::FramesLooped(walk, from, count);
    ASSERT_TRUE(out.ok()) << out.status();
    ASSERT_EQ(out->num_frames, count);
    for (int f = 0; f < n - from; ++f) {
      ASSERT_EQ(out->Translation(f).x, walk.Translation(from + f).x);
      ASSERT_EQ(out->Rotation(f, 5).y, walk.Rotation(from + f, 5).y);
    }
    const int seam = n - from;
    // Ground speed: the continuation's matches the clip's tail.
    const double tail_speed = Path(*out, 1, seam) / (seam - 2), more_speed = Path(*out, seam, count) / (count - seam - 1);
    EXPECT_NEAR(more_speed / tail_speed, 1.0, 0.15) << "turn " << turn;
    // No jump: the step across the seam is an ordinary step.
    EXPECT_LT(Step(*out, seam), 2.0 * tail_speed + 0.005) << "turn " << turn;
    EXPECT_LT(std::abs(std::remainder(Heading(*out, seam) - Heading(*out, seam - 1), 2 * M_PI)), 3 * M_PI / 180);
    // Height stays the walk's (the pelvis bobs, it does not drift off).
    for (int f = seam; f < count; ++f) EXPECT_NEAR(out->Translation(f).z, walk.Translation(n - 1).z, 0.1);
    const double rate_clip = TurnRate(walk, 0, n), rate_more = TurnRate(*out, seam, count);
    if (turn == 0.0) {
      EXPECT_LT(std::abs(rate_more) * (count - seam), 10 * M_PI / 180);
    } else {
      EXPECT_GT(rate_more, 0.5 * rate_clip);
      EXPECT_LT(rate_more, 1.6 * rate_clip);
    }
  }
}

// A clip that never repeats (every joint bends further all the time).
Motion Ramp(int frames) {
  Motion m = Motion::Zeros(frames, 30);
  for (int f = 0; f < frames; ++f) {
    m.SetRotation(f, 0, {M_PI / 2, 0, 0});
    for (int j = 1; j < motion::kNumJoints; ++j) m.SetRotation(f, j, {0.012 * f, 0, 0});
    m.SetTranslation(f, {0, 0, 0.9});
  }
  return m;
}

TEST(FramesLoopedTest, AClipThatRepeatsNoCycleIsRefused) {
  const Motion ramp = Ramp(120);
  auto out = ops::FramesLooped(ramp, 60, 90);
  EXPECT_EQ(out.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(out.status().message().find("repeat no cycle"), std::string::npos) << out.status();
  // Inside the clip there is nothing to continue.
  auto inside = ops::FramesLooped(ramp, 10, 50);
  ASSERT_TRUE(inside.ok()) << inside.status();
  EXPECT_EQ(inside->num_frames, 50);
}

// A same-length faster edit of a window that runs to the clip's end: the walk
// goes on, covering >= 1.2x the ground in the same frames; a clip that
// repeats nothing still refuses, saying why.
TEST(FramesLoopedTest, FasterAtTheSameLengthUsesTheLoopAtTheClipsEnd) {
  const Motion walk = Walk(0.0, 5);
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    ops::OperatorInput in;
    in.clip = &walk;
    in.start = walk.num_frames / 3;  // to the end: no room for 1.4-1.9x the frames
    in.same_length_tempo = true;
    in.loop_tempo = true;
    Rng rng(seed);
    auto r = ops::ApplyOperator("faster", in, rng);
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_EQ(r->target.num_frames, r->source.num_frames);
    const int n = r->source.num_frames;
    EXPECT_GE(Path(r->target, 0, n) / Path(r->source, 0, n), 1.3);
    EXPECT_LT(std::abs(TurnRate(r->target, 0, n)) * n, 15 * M_PI / 180);
    in.loop_tempo = false;  // as before: the window refuses
    Rng again(seed);
    EXPECT_EQ(ops::ApplyOperator("faster", in, again).status().code(), absl::StatusCode::kFailedPrecondition);
  }
  const Motion ramp = Ramp(150);
  ops::OperatorInput tail;
  tail.clip = &ramp;
  tail.start = 75;
  tail.same_length_tempo = true;
  tail.loop_tempo = true;
  Rng rng(1);
  auto refused = ops::ApplyOperator("faster", tail, rng);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("same length"), std::string::npos) << refused.status();
  EXPECT_NE(refused.status().message().find("repeat no cycle"), std::string::npos) << refused.status();
}

}  // namespace
}  // namespace motionedit::data
