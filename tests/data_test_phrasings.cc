// Extra training phrasings (edits.h ReadExtraPhrasings): the shipped blind
// file reads and fills, draws use it for training wordings only, and a
// dataset without it is drawn exactly as before.
#include <fstream>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "absl/strings/ascii.h"
#include "model/data/actions.h"
#include "model/data/edits.h"
#include "model/data/synth.h"
#include "tests/test_util.h"

namespace motionedit::data {
namespace {

using ::testing::HasSubstr;

const std::string kBlind = std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/data/phrasings_blind_s19.json";

TEST(ExtraPhrasingsTest, TheBlindFileCoversEveryFamilyAndFills) {
  auto extra = ReadExtraPhrasings(kBlind);
  ASSERT_TRUE(extra.ok()) << extra.status();
  EXPECT_EQ(extra->size(), AllEditFamilies().size());
  for (size_t f = 0; f < AllEditFamilies().size(); ++f) {
    const EditFamily& fam = AllEditFamilies()[f];
    ASSERT_TRUE(extra->count(fam.name)) << fam.name;
    EXPECT_GE(extra->at(fam.name).size(), 20u) << fam.name;
    int from_extra = 0;
    for (uint64_t k = 0; k < 300; ++k) {
      Rng rng = Rng::For(11, 5, k);
      const EditInstance e = MakeEdit(static_cast<int>(f), false, rng, &*extra);
      EXPECT_EQ(e.instruction.find('{'), std::string::npos) << fam.name << ": " << e.instruction;
      from_extra += e.phrasing >= static_cast<int>(fam.phrasings.size());
    }
    EXPECT_GT(from_extra, 0) << fam.name << ": no training wording came from the extras";
  }
}

// "{noun}" / "{ing}" name the source's action: the generator's, a `data
// sources` clip's (its first action), or "motion" / "moving" for anything else.
TEST(ExtraPhrasingsTest, TemplatesNameTheActionTheyEdit) {
  EXPECT_EQ(WordsForAction("walk").noun, "walk");
  EXPECT_EQ(WordsForAction("side_step").ing, "stepping sideways");
  EXPECT_EQ(WordsForAction("00334-squat+punch-mirrored.npz").noun, "squat");
  EXPECT_EQ(WordsForAction("01520-walk+wave.npz").ing, "walking");
  EXPECT_EQ(WordsForAction("00012-arm_circles-mirrored.npz").noun, "arm circles");
  EXPECT_EQ(WordsForAction("studio_take_03.npz").noun, "motion");
  EXPECT_EQ(WordsForAction("").ing, "moving");
  const ExtraPhrasings extra = {{"slower", {"slow the {noun} down"}}, {"keep_arms_still", {"arms still while {ing}"}}};
  const int slower = *EditFamilyIndex("slower"), keep = *EditFamilyIndex("keep_arms_still");
  const int table = static_cast<int>(AllEditFamilies()[slower].phrasings.size());
  int named = 0;
  for (uint64_t k = 0; k < 200; ++k) {
    Rng a = Rng::For(3, 1, k), b = Rng::For(3, 1, k), c = Rng::For(3, 1, k);
    int phrasing = 0;
    const std::string jog = PhraseEdit(slower, false, Side::kLeft, "arm", a, &extra, &phrasing, "00007-jog.npz");
    const std::string take = PhraseEdit(slower, false, Side::kLeft, "arm", b, &extra, nullptr, "take.npz");
    const std::string plain = PhraseEdit(slower, false, Side::kLeft, "arm", c, &extra, nullptr);
    EXPECT_EQ(jog.find('{'), std::string::npos) << jog;
    if (phrasing != table) {
      EXPECT_EQ(jog, take);  // a table phrasing does not name the action
      continue;
    }
    ++named;
    EXPECT_THAT(absl::AsciiStrToLower(jog), HasSubstr("slow the jog down"));
    EXPECT_THAT(absl::AsciiStrToLower(take), HasSubstr("slow the motion down"));
    EXPECT_EQ(take, plain);
  }
  EXPECT_GT(named, 0);
  // The generator's edits name their action too.
  bool walking = false;
  for (uint64_t k = 0; k < 3000 && !walking; ++k) {
    Rng rng = Rng::For(5, 2, k);
    const EditInstance e = MakeEdit(keep, false, rng, &extra);
    const std::string expected = std::string("while ") + WordsForAction(ActionName(e.source.action)).ing;
    if (e.phrasing == static_cast<int>(AllEditFamilies()[keep].phrasings.size())) {
      EXPECT_THAT(absl::AsciiStrToLower(e.instruction), HasSubstr(expected));
      walking |= e.source.action == Action::kWalk;
    }
  }
  EXPECT_TRUE(walking);
}

TEST(ExtraPhrasingsTest, HeldOutWordingsAndDrawsWithoutExtrasAreUnchanged) {
  auto extra = ReadExtraPhrasings(kBlind);
  ASSERT_TRUE(extra.ok()) << extra.status();
  const int f = *EditFamilyIndex("raise_arm");
  for (uint64_t k = 0; k < 100; ++k) {
    Rng a = Rng::For(2, 9, k), b = Rng::For(2, 9, k), c = Rng::For(2, 9, k);
    const EditInstance held = MakeEdit(f, /*use_held_out=*/true, a, &*extra);
    const EditInstance plain = MakeEdit(f, true, b);
    EXPECT_EQ(held.instruction, plain.instruction);  // the test split's wordings stay the table's
    const EditInstance none = MakeEdit(f, false, c, nullptr);
    Rng d = Rng::For(2, 9, k);
    EXPECT_EQ(none.instruction, MakeEdit(f, false, d).instruction);
  }
}

TEST(ExtraPhrasingsTest, ASynthesizedDatasetUsesThem) {
  auto extra = ReadExtraPhrasings(kBlind);
  ASSERT_TRUE(extra.ok()) << extra.status();
  SynthOptions o;
  o.pairs = 60;
  o.seed = 4;
  o.compute_softdtw = false;
  o.held_out_share = 0;
  o.num_threads = 1;
  o.extra_phrasings = &*extra;
  auto with = GenerateTriplets(o);
  ASSERT_TRUE(with.ok()) << with.status();
  o.extra_phrasings = nullptr;
  auto without = GenerateTriplets(o);
  ASSERT_TRUE(without.ok()) << without.status();
  int from_extra = 0, differ = 0;
  for (size_t i = 0; i < with->size(); ++i) {
    const SampleInfo& w = (*with)[i].info;
    const int family = *EditFamilyIndex(w.family);
    from_extra += w.phrasing >= static_cast<int>(AllEditFamilies()[family].phrasings.size());
    differ += w.instruction != (*without)[i].info.instruction;
  }
  EXPECT_GT(from_extra, 0);
  EXPECT_GT(differ, 0);
}

TEST(ExtraPhrasingsTest, WordingsThatLeakAHeldOutOneAreDropped) {
  const std::string dir = testing::MakeTempDir("extra_phrasings_leak");
  const std::string held = AllEditFamilies()[0].held_out_phrasings[0];
  std::ofstream(dir + "/leak.json") << "{\"faster\": [\"go faster now\", \"" << held << " please\"]}";
  std::vector<std::string> dropped;
  auto extra = ReadExtraPhrasings(dir + "/leak.json", &dropped);
  ASSERT_TRUE(extra.ok()) << extra.status();
  EXPECT_EQ(extra->at("faster"), std::vector<std::string>({"go faster now"}));
  ASSERT_EQ(dropped.size(), 1u);
  EXPECT_THAT(dropped[0], HasSubstr(held));
}

TEST(ExtraPhrasingsTest, BadFilesAreErrorsNamingTheProblem) {
  const std::string dir = testing::MakeTempDir("extra_phrasings");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  auto unknown = ReadExtraPhrasings(write("unknown.json", R"({"fly_higher": ["flap harder"]})"));
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(std::string(unknown.status().message()), HasSubstr("unknown edit family 'fly_higher'"));
  auto number = ReadExtraPhrasings(write("number.json", R"({"faster": ["go", 3]})"));
  ASSERT_FALSE(number.ok());
  EXPECT_THAT(std::string(number.status().message()), HasSubstr("'faster'"));
  auto empty = ReadExtraPhrasings(write("empty.json", R"({"faster": [""]})"));
  EXPECT_FALSE(empty.ok());
  auto list = ReadExtraPhrasings(write("list.json", R"(["faster"])"));
  EXPECT_FALSE(list.ok());
  auto broken = ReadExtraPhrasings(write("broken.json", "{"));
  EXPECT_FALSE(broken.ok());
  auto missing = ReadExtraPhrasings(dir + "/none.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(std::string(missing.status().message()), HasSubstr("none.json"));
}

}  // namespace
}  // namespace motionedit::data
