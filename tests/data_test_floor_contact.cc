// Floor contact and re-anchoring (model/motion/floor_contact.h), on motions of
// the generator, whose feet stand on a flat floor.
#include <algorithm>
#include <cmath>

#include "gtest/gtest.h"
#include "model/data/actions.h"
#include "model/motion/features.h"
#include "model/motion/floor_contact.h"

namespace motionedit::data {
namespace {

motion::Features Make(Action action, double jump_height = 0.0) {
  ActionParams p;
  p.action = action;
  p.cycles = 3;
  if (jump_height > 0) p.jump_height = jump_height;
  auto m = Synthesize(p, Style{}, motion::Skeleton::Default(), 30.0);
  EXPECT_TRUE(m.ok()) << m.status();
  auto f = motion::EncodeFeatures(*m, motion::Skeleton::Default());
  EXPECT_TRUE(f.ok()) << f.status();
  return *f;
}

// Root height per frame, as decoding integrates it.
std::vector<double> Heights(const motion::Features& f) {
  auto m = motion::DecodeFeatures(f);
  EXPECT_TRUE(m.ok()) << m.status();
  std::vector<double> h;
  for (int i = 0; i < m->num_frames; ++i) h.push_back(m->trans[3 * i + 2]);
  return h;
}

// The height of every frame after frame 0 changed by `per_frame` more: the
// drift a small bias of the generated height change makes.
void AddDrift(motion::Features* f, double per_frame) {
  for (int i = 1; i < f->num_frames; ++i) f->Frame(i)[motion::kTransDeltaOffset + 2] += static_cast<float>(per_frame);
}

double MaxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

TEST(FloorContactTest, WalkAndSquatStandOnOneFloorAndDriftIsRemoved) {
  for (Action action : {Action::kWalk, Action::kSquat, Action::kStand}) {
    SCOPED_TRACE(ActionName(action));
    const motion::Features clean = Make(action);
    auto contacts = motion::FindFootContacts(clean);
    ASSERT_TRUE(contacts.ok()) << contacts.status();
    // A foot is on the floor most of the time in all three.
    EXPECT_GT(contacts->num_planted(), clean.num_frames / 2);
    auto floor = motion::FloorHeight(clean);
    ASSERT_TRUE(floor.ok() && floor->has_value());
    for (int f = 0; f < clean.num_frames; ++f) {
      if (contacts->planted[f]) {
        EXPECT_NEAR(contacts->height[f], **floor, 0.03) << "frame " << f;
      }
    }
    // Already on the floor: anchoring moves it by less than a centimetre.
    motion::Features same = clean;
    auto none = motion::AnchorToFloor(&same, **floor);
    ASSERT_TRUE(none.ok());
    EXPECT_LT(*none, 0.01);
    // Drifting up 4 mm a frame (the body floats 0.4 m over 100 frames):
    // anchoring brings every frame back within 2 cm.
    motion::Features drifted = clean;
    AddDrift(&drifted, 0.004);
    ASSERT_GT(MaxAbsDiff(Heights(drifted), Heights(clean)), 0.3);
    auto shift = motion::AnchorToFloor(&drifted, **floor);
    ASSERT_TRUE(shift.ok()) << shift.status();
    EXPECT_GT(*shift, 0.3);
    EXPECT_LT(MaxAbsDiff(Heights(drifted), Heights(clean)), 0.02);
    // Only the height channel changed.
    for (int f = 0; f < clean.num_frames; ++f) {
      for (int c = 0; c < motion::kFeatureDims; ++c) {
        if (c != motion::kTransDeltaOffset + 2) {
          ASSERT_EQ(drifted.Frame(f)[c], clean.Frame(f)[c]);
        }
      }
    }
  }
}

TEST(FloorContactTest, AJumpKeepsItsHeightAboveTakeOffAndLanding) {
  const motion::Features clean = Make(Action::kJump, 0.4);
  const std::vector<double> h = Heights(clean);
  const double apex = *std::max_element(h.begin(), h.end()) - h[0];
  ASSERT_GT(apex, 0.3);
  auto floor = motion::FloorHeight(clean);
  ASSERT_TRUE(floor.ok() && floor->has_value());
  // The top of the jump is not taken for a planted foot.
  auto contacts = motion::FindFootContacts(clean);
  const int top = static_cast<int>(std::max_element(h.begin(), h.end()) - h.begin());
  EXPECT_FALSE(contacts->planted[top]);
  motion::Features same = clean;
  EXPECT_LT(*motion::AnchorToFloor(&same, **floor), 0.01);
  // Sinking 3 mm a frame: the jump comes back whole.
  motion::Features drifted = clean;
  AddDrift(&drifted, -0.003);
  ASSERT_TRUE(motion::AnchorToFloor(&drifted, **floor).ok());
  const std::vector<double> fixed = Heights(drifted);
  EXPECT_LT(MaxAbsDiff(fixed, h), 0.03);
  EXPECT_NEAR(*std::max_element(fixed.begin(), fixed.end()) - fixed[0], apex, 0.03);
}

TEST(FloorContactTest, WithoutPlantedFramesNothingChanges) {
  motion::Features one = Make(Action::kStand);
  one.num_frames = 1;
  one.data.resize(motion::kFeatureDims);
  auto floor = motion::FloorHeight(one);
  ASSERT_TRUE(floor.ok());
  EXPECT_FALSE(floor->has_value());
  const motion::Features before = one;
  auto shift = motion::AnchorToFloor(&one, 0.0);
  ASSERT_TRUE(shift.ok());
  EXPECT_EQ(*shift, 0.0);
  EXPECT_EQ(one.data, before.data);
  // Bad features are an error naming the problem, not a crash.
  motion::Features bad = Make(Action::kStand);
  bad.Frame(3)[motion::kHeadingDeltaOffset] = std::nanf("");
  EXPECT_FALSE(motion::FindFootContacts(bad).ok());
}

}  // namespace
}  // namespace motionedit::data
