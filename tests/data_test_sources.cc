// Triplets from a folder of motions (model/data/sources.h, `data synth
// --sources`): AMASS .npz at 60 and 120 fps with SMPL-H columns, a features
// .npy and a BVH, plus files that are not motions.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "gtest/gtest.h"
#include "model/data/actions.h"
#include "model/data/dataset.h"
#include "model/data/edits.h"
#include "model/data/free_gesture.h"
#include "model/data/ops/edit_operator.h"
#include "model/data/source_maker.h"
#include "model/data/sources.h"
#include "model/motion/features.h"
#include "model/motion/motion_file.h"
#include "model/io/npz.h"
#include "test_util.h"

namespace motionedit::data {
namespace {

using motion::Motion;
using io::NpyArray;
using io::NpzMember;
using motion::Skeleton;

Motion Generate(Action action, uint64_t seed, double fps) {
  Rng rng(seed);
  ActionParams p = RandomParams(action, rng);
  if (action == Action::kWalk) p.cycles = 8;
  auto m = Synthesize(p, Style::Random(rng), Skeleton::Default(), fps);
  EXPECT_TRUE(m.ok()) << m.status();
  return *m;
}

// An AMASS SMPL-H file: 156 pose columns (hands zero), as AMASS ships them.
void WriteSmplH(const std::string& path, const Motion& m) {
  NpyArray poses, trans;
  poses.shape = {m.num_frames, 156};
  poses.data.assign(static_cast<size_t>(m.num_frames) * 156, 0.0);
  for (int f = 0; f < m.num_frames; ++f)
    std::copy_n(&m.poses[static_cast<size_t>(f) * 66], 66, &poses.data[static_cast<size_t>(f) * 156]);
  trans.shape = {m.num_frames, 3};
  trans.data = m.trans;
  ASSERT_TRUE(io::WriteNpz(path, {NpzMember("poses", poses), NpzMember("trans", trans),
                                      NpzMember("mocap_framerate", NpyArray::Scalar(m.fps))})
                  .ok());
}

std::string MakeFolder() {
  const std::string dir = testing::MakeTempDir("sources");
  std::filesystem::create_directories(dir + "/subject1");
  WriteSmplH(dir + "/subject1/walk_120.npz", Generate(Action::kWalk, 1, 120));
  WriteSmplH(dir + "/subject1/squat_60.npz", Generate(Action::kSquat, 2, 60));
  WriteSmplH(dir + "/stand_60.npz", Generate(Action::kStand, 3, 60));
  EXPECT_TRUE(motion::WriteMotionFile(dir + "/wave.bvh", Generate(Action::kWave, 4, 30), Skeleton::Default()).ok());
  EXPECT_TRUE(motion::WriteMotionFile(dir + "/jog.npy", Generate(Action::kJog, 5, 30), Skeleton::Default()).ok());
  // AMASS keeps body shapes beside the takes: no poses, not a motion.
  NpyArray betas;
  betas.shape = {16};
  betas.data.assign(16, 0.0);
  EXPECT_TRUE(io::WriteNpz(dir + "/subject1/shape.npz", {NpzMember("betas", betas)}).ok());
  std::ofstream(dir + "/notes.txt") << "not a motion";
  return dir;
}

TEST(SourcesTest, LoadsEveryFormatAtTheDatasetRateAndSkipsWhatIsNotAMotion) {
  const std::string dir = MakeFolder();
  auto folder = LoadSourceFolder(dir, 30);
  ASSERT_TRUE(folder.ok()) << folder.status();
  std::set<std::string> names;
  for (const SourceClip& c : folder->clips) {
    names.insert(c.name);
    EXPECT_EQ(c.motion.fps, 30) << c.name;
  }
  EXPECT_EQ(names, (std::set<std::string>{"jog.npy", "stand_60.npz", "subject1/squat_60.npz",
                                          "subject1/walk_120.npz", "wave.bvh"}));
  ASSERT_EQ(folder->skipped.size(), 1u);
  EXPECT_NE(folder->skipped[0].find("subject1/shape.npz"), std::string::npos) << folder->skipped[0];
  auto missing = LoadSourceFolder(dir + "/nope", 30);
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("nope"), std::string::npos);
  const std::string empty = testing::MakeTempDir("sources-empty");
  auto none = LoadSourceFolder(empty, 30);
  EXPECT_EQ(none.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(none.status().message().find("no usable motion"), std::string::npos);
}

// Options for triplets from the test folder, without Soft-DTW targets.
SynthOptions FolderOptions(int pairs, uint64_t seed) {
  SynthOptions opt;
  opt.pairs = pairs;
  opt.seed = seed;
  opt.num_threads = 2;
  opt.compute_softdtw = false;
  return opt;
}

TEST(SourcesTest, TripletsCoverTheFamiliesWithSplitsPerClip) {
  auto folder = LoadSourceFolder(MakeFolder(), 30);
  ASSERT_TRUE(folder.ok()) << folder.status();
  SynthOptions opt = FolderOptions(57, 3);  // three per family
  auto triplets = GenerateSourceTriplets(folder->clips, opt);
  ASSERT_TRUE(triplets.ok()) << triplets.status();
  ASSERT_EQ(triplets->size(), 57u);
  std::map<std::string, std::string> split_of_clip;
  std::set<std::string> families;
  for (const Triplet& t : *triplets) {
    EXPECT_TRUE(t.has_labels);
    EXPECT_FALSE(t.info.instruction.empty());
    EXPECT_LE(t.source.num_frames, opt.max_frames);
    EXPECT_LE(t.target.num_frames, opt.max_frames);
    families.insert(t.info.family);
    auto [it, inserted] = split_of_clip.emplace(t.info.action, t.info.split);
    EXPECT_EQ(it->second, t.info.split) << "clip " << t.info.action << " is in two splits";
    auto family = EditFamilyIndex(t.info.family);
    ASSERT_TRUE(family.ok());
    const auto& list = t.info.held_out_phrasing ? AllEditFamilies()[*family].held_out_phrasings
                                                : AllEditFamilies()[*family].phrasings;
    EXPECT_LT(t.info.phrasing, static_cast<int>(list.size()));
    if (t.info.held_out_phrasing) {
      EXPECT_EQ(t.info.split, "test");
    }
  }
  // These five clips hold no kick: every other family is made from them.
  EXPECT_GE(families.size(), 15u);
  // The same seed gives the same triplets, whatever the thread count.
  opt.num_threads = 1;
  auto again = GenerateSourceTriplets(folder->clips, opt);
  ASSERT_TRUE(again.ok());
  for (size_t i = 0; i < triplets->size(); ++i) {
    EXPECT_EQ((*again)[i].info.instruction, (*triplets)[i].info.instruction);
    EXPECT_EQ((*again)[i].target.data, (*triplets)[i].target.data);
  }
}

// same_length_tempo: every faster/slower triplet keeps the source's length,
// the generator's share included (its retimed tempo samples are replaced).
TEST(SourcesTest, SameLengthTempoKeepsEveryTempoEditsLength) {
  auto folder = LoadSourceFolder(MakeFolder(), 30);
  ASSERT_TRUE(folder.ok()) << folder.status();
  SynthOptions opt = FolderOptions(76, 4);
  opt.generator_share = 0.5;
  int tempo = 0, retimed_before = 0;
  for (bool same : {false, true}) {
    opt.same_length_tempo = same;
    auto triplets = GenerateSourceTriplets(folder->clips, opt);
    ASSERT_TRUE(triplets.ok()) << triplets.status();
    for (const Triplet& t : *triplets) {
      if (t.info.family != "faster" && t.info.family != "slower") continue;
      if (!same) {
        retimed_before += t.target.num_frames != t.source.num_frames;
        continue;
      }
      ++tempo;
      EXPECT_EQ(t.target.num_frames, t.source.num_frames) << t.info.family << " " << t.info.action;
    }
  }
  EXPECT_GT(retimed_before, 0) << "without the switch some tempo edits change the length";
  EXPECT_GE(tempo, 4);
}

// loop_tempo: faster edits no longer refuse windows near their clip's end,
// so their sources are as long as other families' (they were shorter).
TEST(SourcesTest, LoopTempoLetsFasterEditsHaveLongSources) {
  auto folder = LoadSourceFolder(MakeFolder(), 30);
  ASSERT_TRUE(folder.ok()) << folder.status();
  SynthOptions opt = FolderOptions(190, 4);
  opt.same_length_tempo = true;
  double mean_frames[2] = {0, 0};
  for (bool loop : {false, true}) {
    opt.loop_tempo = loop;
    auto triplets = GenerateSourceTriplets(folder->clips, opt);
    ASSERT_TRUE(triplets.ok()) << triplets.status();
    int count = 0;
    for (const Triplet& t : *triplets) {
      if (t.info.family != "faster") continue;
      EXPECT_EQ(t.target.num_frames, t.source.num_frames);
      mean_frames[loop] += t.source.num_frames;
      ++count;
    }
    ASSERT_GE(count, 5);
    mean_frames[loop] /= count;
  }
  EXPECT_GT(mean_frames[1], 1.15 * mean_frames[0]) << "faster sources: " << mean_frames[0] << " frames without the loop, "
                                                    << mean_frames[1] << " with it";
}

// side_pairs: each arm edit is followed by its other side's, from the same
// source and worded alike but for the side; every other triplet is as made
// without the option.
TEST(SourcesTest, SidePairsFollowTheirTripletAndLeaveTheRestAsIs) {
  auto folder = LoadSourceFolder(MakeFolder(), 30);
  ASSERT_TRUE(folder.ok()) << folder.status();
  SynthOptions opt = FolderOptions(76, 5);
  auto plain = GenerateSourceTriplets(folder->clips, opt);
  ASSERT_TRUE(plain.ok()) << plain.status();
  opt.side_pairs = 1.0;
  auto paired = GenerateSourceTriplets(folder->clips, opt);
  ASSERT_TRUE(paired.ok()) << paired.status();
  std::map<std::string, const Triplet*> plain_by_id;
  for (const Triplet& t : *plain) plain_by_id[t.info.id] = &t;
  auto swap_sides = [](std::string s) {
    for (auto [from, to] : {std::pair{"left", "\x01"}, {"right", "left"}, {"\x01", "right"}})
      for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + std::strlen(to)))
        s.replace(at, std::strlen(from), to);
    return s;
  };
  int pairs = 0, kept = 0;
  for (size_t i = 0; i < paired->size(); ++i) {
    const Triplet& t = (*paired)[i];
    const bool arm = t.info.family == "raise_arm" || t.info.family == "lower_arm";
    if (t.info.id.size() > 5 && t.info.id.substr(t.info.id.size() - 5) == "-pair") {
      ASSERT_GT(i, 0u);
      const Triplet& first = (*paired)[i - 1];
      EXPECT_EQ(t.info.id, first.info.id + "-pair");
      EXPECT_EQ(t.info.family, first.info.family);
      EXPECT_EQ(t.info.split, first.info.split);
      EXPECT_EQ(t.info.phrasing, first.info.phrasing);
      EXPECT_EQ(t.info.held_out_phrasing, first.info.held_out_phrasing);
      EXPECT_EQ(t.source.data, first.source.data) << t.info.id << ": one source for both sides";
      EXPECT_NE(t.target.data, first.target.data);
      EXPECT_NE(t.info.instruction, first.info.instruction);
      EXPECT_EQ(swap_sides(t.info.instruction), first.info.instruction) << "only the side differs";
      ++pairs;
      continue;
    }
    ASSERT_EQ(plain_by_id.count(t.info.id), 1u) << t.info.id;
    const Triplet& before = *plain_by_id[t.info.id];
    // An arm family whose pair applies nowhere moves on to the next family.
    if (arm || before.info.family == "raise_arm" || before.info.family == "lower_arm") continue;
    EXPECT_EQ(t.info.instruction, before.info.instruction) << t.info.id;
    EXPECT_EQ(t.target.data, before.target.data) << t.info.id;
    ++kept;
  }
  EXPECT_GE(pairs, 4) << "a standing clip allows both arms' raise";
  EXPECT_EQ(paired->size(), plain->size() + pairs);
  EXPECT_GT(kept, 50);
  opt.side_pairs = 1.5;
  auto bad = GenerateSourceTriplets(folder->clips, opt);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("--side_pairs"), std::string::npos) << bad.status();
}

// contrast_pairs: an edit with an opposite is followed by that opposite on
// the same source; edits without one are as made without the option.
TEST(SourcesTest, ContrastPairsFollowTheirTripletWithTheOppositeEdit) {
  auto folder = LoadSourceFolder(MakeFolder(), 30);
  ASSERT_TRUE(folder.ok()) << folder.status();
  SynthOptions opt = FolderOptions(76, 6);
  auto plain = GenerateSourceTriplets(folder->clips, opt);
  ASSERT_TRUE(plain.ok()) << plain.status();
  opt.contrast_pairs = 1.0;
  auto paired = GenerateSourceTriplets(folder->clips, opt);
  ASSERT_TRUE(paired.ok()) << paired.status();
  std::map<std::string, const Triplet*> plain_by_id;
  for (const Triplet& t : *plain) plain_by_id[t.info.id] = &t;
  std::set<std::string> contrasted;
  int pairs = 0, kept = 0;
  for (size_t i = 0; i < paired->size(); ++i) {
    const Triplet& t = (*paired)[i];
    const std::string suffix = "-contrast";
    if (t.info.id.size() > suffix.size() && t.info.id.substr(t.info.id.size() - suffix.size()) == suffix) {
      ASSERT_GT(i, 0u);
      const Triplet& first = (*paired)[i - 1];
      EXPECT_EQ(t.info.id, first.info.id + suffix);
      EXPECT_EQ(t.info.family, ops::ContrastFamily(first.info.family)) << first.info.family;
      EXPECT_EQ(t.info.split, first.info.split);
      EXPECT_EQ(t.info.action, first.info.action);
      EXPECT_EQ(t.source.data, first.source.data) << t.info.id << ": one source for both edits";
      EXPECT_NE(t.target.data, first.target.data);
      contrasted.insert(first.info.family);
      ++pairs;
      continue;
    }
    ASSERT_EQ(plain_by_id.count(t.info.id), 1u) << t.info.id;
    const Triplet& before = *plain_by_id[t.info.id];
    if (!ops::ContrastFamily(t.info.family).empty() || !ops::ContrastFamily(before.info.family).empty()) continue;
    EXPECT_EQ(t.info.instruction, before.info.instruction) << t.info.id;
    EXPECT_EQ(t.target.data, before.target.data) << t.info.id;
    ++kept;
  }
  EXPECT_EQ(paired->size(), plain->size() + pairs);
  EXPECT_GE(contrasted.size(), 6u) << "most families with an opposite get their pair";
  EXPECT_GT(kept, 20);
  opt.contrast_pairs = -0.5;
  auto bad = GenerateSourceTriplets(folder->clips, opt);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("--contrast_pairs"), std::string::npos) << bad.status();
}

// whole_clips: every operator triplet's window is its whole clip; without
// the option windows are shorter draws.
TEST(SourcesTest, WholeClipsWindowsAreTheWholeClip) {
  auto folder = LoadSourceFolder(MakeFolder(), 30);
  ASSERT_TRUE(folder.ok()) << folder.status();
  std::map<std::string, int> clip_frames;
  for (const SourceClip& c : folder->clips) clip_frames[c.name] = c.motion.num_frames;
  SynthOptions opt = FolderOptions(38, 8);
  auto count_whole = [&](const std::vector<Triplet>& triplets) {
    int whole = 0;
    for (const Triplet& t : triplets) {
      EXPECT_EQ(clip_frames.count(t.info.action), 1u) << t.info.action;
      whole += t.source.num_frames == std::min(opt.max_frames, clip_frames[t.info.action]);
    }
    return whole;
  };
  auto plain = GenerateSourceTriplets(folder->clips, opt);
  ASSERT_TRUE(plain.ok()) << plain.status();
  opt.whole_clips = 1.0;
  auto whole = GenerateSourceTriplets(folder->clips, opt);
  ASSERT_TRUE(whole.ok()) << whole.status();
  ASSERT_EQ(whole->size(), 38u);
  EXPECT_EQ(count_whole(*whole), 38);
  EXPECT_LT(count_whole(*plain), 19) << "drawn windows are mostly shorter than their clip";
  opt.whole_clips = 2;
  auto bad = GenerateSourceTriplets(folder->clips, opt);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("--whole_clips"), std::string::npos) << bad.status();
}

TEST(SourcesTest, DataSynthSourcesWritesADataset) {
  const std::string dir = MakeFolder();
  const std::string out = testing::MakeTempDir("sources-out") + "/ds";
  std::string log;
  ASSERT_EQ(testing::RunCommand(testing::BinaryPath("motionedit-train") + " data synth --sources " + dir + " --out " +
                                    out + " --pairs 19 --seed 2 --progress=false",
                                &log),
            0)
      << log;
  EXPECT_NE(log.find("5 clips"), std::string::npos) << log;
  EXPECT_NE(log.find("skipped subject1/shape.npz"), std::string::npos) << log;
  auto ds = Dataset::Load(out);
  ASSERT_TRUE(ds.ok()) << ds.status();
  EXPECT_EQ(ds->size(), 19u);
  EXPECT_EQ(ds->meta().origin, "sources");
  EXPECT_TRUE(ds->has_softdtw());
  // The generator's variety flags do not apply to a folder: said, not ignored.
  ASSERT_EQ(testing::RunCommand(testing::BinaryPath("motionedit-train") + " data synth --sources " + dir + " --out " +
                                    out + "2 --pairs 4 --pose_variety 0.5",
                                &log),
            2)
      << log;
  EXPECT_NE(log.find("--pose_variety"), std::string::npos) << log;
  ASSERT_EQ(testing::RunCommand(testing::BinaryPath("motionedit-train") + " data synth --out " + out +
                                    "3 --pairs 4 --side_pairs 0.5",
                                &log),
            2)
      << log;
  EXPECT_NE(log.find("--side_pairs"), std::string::npos) << log;
  // A share out of [0, 1] is named before any folder is read (this one does not exist).
  for (const char* flag : {"--side_pairs 2", "--contrast_pairs -1", "--whole_clips 1.5", "--generator_share 3"}) {
    ASSERT_EQ(testing::RunCommand(testing::BinaryPath("motionedit-train") + " data synth --sources " + dir +
                                      "/absent --out " + out + "5 --pairs 4 " + flag,
                                  &log),
              2)
        << flag << ": " << log;
    EXPECT_NE(log.find(std::string(flag).substr(0, std::string(flag).find(' '))), std::string::npos) << log;
    EXPECT_NE(log.find("between 0 and 1"), std::string::npos) << log;
  }
  ASSERT_EQ(testing::RunCommand(testing::BinaryPath("motionedit-train") + " data synth --sources " + dir + " --out " +
                                    out + "4 --pairs 19 --seed 2 --side_pairs 1 --progress=false",
                                &log),
            0)
      << log;
  auto ds4 = Dataset::Load(out + "4");
  ASSERT_TRUE(ds4.ok()) << ds4.status();
  EXPECT_EQ(ds4->meta().side_pairs, 1.0);
  EXPECT_GT(ds4->size(), 19u) << "the arm edits' other sides are added";
}

}  // namespace
}  // namespace motionedit::data

namespace motionedit::data {
namespace {

TEST(SourceMakerTest, ClipsAreValidVariedAndDeterministic) {
  int layered = 0, mirrored = 0;
  for (int i = 0; i < 40; ++i) {
    auto a = MakeSourceClip(7, i, 30, 300);
    ASSERT_TRUE(a.ok()) << a.status();
    EXPECT_TRUE(motion::ValidateMotion(a->motion).ok());
    EXPECT_LE(a->motion.num_frames, 300);
    EXPECT_GE(a->motion.num_frames, 30);
    layered += a->name.find('+') != std::string::npos;
    mirrored += a->name.find("-mirrored") != std::string::npos;
    auto b = MakeSourceClip(7, i, 30, 300);
    ASSERT_TRUE(b.ok());
    EXPECT_EQ(a->name, b->name);
    EXPECT_EQ(a->motion.poses, b->motion.poses);
  }
  EXPECT_GE(layered, 5);
  EXPECT_GE(mirrored, 10);
  // Resting angles: no clip keeps the generator's neck at exactly its pose.
  auto c = MakeSourceClip(7, 0, 30, 300), d = MakeSourceClip(8, 0, 30, 300);
  ASSERT_TRUE(c.ok() && d.ok());
  EXPECT_NE(c->motion.poses, d->motion.poses);
}

// Free arms: the gestured arm leaves the action, within the anatomical
// ranges and smoothly; every other joint, the path and every clip that does
// not draw a gesture stay exactly as without them.
TEST(SourceMakerTest, FreeArmsGestureWithinTheRangesAndLeaveTheRestAsIs) {
  constexpr int kLeftArm[] = {13, 16, 18, 20}, kRightArm[] = {14, 17, 19, 21};
  int free = 0, kept = 0;
  for (int i = 0; i < 30; ++i) {
    auto plain = MakeSourceClip(7, i, 30, 300);
    auto all = MakeSourceClip(7, i, 30, 300, {.free_arms = 1.0});
    auto half = MakeSourceClip(7, i, 30, 300, {.free_arms = 0.5});
    ASSERT_TRUE(plain.ok() && all.ok() && half.ok());
    EXPECT_EQ(plain->name.find("free_arms"), std::string::npos);
    ASSERT_NE(all->name.find("+free_arms"), std::string::npos) << all->name;
    EXPECT_TRUE(motion::ValidateMotion(all->motion).ok());
    if (half->name.find("free_arms") == std::string::npos) {
      EXPECT_EQ(half->motion.poses, plain->motion.poses) << half->name;
      ++kept;
    }
    const motion::Motion &a = all->motion, &p = plain->motion;
    ASSERT_EQ(a.num_frames, p.num_frames);
    int moved_arms = 0;
    bool gestured[2] = {false, false};
    for (int side = 0; side < 2; ++side) {
      const int* arm = side == 0 ? kLeftArm : kRightArm;
      for (int f = 0; f < a.num_frames; ++f)
        for (int k = 0; k < 4; ++k) gestured[side] |= (a.Rotation(f, arm[k]) - p.Rotation(f, arm[k])).Norm() > 1e-6;
      moved_arms += gestured[side];
    }
    EXPECT_GE(moved_arms, 1) << all->name;
    for (int f = 0; f < a.num_frames; ++f) {
      EXPECT_LT((a.Translation(f) - p.Translation(f)).Norm(), 1e-9);
      for (int j = 0; j < motion::kNumJoints; ++j) {
        const bool arm = (j >= 13 && j != 15);
        if (!arm) {
          EXPECT_LT((a.Rotation(f, j) - p.Rotation(f, j)).Norm(), 1e-9) << "joint " << j;
        }
      }
      for (int side = 0; side < 2; ++side) {
        if (!gestured[side]) continue;
        EXPECT_LE(a.Rotation(f, side == 0 ? 18 : 19).Norm(), kFreeMaxElbow + 0.02) << all->name;
        if (f == 0) continue;
        const int shoulder = side == 0 ? 16 : 17;
        const motion::Quat q0 = motion::AxisAngleToQuat(a.Rotation(f - 1, shoulder));
        const motion::Quat q1 = motion::AxisAngleToQuat(a.Rotation(f, shoulder));
        const double dot = std::abs(q0.w * q1.w + q0.x * q1.x + q0.y * q1.y + q0.z * q1.z);
        EXPECT_LT(2 * std::acos(std::min(1.0, dot)), 0.4) << all->name << " frame " << f;  // < 12 rad/s
      }
    }
    free += moved_arms;
  }
  EXPECT_GE(kept, 5);
  EXPECT_GE(free, 35);  // both arms in about a third of the clips
  EXPECT_FALSE(MakeSourceClip(7, 0, 30, 300, {.free_arms = 1.5}).ok());
}

// Joint variety: every limb joint is turned off its axes by an offset in its
// own frame, within the stated ranges (the rest and, on the arms, a drift of
// up to half of it), constant over the clip on the legs and drifting on the
// arms; the path, the other joints and every other draw stay as they were.
TEST(SourceMakerTest, JointVarietyCarriesLimbJointsOffTheirAxes) {
  constexpr double kDeg = M_PI / 180;
  const std::map<int, std::array<double, 3>> kRange = {
      {1, {5, 15, 5}},    {2, {5, 15, 5}},    {4, {3, 8, 3}},     {5, {3, 8, 3}},     {7, {8, 10, 8}},
      {8, {8, 10, 8}},    {10, {10, 10, 10}}, {11, {10, 10, 10}}, {16, {15, 10, 10}}, {17, {15, 10, 10}},
      {18, {40, 10, 15}}, {19, {40, 10, 15}}, {20, {20, 20, 25}}, {21, {20, 20, 25}}};
  double widest_twist = 0;
  for (int i = 0; i < 20; ++i) {
    auto plain = MakeSourceClip(7, i, 30, 300);
    auto varied = MakeSourceClip(7, i, 30, 300, {.joint_rest = 1.0});
    ASSERT_TRUE(plain.ok() && varied.ok());
    EXPECT_EQ(varied->name, plain->name);
    EXPECT_TRUE(motion::ValidateMotion(varied->motion).ok());
    const motion::Motion &p = plain->motion, &v = varied->motion;
    ASSERT_EQ(v.num_frames, p.num_frames);
    for (int j = 0; j < motion::kNumJoints; ++j) {
      const auto range = kRange.find(j);
      double spread = 0;  // how far the offset moves within the clip
      motion::Vec3 first;
      for (int f = 0; f < v.num_frames; ++f) {
        if (j == 0) {
          EXPECT_LT((v.Translation(f) - p.Translation(f)).Norm(), 1e-9);
        }
        const motion::Vec3 offset = motion::MatrixToAxisAngle(
            motion::AxisAngleToMatrix(p.Rotation(f, j)).Transpose() * motion::AxisAngleToMatrix(v.Rotation(f, j)));
        if (range == kRange.end()) {
          EXPECT_LT(offset.Norm(), 1e-9) << "joint " << j;
          continue;
        }
        const double axis[3] = {offset.x, offset.y, offset.z};
        for (int a = 0; a < 3; ++a) EXPECT_LE(std::abs(axis[a]), 1.5 * range->second[a] * kDeg + 1e-6) << "joint " << j;
        if (j >= 18 && j <= 19) widest_twist = std::max(widest_twist, std::abs(offset.x));
        if (f == 0) first = offset;
        spread = std::max(spread, (offset - first).Norm());
      }
      if (range == kRange.end()) continue;
      if (j < 16) {
        EXPECT_LT(spread, 1e-9) << "joint " << j << " drifts";
      } else {
        EXPECT_GT(spread, 1e-3) << "joint " << j << " holds still";
      }
    }
  }
  EXPECT_GT(widest_twist, 20 * kDeg);  // the forearm twist reaches well off the hinge
  // It has a stream of its own: with free arms too, the joints it leaves are the free-arm clip's.
  auto both = MakeSourceClip(7, 3, 30, 300, {.free_arms = 1.0, .joint_rest = 1.0});
  auto free = MakeSourceClip(7, 3, 30, 300, {.free_arms = 1.0});
  ASSERT_TRUE(both.ok() && free.ok());
  EXPECT_EQ(both->name, free->name);
  EXPECT_NE(both->motion.poses, free->motion.poses);
  for (int f = 0; f < free->motion.num_frames; ++f)
    for (int j : {0, 3, 6, 9, 12, 13, 14, 15})
      EXPECT_EQ((both->motion.Rotation(f, j) - free->motion.Rotation(f, j)).Norm(), 0.0) << "joint " << j;
  EXPECT_FALSE(MakeSourceClip(7, 0, 30, 300, {.joint_rest = 1.5}).ok());
  EXPECT_FALSE(MakeSourceClip(7, 0, 30, 300, {.joint_rest = -0.1}).ok());
}

TEST(SourceMakerTest, DataSourcesWritesClipsThatSynthReads) {
  const std::string dir = testing::MakeTempDir("made-sources") + "/clips";
  const std::string tool = testing::BinaryPath("motionedit-train");
  std::string log;
  ASSERT_EQ(testing::RunCommand(tool + " data sources --out " + dir + " --clips 12 --seed 3", &log), 0) << log;
  auto folder = LoadSourceFolder(dir, 30);
  ASSERT_TRUE(folder.ok()) << folder.status();
  EXPECT_EQ(folder->clips.size(), 12u);
  // Half the triplets from the generator (its sample i, split included), half by the operators.
  const std::string out = testing::MakeTempDir("made-sources-out") + "/ds";
  ASSERT_EQ(testing::RunCommand(tool + " data synth --sources " + dir + " --out " + out +
                                    " --pairs 24 --seed 5 --generator_share 0.5 --pose_variety 1 --progress=false",
                                &log),
            0)
      << log;
  auto ds = Dataset::Load(out);
  ASSERT_TRUE(ds.ok()) << ds.status();
  EXPECT_EQ(ds->meta().origin, "sources+synthetic");
  EXPECT_DOUBLE_EQ(ds->meta().generator_share, 0.5);  // the manifest records how it was made
  EXPECT_FALSE(ds->meta().same_length_tempo);
  EXPECT_FALSE(ds->meta().loop_tempo);
  EXPECT_FALSE(ds->meta().lower_to_hang);
  EXPECT_EQ(ds->meta().sources, dir);
  int generated = 0;
  SynthOptions plain;
  plain.seed = 5;
  plain.pose_variety = 1;
  for (size_t i = 0; i < ds->size(); ++i) {
    const SampleInfo& s = ds->info(i);
    if (s.id.rfind("synth-", 0) != 0) {
      EXPECT_EQ(s.id.rfind("src-", 0), 0u) << s.id;
      continue;
    }
    ++generated;
    auto t = GenerateTriplet(plain, static_cast<int>(i));
    ASSERT_TRUE(t.ok());
    EXPECT_EQ(s.instruction, t->info.instruction);
    EXPECT_EQ(s.split, t->info.split);
  }
  EXPECT_GT(generated, 4);
  EXPECT_LT(generated, 20);
  // The switches of source triplets without --sources: a usage error, not ignored.
  for (const std::string flag : {"--generator_share 0.5", "--same_length_tempo", "--loop_tempo", "--lower_to_hang"}) {
    EXPECT_EQ(testing::RunCommand(tool + " data synth --out " + out + "3 --pairs 4 --seed 1 " + flag, &log), 2) << flag;
    EXPECT_NE(log.find("--sources"), std::string::npos) << log;
  }
  // --loop_tempo continues clips for same-length tempo edits only.
  EXPECT_EQ(testing::RunCommand(tool + " data synth --sources " + dir + " --out " + out + "4 --pairs 4 --seed 1 --loop_tempo",
                                &log),
            2);
  EXPECT_NE(log.find("needs --same_length_tempo"), std::string::npos) << log;
  ASSERT_EQ(testing::RunCommand(tool + " data synth --sources " + dir + " --out " + out +
                                    "5 --pairs 8 --seed 1 --same_length_tempo --loop_tempo --lower_to_hang --progress=false",
                                &log),
            0)
      << log;
  auto looped = Dataset::Load(out + "5");
  ASSERT_TRUE(looped.ok()) << looped.status();
  EXPECT_TRUE(looped->meta().same_length_tempo);
  EXPECT_TRUE(looped->meta().loop_tempo);
  EXPECT_TRUE(looped->meta().lower_to_hang);
  ASSERT_EQ(testing::RunCommand(tool + " data sources --out " + dir + "2 --clips 0", &log), 1) << log;
  EXPECT_NE(log.find("--clips"), std::string::npos) << log;
}

}  // namespace
}  // namespace motionedit::data
