// Tests of the networks: configs, the three architectures' shapes and heads,
// masking, per-sample timesteps, batch invariance, null conditions, gradients
// and checkpoints.
#include <torch/torch.h>

#include <cctype>
#include <filesystem>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/nn/checkpoint.h"
#include "model/nn/edit_model.h"
#include "model/nn/model_config.h"
#include "tests/nn_test_fake_text.h"
#include "tests/test_util.h"

namespace motionedit::nn {
namespace {

using ::testing::HasSubstr;

// `arch` is an architecture, or "fusion+relative_time" / "fusion+target_on_
// source_time" for fusion with that switch on.
ModelConfig Tiny(std::string arch) {
  ModelConfig c = *PresetConfig("tiny");
  if (arch == "fusion+relative_time") arch = "fusion", c.relative_time = true;
  if (arch == "fusion+target_on_source_time") arch = "fusion", c.target_on_source_time = true;
  c.architecture = *nn::ParseArchitecture(arch);
  c.joint_head = arch == "fusion";
  c.similarity_head = arch != "tmed";
  c.max_frames = 40;
  return c;
}

EditModel Make(const std::string& arch, uint64_t seed = 1) {
  torch::manual_seed(seed);
  auto m = MakeEditModel(Tiny(arch), std::make_shared<testing::FakeTextEncoder>());
  EXPECT_TRUE(m.ok()) << m.status();
  (*m)->eval();
  // adaLN-Zero and the zero output layer make a fresh DiT output exactly 0;
  // perturb them so the tests see the whole network.
  torch::NoGradGuard g;
  for (auto& p : (*m)->named_parameters())
    if (p.key().find("ada") != std::string::npos || p.key().rfind("out.", 0) == 0 ||
        p.key().find("rel_time") != std::string::npos)
      p.value().normal_(0, 0.05);
  return *m;
}

torch::Tensor Mask(int64_t b, int64_t n, const std::vector<int64_t>& lengths) {
  auto m = torch::zeros({b, n}, torch::kBool);
  for (int64_t i = 0; i < b; ++i) m[i].narrow(0, 0, lengths[i]).fill_(true);
  return m;
}

TEST(ConfigTest, PresetsValidateAndRoundTrip) {
  for (const auto& name : PresetNames()) {
    auto c = PresetConfig(name);
    ASSERT_TRUE(c.ok()) << name;
    EXPECT_TRUE(ValidateModelConfig(*c).ok()) << name;
    auto back = ParseModelConfig(ModelConfigToJson(*c));
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(ModelConfigToJson(*back), ModelConfigToJson(*c));
  }
  auto retimed = ParseModelConfig(R"({"preset":"small","retime_source":true})");
  ASSERT_TRUE(retimed.ok()) << retimed.status();
  EXPECT_TRUE(retimed->retime_source);
  EXPECT_FALSE(PresetConfig("small")->retime_source);
  EXPECT_TRUE(ParseModelConfig(ModelConfigToJson(*retimed))->retime_source);
  // The text-joints weight: absent (0) unless set, kept when set, never negative.
  // The text heads' weights: absent from a config without them, kept
  // through a round trip, and never negative.
  for (auto [key, field] : {std::pair{"lambda_text_joints", &ModelConfig::lambda_text_joints},
                            std::pair{"lambda_text_family", &ModelConfig::lambda_text_family},
                            std::pair{"lambda_text_side", &ModelConfig::lambda_text_side}}) {
    const std::string k(key);
    EXPECT_EQ(ModelConfigToJson(*PresetConfig("small")).find(k), std::string::npos) << k;
    auto with = ParseModelConfig(R"({"preset":"small",")" + k + R"(":0.2})");
    ASSERT_TRUE(with.ok()) << with.status();
    EXPECT_DOUBLE_EQ((*ParseModelConfig(ModelConfigToJson(*with))).*field, 0.2) << k;
    EXPECT_THAT(std::string(ParseModelConfig(R"({"preset":"small",")" + k + R"(":-1})").status().message()),
                HasSubstr(k + " must be >= 0"));
  }
  auto paper = *PresetConfig("paper");
  EXPECT_EQ(paper.d_model, 512);
  EXPECT_EQ(paper.time_layers, 4);
  EXPECT_EQ(paper.joint_layers, 4);
  EXPECT_EQ(paper.dit_layers, 8);
  EXPECT_EQ(paper.heads, 8);
  EXPECT_EQ(paper.text.kind, "clip");
  EXPECT_EQ((*PresetConfig("tmed-small")).architecture, nn::Architecture::kTmed);
  EXPECT_THAT(std::string(ParseModelConfig(R"({"preset":"small","d_modl":3})").status().message()),
              HasSubstr("unknown key 'd_modl'"));
  EXPECT_THAT(std::string(ParseModelConfig(R"({"preset":"small","heads":5})").status().message()),
              HasSubstr("multiple of heads"));
  EXPECT_THAT(std::string(ParseModelConfig(R"({"architecture":"unet"})").status().message()), HasSubstr("unet"));
  EXPECT_THAT(std::string(PresetConfig("huge").status().message()), HasSubstr("unknown model preset"));
}

class ArchTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ArchTest, ShapesHeadsAndMasks) {
  EditModel m = Make(GetParam());
  torch::NoGradGuard g;
  const int64_t b = 2, ns = 20, nt = 26;
  auto source = torch::randn({b, ns, 207});
  auto smask = Mask(b, ns, {20, 12});
  auto text = *m->EncodeText({"raise your left arm", "walk faster"});
  Condition c = m->EncodeCondition(source, smask, text);
  EXPECT_EQ(c.tokens.size(0), b);
  EXPECT_EQ(c.tokens.size(2), 32);
  if (Tiny(GetParam()).architecture == nn::Architecture::kFusion) {
    EXPECT_EQ(c.similarity_logits.sizes(), (std::vector<int64_t>{b, ns, 3}));
    EXPECT_EQ(c.joint_change.sizes(), (std::vector<int64_t>{b, 126}));
  } else if (GetParam() == "simmotionedit") {
    EXPECT_EQ(c.similarity_logits.sizes(), (std::vector<int64_t>{b, ns, 3}));
    EXPECT_FALSE(c.joint_change.defined());
  } else {
    EXPECT_FALSE(c.similarity_logits.defined());
  }
  auto x = torch::randn({b, nt, 207});
  auto tmask = Mask(b, nt, {26, 15});
  auto t = torch::tensor({10, 250}, torch::kLong);
  auto out = m->Denoise(x, tmask, t, c);
  EXPECT_EQ(out.sizes(), (std::vector<int64_t>{b, nt, 207}));
  EXPECT_TRUE(torch::isfinite(out).all().item<bool>());

  // Padding does not leak: change padded source and target frames.
  auto source2 = source.clone();
  source2[1].narrow(0, 12, 8).normal_();
  auto x2 = x.clone();
  x2[1].narrow(0, 15, 11).normal_();
  auto out2 = m->Denoise(x2, tmask, t, m->EncodeCondition(source2, smask, text));
  EXPECT_LT((out2[1].narrow(0, 0, 15) - out[1].narrow(0, 0, 15)).abs().max().item<float>(), 1e-5);
  // ... but real frames matter.
  auto source3 = source.clone();
  source3[1][3].normal_();
  auto out3 = m->Denoise(x, tmask, t, m->EncodeCondition(source3, smask, text));
  EXPECT_GT((out3[1] - out[1]).abs().max().item<float>(), 1e-4);
}

TEST_P(ArchTest, PerSampleTimestepsAndBatchInvariance) {
  EditModel m = Make(GetParam());
  torch::NoGradGuard g;
  auto s_long = torch::randn({1, 24, 207}), s_short = torch::randn({1, 10, 207});
  auto x_long = torch::randn({1, 30, 207}), x_short = torch::randn({1, 8, 207});
  auto text = *m->EncodeText({"kick higher", "turn left"});
  // Alone.
  auto alone = [&](const torch::Tensor& s, const torch::Tensor& x, int64_t t, int row) {
    auto c = m->EncodeCondition(s, torch::ones({1, s.size(1)}, torch::kBool), text.narrow(0, row, 1));
    return m->Denoise(x, torch::ones({1, x.size(1)}, torch::kBool), torch::tensor({t}), c);
  };
  auto a = alone(s_long, x_long, 7, 0), b = alone(s_short, x_short, 180, 1);
  // Batched with padding, different timesteps in one forward.
  auto s = torch::zeros({2, 24, 207});
  s[0].copy_(s_long[0]);
  s[1].narrow(0, 0, 10).copy_(s_short[0]);
  auto x = torch::zeros({2, 30, 207});
  x[0].copy_(x_long[0]);
  x[1].narrow(0, 0, 8).copy_(x_short[0]);
  auto c = m->EncodeCondition(s, Mask(2, 24, {24, 10}), text);
  auto out = m->Denoise(x, Mask(2, 30, {30, 8}), torch::tensor({7, 180}), c);
  EXPECT_LT((out[0] - a[0]).abs().max().item<float>(), 1e-4);
  EXPECT_LT((out[1].narrow(0, 0, 8) - b[0]).abs().max().item<float>(), 1e-4);
  // The timestep matters.
  auto c1 = m->EncodeCondition(s_long, torch::ones({1, 24}, torch::kBool), text.narrow(0, 0, 1));
  auto other = m->Denoise(x_long, torch::ones({1, 30}, torch::kBool), torch::tensor({250}), c1);
  EXPECT_GT((other - a).abs().max().item<float>(), 1e-4);
}

TEST_P(ArchTest, DroppingEverythingEqualsTheNullCondition) {
  EditModel m = Make(GetParam());
  torch::NoGradGuard g;
  auto source = torch::randn({2, 12, 207});
  auto smask = torch::ones({2, 12}, torch::kBool);
  auto text = *m->EncodeText({"a", "b"});
  auto drop = torch::ones({2}, torch::kBool);
  auto dropped = m->EncodeCondition(source, smask, text, drop, drop);
  auto null = m->NullCondition(2, 12);
  auto x = torch::randn({2, 9, 207});
  auto t = torch::tensor({3, 100});
  auto xm = torch::ones({2, 9}, torch::kBool);
  auto a = m->Denoise(x, xm, t, dropped), b = m->Denoise(x, xm, t, null);
  EXPECT_LT((a - b).abs().max().item<float>(), 1e-5);
  // Dropping only the text differs from keeping it.
  auto keep = m->Denoise(x, xm, t, m->EncodeCondition(source, smask, text));
  auto no_text = m->Denoise(x, xm, t, m->EncodeCondition(source, smask, text, drop, {}));
  EXPECT_GT((keep - no_text).abs().max().item<float>(), 1e-5);
  // Cat of two conditions of different lengths equals running them together.
  auto c_short = m->EncodeCondition(source.narrow(1, 0, 5), torch::ones({2, 5}, torch::kBool), text);
  auto both = Condition::Cat({c_short.Select(torch::tensor({0})), null.Select(torch::tensor({1}))});
  auto out = m->Denoise(x, xm, t, both);
  EXPECT_LT((out[1] - b[1]).abs().max().item<float>(), 1e-5);
}

TEST_P(ArchTest, GradientsReachTheEncoders) {
  EditModel m = Make(GetParam());
  m->train();
  auto source = torch::randn({2, 12, 207});
  auto smask = torch::ones({2, 12}, torch::kBool);
  auto text = *m->EncodeText({"a b", "c"});
  auto c = m->EncodeCondition(source, smask, text);
  auto out = m->Denoise(torch::randn({2, 10, 207}), torch::ones({2, 10}, torch::kBool), torch::tensor({1, 2}), c);
  auto loss = out.pow(2).mean();
  if (c.joint_change.defined()) loss = loss + c.joint_change.pow(2).mean();
  loss.backward();
  const std::string arch = nn::ArchitectureName(Tiny(GetParam()).architecture);
  const std::string enc = arch == "fusion" ? "joint_anchored" : arch == "simmotionedit" ? "condition_transformer" : "source_proj";
  bool reached = false;
  for (const auto& p : m->named_parameters())
    if (p.key().rfind(enc, 0) == 0 && p.value().grad().defined() && p.value().grad().abs().sum().item<float>() > 0)
      reached = true;
  EXPECT_TRUE(reached) << enc;
}

INSTANTIATE_TEST_SUITE_P(All, ArchTest,
                         ::testing::Values("fusion", "simmotionedit", "tmed", "fusion+relative_time",
                                           "fusion+target_on_source_time"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& ch : n) ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
                           return n;
                         });

TEST(RelativeTimeTest, FramesAtTheSamePhaseOfTheirClipsGetTheSameRelativeTerm) {
  torch::manual_seed(3);
  const int64_t d = 32, max_frames = 41;
  FrameEmbedding fe(d, /*relative_time=*/true, max_frames);
  torch::NoGradGuard g;
  for (auto& p : fe->named_parameters()) {
    if (p.key().rfind("rel_time.", 0) == 0) {
      EXPECT_EQ(p.value().abs().max().item<float>(), 0.0f) << p.key() << " starts at zero";
      p.value().normal_(0, 0.2);
    }
  }
  auto frames = torch::zeros({1, 21, 207});
  auto e11 = fe(frames.narrow(1, 0, 11), torch::ones({1, 11}, torch::kBool));
  auto e21 = fe(frames, torch::ones({1, 21}, torch::kBool));
  // Zero frames: what is left is the bias, the index encoding and the
  // relative term. Frame 5 of 11 and frame 10 of 21 are both half-way.
  const auto index = Sinusoidal(torch::arange(21, torch::kFloat), d);
  EXPECT_LT(((e11[0][5] - e21[0][10]) - (index[5] - index[10])).abs().max().item<float>(), 1e-5);
  EXPECT_LT(((e11[0][10] - e21[0][20]) - (index[10] - index[20])).abs().max().item<float>(), 1e-5) << "both ends";
  EXPECT_GT((e11[0][5] - e21[0][5]).abs().max().item<float>(), 1e-3) << "same index, another phase";
  // The clip's length comes from the mask: padding does not move the phases.
  auto padded = fe(frames, Mask(1, 21, {11}));
  EXPECT_LT((padded[0].narrow(0, 0, 11) - e11[0]).abs().max().item<float>(), 1e-5);
  // Without relative time the embedding ignores the clip's length.
  FrameEmbedding plain(d, /*relative_time=*/false, max_frames);
  EXPECT_EQ(plain->named_parameters().size(), 2u);
  auto p11 = plain(frames.narrow(1, 0, 11), torch::ones({1, 11}, torch::kBool));
  auto p21 = plain(frames, torch::ones({1, 21}, torch::kBool));
  EXPECT_LT((p11[0] - p21[0].narrow(0, 0, 11)).abs().max().item<float>(), 1e-6);
}

TEST(TargetOnSourceTimeTest, TheTargetsIndexCountsInSourceFrames) {
  torch::manual_seed(8);
  auto text = std::make_shared<testing::FakeTextEncoder>();
  auto own = *MakeEditModel(Tiny("fusion"), text);
  ModelConfig cfg = Tiny("fusion+target_on_source_time");
  auto on_source = *MakeEditModel(cfg, text);
  own->eval();
  on_source->eval();
  torch::NoGradGuard g;
  for (auto& p : own->named_parameters())
    if (p.key().find("ada") != std::string::npos || p.key().rfind("out.", 0) == 0) p.value().normal_(0, 0.05);
  auto to = CheckpointTensors(on_source);
  const auto from = CheckpointTensors(own);
  ASSERT_EQ(to.size(), from.size()) << "no parameters of its own";
  for (auto& [name, t] : to) t.copy_(from.at(name));
  auto tx = *own->EncodeText({"faster"});
  auto run = [&](EditModel& m, int64_t ns, int64_t nt, bool drop) {
    torch::manual_seed(21);
    auto src = torch::randn({1, ns, 207});
    auto x = torch::randn({1, nt, 207});
    auto cond = m->EncodeCondition(src, torch::ones({1, ns}, torch::kBool), tx, {},
                                   drop ? torch::ones({1}, torch::kBool) : torch::Tensor());
    return m->Denoise(x, torch::ones({1, nt}, torch::kBool), torch::tensor({60}), cond);
  };
  // Equal lengths and a dropped source: the target's own index, as without.
  EXPECT_LT((run(own, 12, 12, false) - run(on_source, 12, 12, false)).abs().max().item<float>(), 1e-6);
  EXPECT_LT((run(own, 12, 7, true) - run(on_source, 12, 7, true)).abs().max().item<float>(), 1e-6);
  // Other lengths: the output differs (the embedding below shows where the
  // target's frames now sit).
  EXPECT_GT((run(own, 12, 7, false) - run(on_source, 12, 7, false)).abs().max().item<float>(), 1e-4);
  EXPECT_EQ(on_source->NullCondition(2, 5).source_frames.sum().item<float>(), 0.0f);
  auto c = on_source->EncodeCondition(torch::randn({2, 12, 207}), Mask(2, 12, {12, 9}), *own->EncodeText({"a", "b"}));
  EXPECT_EQ(c.source_frames[0].item<float>(), 12.0f);
  EXPECT_EQ(c.source_frames[1].item<float>(), 9.0f);
  EXPECT_EQ(Condition::Cat({c.Select(torch::tensor({1})), on_source->NullCondition(1, 1)}).source_frames[0].item<float>(),
            9.0f);
  FrameEmbedding fe(32, false, 40);
  auto frames = torch::zeros({1, 7, 207});
  auto index = torch::arange(7, torch::kFloat).unsqueeze(0) * (11.0 / 6.0);
  auto moved = fe(frames, torch::ones({1, 7}, torch::kBool), index);
  auto plain = fe(frames, torch::ones({1, 7}, torch::kBool));
  const auto sin = Sinusoidal(torch::arange(12, torch::kFloat), 32);
  EXPECT_LT(((moved[0][6] - plain[0][0]) - (sin[11] - sin[0])).abs().max().item<float>(), 1e-5)
      << "the last target frame sits at the last source frame";
}

TEST(RelativeTimeTest, AModelWithZeroRelativeTermsComputesWhatTheModelWithoutComputes) {
  torch::manual_seed(5);
  auto text = std::make_shared<testing::FakeTextEncoder>();
  auto without = *MakeEditModel(Tiny("fusion"), text);
  auto with = *MakeEditModel(Tiny("fusion+relative_time"), text);
  without->eval();
  with->eval();
  auto from = CheckpointTensors(without);
  auto to = CheckpointTensors(with);
  EXPECT_EQ(to.size(), from.size() + 4) << "rel_time's weight and bias in the source's and the target's frame embeddings";
  torch::NoGradGuard g;
  for (auto& p : without->named_parameters())
    if (p.key().find("ada") != std::string::npos || p.key().rfind("out.", 0) == 0) p.value().normal_(0, 0.05);
  for (auto& [name, t] : to) {
    if (name.find(".rel_time.") != std::string::npos) continue;
    ASSERT_TRUE(from.count(name)) << name;
    t.copy_(from.at(name));
  }
  auto src = torch::randn({1, 14, 207});
  auto sm = torch::ones({1, 14}, torch::kBool);
  auto tx = *without->EncodeText({"faster"});
  auto x = torch::randn({1, 9, 207});
  auto xm = torch::ones({1, 9}, torch::kBool);
  auto a = without->Denoise(x, xm, torch::tensor({40}), without->EncodeCondition(src, sm, tx));
  auto b = with->Denoise(x, xm, torch::tensor({40}), with->EncodeCondition(src, sm, tx));
  EXPECT_GT(a.abs().max().item<float>(), 1e-3);
  EXPECT_LT((a - b).abs().max().item<float>(), 1e-6);
}

// separator_text off (the paper presets): no text projection at the
// separator, the text still conditions through the condition tokens; old
// configs without the key keep it on.
TEST(SeparatorTextTest, OffDropsTheSeparatorsTextButNotTheText) {
  EXPECT_FALSE(PresetConfig("paper")->separator_text);
  EXPECT_TRUE(PresetConfig("small")->separator_text);
  EXPECT_TRUE(ParseModelConfig(R"({"preset": "small"})")->separator_text);
  ModelConfig c = Tiny("fusion");
  c.separator_text = false;
  auto round = ParseModelConfig(ModelConfigToJson(c));
  ASSERT_TRUE(round.ok()) << round.status();
  EXPECT_FALSE(round->separator_text);
  torch::manual_seed(3);
  auto m = MakeEditModel(c, std::make_shared<testing::FakeTextEncoder>());
  ASSERT_TRUE(m.ok()) << m.status();
  (*m)->eval();
  torch::NoGradGuard g;
  for (auto& p : (*m)->named_parameters()) {
    EXPECT_EQ(p.key().find("sep_text"), std::string::npos) << p.key();
    if (p.key().find("ada") != std::string::npos || p.key().rfind("out.", 0) == 0) p.value().normal_(0, 0.05);
  }
  auto source = torch::randn({1, 12, 207});
  auto smask = torch::ones({1, 12}, torch::kBool);
  auto x = torch::randn({1, 9, 207});
  auto xm = torch::ones({1, 9}, torch::kBool);
  auto t = torch::tensor({50});
  auto a = (*m)->Denoise(x, xm, t, (*m)->EncodeCondition(source, smask, *(*m)->EncodeText({"raise the arm"})));
  auto b = (*m)->Denoise(x, xm, t, (*m)->EncodeCondition(source, smask, *(*m)->EncodeText({"walk faster"})));
  EXPECT_GT((a - b).abs().max().item<float>(), 1e-5);
}

TEST(FusionTest, LargerFusionBlockAblationBuilds) {
  ModelConfig c = Tiny("fusion");
  c.fusion_layers = 4;
  c.similarity_on = "time";
  auto m = MakeEditModel(c, std::make_shared<testing::FakeTextEncoder>());
  ASSERT_TRUE(m.ok());
  int cross = 0;
  for (const auto& p : (*m)->named_parameters())
    if (p.key().find("fusion.cross.") == 0 && p.key().find(".attn.q.weight") != std::string::npos) ++cross;
  EXPECT_EQ(cross, 4);
  EXPECT_TRUE((*m)->EncodeCondition(torch::randn({1, 5, 207}), torch::ones({1, 5}, torch::kBool),
                                    *(*m)->EncodeText({"x"})).similarity_logits.defined());
}

TEST(CheckpointTest, SaveLoadRoundTripAndErrors) {
  auto text = std::make_shared<testing::FakeTextEncoder>();
  torch::manual_seed(4);
  auto m = *MakeEditModel(Tiny("fusion"), text);
  m->eval();
  data::FeatureStats stats;
  for (int d = 0; d < 207; ++d) stats.mean[d] = 0.01 * d, stats.std[d] = 1.0 + 0.001 * d, stats.raw_std[d] = stats.std[d];
  stats.frames = 7;
  data::TargetStats ts;
  ts.mode = "divergence";
  ts.mean.fill(0.5);
  ts.std.fill(2.0);
  const std::string dir = testing::MakeTempDir("ckpt") + "/ck";
  ASSERT_TRUE(SaveCheckpoint(dir, m, stats, &ts, {{"step", "12"}}).ok());
  auto ck = LoadCheckpoint(dir, text);
  ASSERT_TRUE(ck.ok()) << ck.status();
  EXPECT_EQ(ck->metadata.at("step"), "12");
  EXPECT_EQ(ck->stats.mean, stats.mean);
  ASSERT_TRUE(ck->target_stats.has_value());
  EXPECT_EQ(ck->target_stats->std, ts.std);
  torch::NoGradGuard g;
  auto src = torch::randn({1, 8, 207});
  auto sm = torch::ones({1, 8}, torch::kBool);
  auto tx = *m->EncodeText({"hello"});
  auto a = m->Denoise(torch::ones({1, 6, 207}), torch::ones({1, 6}, torch::kBool), torch::tensor({5}),
                      m->EncodeCondition(src, sm, tx));
  auto b = ck->model->Denoise(torch::ones({1, 6, 207}), torch::ones({1, 6}, torch::kBool), torch::tensor({5}),
                              ck->model->EncodeCondition(src, sm, tx));
  EXPECT_EQ((a - b).abs().max().item<float>(), 0.0f);

  // A tensor of the wrong shape or a missing one is named.
  auto tensors = CheckpointTensors(m);
  io::TensorMap broken;
  for (const auto& [name, t] : tensors) {
    if (name == "sep") continue;  // missing
    auto c = t.detach().contiguous();
    std::vector<int64_t> shape(c.sizes().begin(), c.sizes().end());
    if (name == "out.bias") shape = {5}, c = c.narrow(0, 0, 5).contiguous();
    broken[name] = io::TensorData::FromFloats(shape, std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel()));
  }
  ASSERT_TRUE(io::WriteSafeTensors(dir + "/model.safetensors", broken).ok());
  auto bad = LoadCheckpoint(dir, text);
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(std::string(bad.status().message()), ::testing::AnyOf(HasSubstr("'out.bias' has shape [5]"), HasSubstr("missing tensor 'sep'")));
  broken.erase("out.bias");
  broken["sep"] = io::TensorData::FromFloats({32}, std::vector<float>(32, 0));
  broken["out.bias"] = io::TensorData::FromFloats({207}, std::vector<float>(207, 0));
  broken["extra.weight"] = io::TensorData::FromFloats({1}, {1});
  ASSERT_TRUE(io::WriteSafeTensors(dir + "/model.safetensors", broken).ok());
  EXPECT_THAT(std::string(LoadCheckpoint(dir, text).status().message()), HasSubstr("unexpected tensor 'extra.weight'"));
  EXPECT_THAT(std::string(LoadCheckpoint(dir + "/nope", text).status().message()), HasSubstr("config.json"));
}

}  // namespace
}  // namespace motionedit::nn
