// Probes (model/eval/probe.h, probe_judge.h): the judge on edits with a known
// answer (the edit operators' targets, and edits that ignore the
// instruction), the probe set's cases, and probe runs through the engine.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "model/data/actions.h"
#include "model/data/ops/edit_operator.h"
#include "model/data/ops/posed.h"
#include "model/eval/probe.h"
#include "model/motion/features.h"
#include "model/motion/motion_file.h"
#include "model/io/npz.h"
#include "model/motion/resample.h"
#include "model/motion/rotation.h"
#include "model/nn/checkpoint.h"
#include "tests/test_util.h"
#include "tests/tiny_checkpoint.h"

namespace motionedit::eval {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using I = ProbeIntent;

const std::string kProbes = std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/probes";

motion::Motion Generate(data::Action action, uint64_t seed, void (*tweak)(data::ActionParams&) = nullptr) {
  data::Rng rng(seed);
  data::ActionParams p = data::RandomParams(action, rng);
  if (tweak) tweak(p);
  auto m = data::Synthesize(p, data::Style::Random(rng), motion::Skeleton::Default(), 30);
  EXPECT_TRUE(m.ok()) << m.status();
  return *m;
}

data::ops::OperatorResult Operate(const std::string& family, const motion::Motion& clip, uint64_t seed) {
  data::ops::OperatorInput in;
  in.clip = &clip;
  data::Rng rng(seed);
  auto r = data::ops::ApplyOperator(family, in, rng);
  EXPECT_TRUE(r.ok()) << family << ": " << r.status();
  return *r;
}

bool Passes(I intent, int side, const motion::Motion& s, const motion::Motion& e) {
  auto j = JudgeEdit(intent, side, s, e);
  EXPECT_TRUE(j.ok()) << j.status();
  return j.ok() && j->pass;
}

// An edit made as asked passes its check; the contrasting check and an edit
// that changed nothing do not.
TEST(ProbeJudgeTest, EditsAsAskedPassAndContrastsAndNoChangeFail) {
  struct Case {
    const char* family;
    data::Action action;
    I intent, contrast;
  };
  const Case cases[] = {
      {"faster", data::Action::kWalk, I::kFaster, I::kSlower},
      {"slower", data::Action::kWalk, I::kSlower, I::kFaster},
      {"bigger_steps", data::Action::kWalk, I::kBiggerSteps, I::kSmallerSteps},
      {"smaller_steps", data::Action::kWalk, I::kSmallerSteps, I::kBiggerSteps},
      {"turn_left", data::Action::kWalk, I::kTurnLeft, I::kTurnRight},
      {"turn_right", data::Action::kWalk, I::kTurnRight, I::kTurnLeft},
      {"squat_deeper", data::Action::kSquat, I::kSquatDeeper, I::kSquatShallower},
      {"squat_shallower", data::Action::kSquat, I::kSquatShallower, I::kSquatDeeper},
      {"lean_forward", data::Action::kStand, I::kLeanForward, I::kLeanForward},
      {"keep_arms_still", data::Action::kWalk, I::kKeepArmsStill, I::kKeepArmsStill},
  };
  for (const Case& c : cases) {
    const motion::Motion clip = Generate(c.action, 21, [](data::ActionParams& p) {
      p.turn = 0;
      if (p.action == data::Action::kWalk) p.cycles = 6;
      if (p.action == data::Action::kSquat) p.squat_depth = 1.3;
    });
    const auto r = Operate(c.family, clip, 2);
    EXPECT_TRUE(Passes(c.intent, -1, r.source, r.target)) << c.family << ": "
                                                          << JudgeEdit(c.intent, -1, r.source, r.target)->detail;
    if (c.contrast != c.intent) {
      EXPECT_FALSE(Passes(c.contrast, -1, r.source, r.target)) << c.family;
    }
    EXPECT_FALSE(Passes(c.intent, -1, r.source, r.source)) << c.family << " passed with no change";
  }
  const motion::Motion stand = Generate(data::Action::kStand, 3);
  const auto raise = Operate("raise_arm", stand, 1);
  EXPECT_TRUE(Passes(I::kRaiseArm, raise.side, raise.source, raise.target))
      << JudgeEdit(I::kRaiseArm, raise.side, raise.source, raise.target)->detail;
  EXPECT_FALSE(Passes(I::kRaiseArm, 1 - raise.side, raise.source, raise.target));
  EXPECT_FALSE(Passes(I::kLowerArm, raise.side, raise.source, raise.target));
  EXPECT_FALSE(Passes(I::kRaiseArm, raise.side, raise.source, raise.source));
  // Lowered back down: the lowering passes.
  EXPECT_TRUE(Passes(I::kLowerArm, raise.side, raise.target, raise.source));
}

TEST(ProbeJudgeTest, AnEditThatStopsAWalkFailsWhatItDidNotAskFor) {
  const motion::Motion walk = Generate(data::Action::kWalk, 5, [](data::ActionParams& p) { p.cycles = 6; p.turn = 0; });
  auto raised = Operate("raise_arm", walk, 3);
  ASSERT_TRUE(Passes(I::kRaiseArm, raised.side, raised.source, raised.target));
  // The same arm raise with the walk stopped (the pelvis held at its start).
  motion::Motion stopped = raised.target;
  for (int f = 0; f < stopped.num_frames; ++f) stopped.SetTranslation(f, raised.target.Translation(0));
  auto j = JudgeEdit(I::kRaiseArm, raised.side, raised.source, stopped);
  ASSERT_TRUE(j.ok());
  EXPECT_FALSE(j->pass);
  EXPECT_THAT(j->detail, HasSubstr("travel x0.00 (0.80-1.25) FAIL"));
  // A turn nobody asked for fails too.
  auto turned = Operate("turn_left", walk, 3);
  auto k = JudgeEdit(I::kKeepArmsStill, -1, turned.source, turned.target);
  ASSERT_TRUE(k.ok());
  EXPECT_THAT(k->detail, HasSubstr("heading"));
  EXPECT_FALSE(k->pass);
}

// A squat "deeper" by more than the body can fold — the pelvis below the
// feet — fails, however much lower its bottom is.
TEST(ProbeJudgeTest, ASquatWhosePelvisEndsBelowTheFeetFails) {
  const motion::Motion squat = Generate(data::Action::kSquat, 21, [](data::ActionParams& p) { p.squat_depth = 1.3; });
  const auto deeper = Operate("squat_deeper", squat, 2);
  ASSERT_TRUE(Passes(I::kSquatDeeper, -1, deeper.source, deeper.target));
  // The same edit with both legs swung up over the pelvis at every frame.
  motion::Motion folded = deeper.target;
  for (int f = 0; f < folded.num_frames; ++f)
    for (int hip : {data::ops::kLeftHip, data::ops::kRightHip})
      folded.SetRotation(f, hip, motion::MatrixToAxisAngle(motion::RotX(M_PI) *
                                                            motion::AxisAngleToMatrix(deeper.target.Rotation(f, hip))));
  auto j = JudgeEdit(I::kSquatDeeper, -1, deeper.source, folded);
  ASSERT_TRUE(j.ok());
  EXPECT_FALSE(j->pass);
  EXPECT_THAT(j->detail, HasSubstr("lower (>= +5);")) << j->detail;  // the depth alone would pass
  EXPECT_THAT(j->detail, HasSubstr("above the feet at the bottom (> 0) FAIL"));
}

// A turn is 30 degrees to a half circle: a walk spun round further has not
// turned as asked.
TEST(ProbeJudgeTest, ATurnPastAHalfCircleFails) {
  const motion::Motion walk = Generate(data::Action::kWalk, 5, [](data::ActionParams& p) { p.cycles = 6; p.turn = 0; });
  auto spun = [&](double degrees) {
    motion::Motion m = walk;
    const int n = m.num_frames;
    for (int f = 0; f < n; ++f) {
      const motion::Mat3 r = motion::RotZ(degrees * M_PI / 180 * f / (n - 1));
      m.SetRotation(f, 0, motion::MatrixToAxisAngle(r * motion::AxisAngleToMatrix(walk.Rotation(f, 0))));
      if (f > 0)  // the path bends with the body: each step's displacement turns too
        m.SetTranslation(f, m.Translation(f - 1) + r * (walk.Translation(f) - walk.Translation(f - 1)));
    }
    return m;
  };
  EXPECT_TRUE(Passes(I::kTurnLeft, -1, walk, spun(90))) << JudgeEdit(I::kTurnLeft, -1, walk, spun(90))->detail;
  EXPECT_TRUE(Passes(I::kTurnRight, -1, walk, spun(-120))) << JudgeEdit(I::kTurnRight, -1, walk, spun(-120))->detail;
  auto j = JudgeEdit(I::kTurnLeft, -1, walk, spun(270));
  ASSERT_TRUE(j.ok());
  EXPECT_FALSE(j->pass);
  EXPECT_THAT(j->detail, HasSubstr("(+30 to +180) FAIL"));
  EXPECT_FALSE(Passes(I::kTurnRight, -1, walk, spun(-270)));
}

TEST(ProbeJudgeTest, IntentsParseAndContrast) {
  EXPECT_EQ(*ParseProbeIntent("squat_deeper"), I::kSquatDeeper);
  EXPECT_THAT(std::string(ParseProbeIntent("moonwalk").status().message()), HasSubstr("'moonwalk'"));
  EXPECT_TRUE(Contrasts(I::kRaiseArm, 0, I::kRaiseArm, 1));
  EXPECT_TRUE(Contrasts(I::kRaiseArm, 0, I::kLowerArm, 0));
  EXPECT_FALSE(Contrasts(I::kRaiseArm, 0, I::kLowerArm, 1));
  EXPECT_TRUE(Contrasts(I::kSlower, -1, I::kFaster, -1));
  EXPECT_FALSE(Contrasts(I::kFaster, -1, I::kTurnLeft, -1));
  EXPECT_FALSE(JudgeEdit(I::kRaiseArm, -1, Generate(data::Action::kStand, 1), Generate(data::Action::kStand, 1)).ok());
}

TEST(ProbeCasesTest, WordingsAreClassedAgainstTheTrainingPhrasings) {
  EXPECT_TRUE(IsTrainingWording("raise your left arm higher"));
  EXPECT_TRUE(IsTrainingWording("  Raise your LEFT arm higher. "));
  EXPECT_TRUE(IsTrainingWording("walk with a longer stride"));
  EXPECT_FALSE(IsTrainingWording("elevate your left arm"));  // a held-out phrasing
  EXPECT_FALSE(IsTrainingWording("get that left hand up above your head"));
}

TEST(ProbeCasesTest, TheProbeSetIsLargeVariedAndHalfInNewWording) {
  auto cases = LoadProbeCases(kProbes);
  ASSERT_TRUE(cases.ok()) << cases.status();
  EXPECT_GE(cases->size(), 40u);
  int novel = 0;
  std::set<std::string> files;
  for (const ProbeCase& c : *cases) {
    novel += c.novel_wording;
    files.insert(c.file);
  }
  EXPECT_GE(2 * novel, static_cast<int>(cases->size())) << novel << " of " << cases->size() << " in new wording";
  std::set<double> rates;
  for (const std::string& f : files) {
    auto m = motion::ReadMotionFile(kProbes + "/" + f);
    ASSERT_TRUE(m.ok()) << f << ": " << m.status();
    EXPECT_LE(m->num_frames / m->fps, 10.0) << f;  // the server's longest source
    rates.insert(m->fps);
  }
  EXPECT_GE(files.size(), 8u);
  EXPECT_TRUE(rates.count(60) && rates.count(120));
}

TEST(ProbeCasesTest, BadCaseFilesNameTheProblem) {
  const std::string dir = testing::MakeTempDir("probe-cases");
  auto write = [&](const std::string& text) {
    std::ofstream(dir + "/cases.json") << text;
    return std::string(LoadProbeCases(dir).status().message());
  };
  EXPECT_THAT(write("{}"), HasSubstr("no \"cases\""));
  EXPECT_THAT(write(R"({"cases": [{"file": "a.npz", "instruction": "x", "intent": "nope"}]})"),
              HasSubstr("case 0: unknown probe intent 'nope'"));
  EXPECT_THAT(write(R"({"cases": [{"file": "a.npz", "instruction": "x", "intent": "raise_arm"}]})"),
              HasSubstr("case 0: intent raise_arm needs a side"));
  EXPECT_THAT(write(R"({"cases": [{"file": "a.npz", "instruction": "x", "intent": "faster", "side": "up"}]})"),
              HasSubstr("side must be"));
  EXPECT_THAT(write(R"({"cases": [{"file": "a.npz"}]})"), HasSubstr("\"instruction\" must be a string"));
  EXPECT_THAT(write("[1,"), HasSubstr("cases.json"));
  EXPECT_THAT(std::string(LoadProbeCases(dir + "/missing").status().message()), HasSubstr("cannot read"));
}

// A small probe folder: a walk with contrasting cases.
// The diagnostic wording: a training phrasing of the intent's own family,
// with the case's side, for every intent.
TEST(ProbeCasesTest, EveryIntentHasATrainingWordingWithItsSide) {
  for (const char* name : {"raise_arm", "lower_arm", "wave_higher", "faster", "slower", "bigger_steps", "smaller_steps",
                           "turn_left", "turn_right", "squat_deeper", "squat_shallower", "lean_forward",
                           "keep_arms_still"}) {
    auto intent = ParseProbeIntent(name);
    ASSERT_TRUE(intent.ok()) << name;
    if (IntentHasSide(*intent)) {
      const std::string left = TrainingWordingOf(*intent, 0), right = TrainingWordingOf(*intent, 1);
      EXPECT_TRUE(IsTrainingWording(left)) << name << ": " << left;
      EXPECT_NE(left.find("left"), std::string::npos) << left;
      EXPECT_NE(right.find("right"), std::string::npos) << right;
      EXPECT_EQ(left.find("right"), std::string::npos) << left;
    } else {
      const std::string w = TrainingWordingOf(*intent, -1);
      EXPECT_TRUE(IsTrainingWording(w)) << name << ": '" << w << "'";
    }
  }
  EXPECT_EQ(TrainingWordingOf(ProbeIntent::kWaveHigher, 1), TrainingWordingOf(ProbeIntent::kRaiseArm, 1));
  EXPECT_EQ(TrainingWordingOf(ProbeIntent::kFaster, -1), "faster");
}

std::string WriteProbeFolder(const std::string& root) {
  const std::string dir = root + "/probes";
  std::filesystem::create_directories(dir);
  const motion::Motion walk = Generate(data::Action::kWalk, 9, [](data::ActionParams& p) { p.cycles = 4; });
  EXPECT_TRUE(motion::WriteMotionFile(dir + "/walk.npz", *motion::Resample(walk, 60), motion::Skeleton::Default()).ok());
  std::ofstream(dir + "/cases.json") << R"({"cases": [
    {"file": "walk.npz", "instruction": "speed it up", "intent": "faster"},
    {"file": "walk.npz", "instruction": "slow it right down", "intent": "slower"},
    {"file": "walk.npz", "instruction": "raise your left arm higher", "intent": "raise_arm", "side": "left"},
    {"file": "walk.npz", "instruction": "right hand up high", "intent": "raise_arm", "side": "right"}]})";
  return dir;
}

TEST(ProbeRunTest, JudgesEverySeedAndChecksTheContrasts) {
  const std::string root = testing::MakeTempDir("probe-run");
  const std::string probes = WriteProbeFolder(root);
  const std::string model = testing::WriteTinyCheckpoint(root + "/ck", 128);
  ProbeOptions o;
  o.sampling.sampler = "ddim";
  o.sampling.steps = 2;
  o.seeds = 2;
  o.motions_dir = root + "/motions";
  auto r = RunProbes(model, probes, o);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->size(), 4u);
  auto source = motion::Resample(*motion::ReadMotionFile(probes + "/walk.npz"), 30.0);
  ASSERT_TRUE(source.ok());
  std::vector<std::vector<motion::Motion>> edits(4);
  for (size_t i = 0; i < 4; ++i) {
    const ProbeResult& p = (*r)[i];
    ASSERT_EQ(p.seeds.size(), 2u);
    int passed = 0;
    for (int seed = 1; seed <= 2; ++seed) {
      std::string name = p.probe.instruction;
      std::replace(name.begin(), name.end(), ' ', '_');
      auto edit = motion::ReadMotionFile(absl::StrCat(o.motions_dir, "/walk/", name, "-seed", seed, ".npz"));
      ASSERT_TRUE(edit.ok()) << edit.status();
      auto j = JudgeEdit(p.probe.intent, p.probe.side, *source, *edit);
      ASSERT_TRUE(j.ok());
      EXPECT_NEAR(j->value, p.seeds[seed - 1].value, 2e-2) << name;
      passed += p.seeds[seed - 1].pass;
      edits[i].push_back(*edit);
    }
    EXPECT_EQ(p.passed, passed);
  }
  EXPECT_FALSE((*r)[0].probe.novel_wording);  // "speed it up" is a training phrasing
  EXPECT_TRUE((*r)[1].probe.novel_wording);
  // Contrasts: faster vs slower, left vs right; never faster vs an arm.
  for (size_t i = 0; i < 4; ++i) {
    const size_t k = i ^ 1;  // the contrasting case of each pair
    int passed = 0;
    for (const motion::Motion& e : edits[k]) passed += JudgeEdit((*r)[i].probe.intent, (*r)[i].probe.side, *source, e)->pass;
    EXPECT_EQ((*r)[i].contrast_passed.size(), passed == 2 ? 1u : 0u) << (*r)[i].probe.instruction;
  }
  const std::string md = ProbesToMarkdown(*r, "tiny", "ddim-2");
  EXPECT_THAT(md, HasSubstr("| walk.npz | raise your left arm higher | raise_arm left | training |"));
  EXPECT_THAT(md, HasSubstr("cases pass"));
  EXPECT_THAT(md, HasSubstr("new wordings"));
  // The source distance the server would report, with the cases' passes.
  int ok = 0;
  for (const ProbeResult& p : *r) ok += p.ok();
  const data::SourceDistance& d = (*r)[0].source_distance;
  EXPECT_GT(d.overall, 0);
  EXPECT_THAT(md, HasSubstr(absl::StrFormat("walk.npz %.2f (%s", d.group[d.worst()], data::JointGroupNames()[d.worst()])));
  EXPECT_THAT(md, HasSubstr(absl::StrFormat("%d of 4 pass)", ok)));
  o.seeds = 0;
  EXPECT_FALSE(RunProbes(model, probes, o).ok());
}

TEST(ProbeRunTest, CommandPrintsTheTableAndExitsByTheShareThatPasses) {
  const std::string root = testing::MakeTempDir("probe-cmd");
  const std::string probes = WriteProbeFolder(root);
  const std::string model = testing::WriteTinyCheckpoint(root + "/ck", 128);
  const std::string tool = testing::BinaryPath("motionedit-train");
  std::string out;
  const std::string base = tool + " probe --model " + model + " --probes " + probes + " --sampling ddim-2 --seeds 1 --threads 1";
  // A random model passes few cases: any share passes --min_success 0, and not all pass 1.
  EXPECT_EQ(testing::RunCommand(base + " --min_success 0 --out " + root + "/probe.md", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("| walk.npz | speed it up | faster |"));
  EXPECT_TRUE(std::ifstream(root + "/probe.md").good());
  const int rc = testing::RunCommand(base, &out);
  EXPECT_EQ(rc == 0, out.find("| no |") == std::string::npos) << out;
  EXPECT_EQ(testing::RunCommand(base + " --min_success 2", &out), 2) << out;
  // The diagnostic: every case in its intent's training wording.
  EXPECT_EQ(testing::RunCommand(base + " --min_success 0 --training_wording", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("(--training_wording)"));
  EXPECT_THAT(out, HasSubstr("| walk.npz | faster | faster | training |"));
  EXPECT_THAT(out, HasSubstr("| walk.npz | raise your right arm higher | raise_arm right | training |"));
  EXPECT_THAT(out, Not(HasSubstr("speed it up")));
  EXPECT_EQ(testing::RunCommand(tool + " probe --probes " + probes, &out), 2) << out;
  EXPECT_THAT(out, HasSubstr("--model is required"));
  EXPECT_EQ(testing::RunCommand(tool + " probe --model " + root + "/missing --probes " + probes, &out), 1) << out;
  EXPECT_THAT(out, HasSubstr("missing"));
}

}  // namespace
}  // namespace motionedit::eval

namespace motionedit::eval {
namespace {

// The bundled model on the probe set, one seed per case, as `probe --seeds 1`
// runs it. Issue 26's target is 0.8 of the cases (0.9 for a bundle); this
// floor sits under what the bundled model, r3y, reaches (40 of 70;
// docs/model-card.md "Probes"): at least 38, so two cases may flip with
// another machine's floating-point order, while a bundle or a pipeline that
// does worse (r3s passes 37, r3w 36, r3p 34, r3h 26) is caught. Raise it
// with every bundle that does better.
constexpr double kBundledProbeFloor = 0.54;

TEST(ProbeBundledTest, TheBundledModelHoldsItsProbeFloor) {
  ProbeOptions o;
  o.sampling.sampler = "dpmpp2m";
  o.sampling.steps = 20;
  o.seeds = 1;
  auto r = RunProbes(std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/models/default", kProbes, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->size(), LoadProbeCases(kProbes)->size());
  const double share = ProbeSuccess(*r);
  std::printf("bundled model: %.1f %% of %zu probe cases pass\n", 100 * share, r->size());
  EXPECT_GE(share, kBundledProbeFloor) << ProbesToMarkdown(*r, "default", "dpmpp2m-20");
}

}  // namespace
}  // namespace motionedit::eval

namespace motionedit::eval {
namespace {

// `text similarity`: the cosine matrix of a model's pooled text vectors.
TEST(TextToolTest, SimilarityPrintsTheCosineMatrix) {
  const std::string root = testing::MakeTempDir("text-sim");
  const std::string model = testing::WriteTinyCheckpoint(root + "/ck", 128);
  const std::string tool = testing::BinaryPath("motionedit-train");
  std::string out;
  ASSERT_EQ(testing::RunCommand(tool + " text similarity --model " + model +
                                    " 'raise your left arm' 'walk faster' 'raise your left arm'",
                                &out),
            0)
      << out;
  std::istringstream lines(out);
  std::vector<std::vector<double>> m;
  for (std::string line; std::getline(lines, line);) {
    const size_t at = line.find_first_of("0123456789-", 41);  // the numbers follow the 40-wide text column
    if (line.size() < 43 || at == std::string::npos) continue;
    std::istringstream row(line.substr(at));
    std::vector<double> v;
    for (double x; row >> x;) v.push_back(x);
    m.push_back(v);
  }
  ASSERT_EQ(m.size(), 3u) << out;
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(m[i].size(), 3u) << out;
    EXPECT_NEAR(m[i][i], 1.0, 1e-3);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(m[i][j], m[j][i], 1e-3);
  }
  EXPECT_NEAR(m[0][2], 1.0, 1e-3);  // the same instruction twice
  EXPECT_LT(m[0][1], 0.999);
  EXPECT_THAT(out, Not(HasSubstr("text-joints head")));
  // A model with the text-joints head also says which joints it reads.
  const std::string headed = testing::WriteTinyCheckpoint(root + "/headed", 128, 3, 0.1);
  ASSERT_EQ(testing::RunCommand(tool + " text similarity --model " + headed + " 'raise your left arm' 'walk faster'", &out), 0)
      << out;
  const size_t head = out.find("text-joints head, joints above 0.5:\n");
  ASSERT_NE(head, std::string::npos) << out;
  EXPECT_NE(out.find("\n 1 ", head), std::string::npos) << out;
  EXPECT_NE(out.find("\n 2 ", head), std::string::npos) << out;
  EXPECT_THAT(out, Not(HasSubstr("text-side head")));
  // One with the text-side head gives each instruction's two sides' chances.
  const std::string sided = testing::WriteTinyCheckpoint(root + "/sided", 128, 3, 0.0, 0.0, 0.1);
  ASSERT_EQ(testing::RunCommand(tool + " text similarity --model " + sided + " 'raise your left arm' 'walk faster'", &out), 0)
      << out;
  const size_t side = out.find("text-side head, the side an edit changes alone:\n");
  ASSERT_NE(side, std::string::npos) << out;
  for (const char* row : {"\n 1 left ", "\n 2 left "}) {
    const size_t at = out.find(row, side);
    ASSERT_NE(at, std::string::npos) << out;
    double left = -1, right = -1;
    ASSERT_EQ(std::sscanf(out.c_str() + at + std::strlen(row), "%lf, right %lf", &left, &right), 2) << out;
    EXPECT_NEAR(left + right, 1.0, 0.011) << out;  // two decimals each
  }
  EXPECT_EQ(testing::RunCommand(tool + " text similarity --model " + model + " 'only one'", &out), 2);
  EXPECT_THAT(out, HasSubstr("two or more instructions"));
  EXPECT_EQ(testing::RunCommand(tool + " text similarity --model " + root + "/missing a b", &out), 1);
}

// `text check`: per family, how many instructions the text-family head names
// right; each verdict is the head's likeliest family, as `text similarity`
// prints it.
TEST(TextToolTest, CheckCountsWhatTheFamilyHeadReads) {
  const std::string root = testing::MakeTempDir("text-check");
  const std::string headed = testing::WriteTinyCheckpoint(root + "/headed", 128, 3, 0.0, 0.1);
  const std::string plain = testing::WriteTinyCheckpoint(root + "/plain", 128);
  const std::string tool = testing::BinaryPath("motionedit-train");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"faster", "walk faster"}, {"faster", "do it faster"}, {"slower", "walk slower"},
      {"squat_deeper", "squat deeper"}, {"turn_left", "turn left"}};
  {
    std::ofstream f(root + "/w.json");
    f << R"({"faster": ["walk faster", "do it faster"], "slower": ["walk slower"], )"
      << R"("squat_deeper": ["squat deeper"], "turn_left": ["turn left"]})";
  }
  std::string out, sim;
  ASSERT_EQ(testing::RunCommand(tool + " text check --model " + headed + " --wordings " + root + "/w.json", &out), 0)
      << out;
  std::string quoted;
  for (const auto& c : cases) quoted += " '" + c.second + "'";
  ASSERT_EQ(testing::RunCommand(tool + " text similarity --model " + headed + quoted, &sim), 0) << sim;
  const size_t head = sim.find("text-family head, the two likeliest families:\n");
  ASSERT_NE(head, std::string::npos) << sim;
  int right = 0;
  std::map<std::string, int> right_of;
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string tag = absl::StrFormat("\n%2d ", static_cast<int>(i + 1));
    const size_t at = sim.find(tag, head);
    ASSERT_NE(at, std::string::npos) << sim;
    std::istringstream row(sim.substr(at + tag.size()));
    std::string likeliest;
    row >> likeliest;
    const bool ok = likeliest == cases[i].first;
    right += ok;
    right_of[cases[i].first] += ok;
    // A misreading is listed with what it was read as.
    EXPECT_EQ(out.find(absl::StrFormat("read as %-16s %s\n", likeliest, cases[i].second)) != std::string::npos, !ok)
        << out;
  }
  EXPECT_THAT(out, HasSubstr(absl::StrFormat(": %d of 5 read right", right))) << out;
  EXPECT_THAT(out, HasSubstr(absl::StrFormat("  faster           %2d /  2", right_of["faster"]))) << out;
  EXPECT_THAT(out, HasSubstr(absl::StrFormat("  turn_left        %2d /  1", right_of["turn_left"]))) << out;
  EXPECT_THAT(out, Not(HasSubstr("  kick_higher"))) << out;  // families the file lacks are not listed
  // A model without the head, an unknown family and missing flags are errors that say so.
  EXPECT_EQ(testing::RunCommand(tool + " text check --model " + plain + " --wordings " + root + "/w.json", &out), 1);
  EXPECT_THAT(out, HasSubstr("has no text-family head"));
  {
    std::ofstream f(root + "/bad.json");
    f << R"({"fly_higher": ["flap harder"]})";
  }
  EXPECT_EQ(testing::RunCommand(tool + " text check --model " + headed + " --wordings " + root + "/bad.json", &out), 1);
  EXPECT_THAT(out, HasSubstr("fly_higher"));
  EXPECT_EQ(testing::RunCommand(tool + " text check --model " + headed, &out), 2);
  EXPECT_THAT(out, HasSubstr("--wordings"));
}

}  // namespace
}  // namespace motionedit::eval
