// Evaluation: aligned joint distance, retrieval ranks, ROC-AUC, Frechet
// distance, the default embedder, self-contained checkpoints (the word table
// travels with them) and the whole protocol on a tiny random model, through
// the library and through `motionedit-train eval`.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "model/data/dataset.h"
#include "model/data/synth.h"
#include "model/eval/alignment.h"
#include "model/eval/embedder.h"
#include "model/eval/evaluate.h"
#include "model/eval/metrics.h"
#include "model/eval/motion_dump.h"
#include "model/motion/motion_file.h"
#include "model/nn/checkpoint.h"
#include "model/text/word_vectors.h"
#include "nlohmann/json.hpp"
#include "tests/test_util.h"
#include "tests/tiny_checkpoint.h"

namespace motionedit::eval {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A straight-line motion of n frames: every point moves along x at `speed`
// m/frame, starting `offset` m from the origin.
EvalJoints Line(int n, double speed, double offset = 0) {
  EvalJoints j;
  j.num_frames = n;
  j.xyz.assign(static_cast<size_t>(n) * kNumEvalPoints * 3, 0.0);
  for (int f = 0; f < n; ++f)
    for (int p = 0; p < kNumEvalPoints; ++p) j.xyz[(static_cast<size_t>(f) * kNumEvalPoints + p) * 3] = offset + speed * f;
  return j;
}

JointSet Points(std::initializer_list<int> ps) {
  JointSet s{};
  for (int p : ps) s[p] = true;
  return s;
}

TEST(AlignmentTest, IdenticalIsZeroAndOffsetIsTheOffset) {
  const EvalJoints a = Line(40, 0.01);
  EXPECT_DOUBLE_EQ(AlignedJointDistance(a, a, Points({0, 3}), 8), 0.0);
  EXPECT_NEAR(AlignedJointDistance(a, Line(40, 0.01, 0.1), Points({0}), 0), 0.1, 1e-12);
  EXPECT_LT(AlignedJointDistance(a, a, JointSet{}, 8), 0);  // no points: -1
}

TEST(AlignmentTest, BandAbsorbsSmallShiftsButNotLargeOnes) {
  // The same movement started 3 frames later: inside a band of 8 the shift is
  // absorbed (apart from the ends), with no band it costs 3 frames of travel.
  const EvalJoints a = Line(60, 0.01), late = Line(60, 0.01, -0.03);
  const double banded = AlignedJointDistance(a, late, Points({1}), 8);
  const double rigid = AlignedJointDistance(a, late, Points({1}), 0);
  EXPECT_NEAR(rigid, 0.03, 1e-12);
  EXPECT_LT(banded, 0.005);
  // A tempo change (twice as fast) is not absorbed: the open end stops the
  // path at the faster motion's end, far from where the slow one is.
  EXPECT_GT(AlignedJointDistance(Line(60, 0.01), Line(30, 0.02), Points({1}), 8), 0.05);
}

TEST(MetricsTest, RetrievalRanks) {
  // Candidate i sits at i on a line; query i sits at i + 0.6, so its own
  // candidate is second after candidate i+1 (except the last one).
  Embeddings q, c;
  for (int i = 0; i < 5; ++i) q.push_back({static_cast<float>(i + 0.6)}), c.push_back({static_cast<float>(i)});
  auto s = Retrieval(q, c, 0, 0);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->queries, 5);
  EXPECT_EQ(s->pool, 5);
  EXPECT_DOUBLE_EQ(s->r1, 20.0);  // only the last query ranks its own first
  EXPECT_DOUBLE_EQ(s->r2, 100.0);
  EXPECT_DOUBLE_EQ(s->avg_rank, (4 * 2 + 1) / 5.0);
  auto self = Retrieval(c, c, 0, 0);
  EXPECT_DOUBLE_EQ(self->r1, 100.0);
  EXPECT_DOUBLE_EQ(self->avg_rank, 1.0);
  // Batches: 70 queries in batches of 32 -> two full batches, 64 queries.
  Embeddings q70, c70;
  for (int i = 0; i < 70; ++i) q70.push_back({static_cast<float>(i)}), c70.push_back({static_cast<float>(i)});
  auto b = Retrieval(q70, c70, 32, 9);
  EXPECT_EQ(b->queries, 64);
  EXPECT_EQ(b->pool, 32);
  EXPECT_FALSE(Retrieval(q70, c, 32, 9).ok());
  // Ties count against the own candidate.
  auto tie = Retrieval({{0.f}, {0.f}}, {{0.f}, {0.f}}, 0, 0);
  EXPECT_DOUBLE_EQ(tie->avg_rank, 2.0);
}

TEST(MetricsTest, RocAuc) {
  EXPECT_DOUBLE_EQ(*RocAuc({0.1, 0.2, 0.8, 0.9}, {0, 0, 1, 1}), 1.0);
  EXPECT_DOUBLE_EQ(*RocAuc({0.9, 0.8, 0.2, 0.1}, {0, 0, 1, 1}), 0.0);
  EXPECT_DOUBLE_EQ(*RocAuc({0.5, 0.5, 0.5, 0.5}, {0, 1, 0, 1}), 0.5);
  // One of the four positive-negative pairs is misordered.
  EXPECT_DOUBLE_EQ(*RocAuc({0.1, 0.6, 0.5, 0.9}, {0, 0, 1, 1}), 0.75);
  EXPECT_FALSE(RocAuc({0.1, 0.2}, {1, 1}).ok());
}

TEST(MetricsTest, FrechetDistanceMatchesClosedForms) {
  // Same set: 0. A shifted copy: the squared shift. 1-D: (mu1-mu2)^2 + (s1-s2)^2.
  Embeddings a, shifted, wide;
  for (int i = 0; i < 50; ++i) {
    const float x = static_cast<float>(std::sin(i * 1.3)), y = static_cast<float>(std::cos(i * 0.7));
    a.push_back({x, y});
    shifted.push_back({x + 1.0f, y - 2.0f});
  }
  EXPECT_NEAR(*FrechetDistance(a, a), 0.0, 1e-9);
  EXPECT_NEAR(*FrechetDistance(a, shifted), 5.0, 1e-6);
  Embeddings u, v;
  for (int i = 0; i < 40; ++i) u.push_back({static_cast<float>(i % 2 ? 1 : -1)}), v.push_back({static_cast<float>(i % 2 ? 3 : -3) + 2});
  // u: mean 0, sample std sqrt(40/39); v: mean 2, sample std 3 sqrt(40/39).
  const double s = std::sqrt(40.0 / 39.0);
  EXPECT_NEAR(*FrechetDistance(u, v), 4.0 + (3 * s - s) * (3 * s - s), 1e-6);
  EXPECT_FALSE(FrechetDistance({{1.f}}, u).ok());
}

std::vector<data::Triplet> Triplets(int n, uint64_t seed) {
  data::SynthOptions opt;
  opt.pairs = n;
  opt.seed = seed;
  opt.num_threads = 2;
  auto all = data::GenerateTriplets(opt);
  EXPECT_TRUE(all.ok()) << all.status();
  return *all;
}

TEST(EmbedderTest, PlacementInvariantAndTempoSensitive) {
  const KinematicDctEmbedder e;
  EXPECT_EQ(e.name(), "kinematic-dct-v1");
  auto trips = Triplets(8, 4);
  const motion::Features& f = trips[0].source;
  auto v = e.Embed(f, 30.0);
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_EQ(static_cast<int>(v->size()), e.dims());
  EXPECT_EQ(e.dims(), 265);
  // The same motion decoded elsewhere and re-encoded embeds the same.
  auto moved = motion::DecodeFeatures(f, {1.2, 3.0, -2.0});
  auto again = motion::EncodeFeatures(*moved, motion::Skeleton::Default());
  auto w = e.Embed(*again, 30.0);
  for (size_t i = 0; i < v->size(); ++i) EXPECT_NEAR((*v)[i], (*w)[i], 1e-4) << i;
  // Played back at twice the frame rate (same frames, half the duration):
  // only the duration term changes, by log 2.
  auto fast = e.Embed(f, 60.0);
  for (size_t i = 0; i + 1 < v->size(); ++i) EXPECT_FLOAT_EQ((*v)[i], (*fast)[i]);
  EXPECT_NEAR(v->back() - fast->back(), std::log(2.0), 1e-6);
}

std::string TinyCheckpoint(const std::string& dir, const std::vector<data::Triplet>& trips) {
  int longest = 2;
  for (const auto& t : trips) longest = std::max({longest, t.source.num_frames, t.target.num_frames});
  return testing::WriteTinyCheckpoint(dir, longest);
}

TEST(CheckpointTest, CarriesItsWordTable) {
  const std::string root = testing::MakeTempDir("eval_vocab");
  const std::string dir = TinyCheckpoint(root + "/ck", Triplets(4, 5));
  ASSERT_TRUE(fs::exists(dir + "/" + nn::kVocabularyFile));
  std::ifstream cfg(dir + "/config.json");
  auto j = nlohmann::json::parse(cfg);
  EXPECT_EQ(j["text"]["path"], nn::kVocabularyFile);
  EXPECT_THAT(j["text"]["hash"].get<std::string>(), HasSubstr("fnv1a64:"));
  // Moved elsewhere, it still loads (the path is relative to the folder) and
  // encodes text exactly as before.
  fs::rename(dir, root + "/moved");
  auto ck = nn::LoadCheckpoint(root + "/moved");
  ASSERT_TRUE(ck.ok()) << ck.status();
  auto e = ck->model->EncodeText({"raise your left arm"});
  ASSERT_TRUE(e.ok()) << e.status();
  // A corrupted table is refused by its hash, with the file named.
  {
    auto table = text::WordVectorTable::Load(root + "/moved/" + nn::kVocabularyFile);
    std::vector<std::string> words;
    std::vector<float> vecs;
    for (int r = 0; r < (*table)->size(); ++r) {
      words.push_back((*table)->word(r));
      std::vector<float> row((*table)->dim());
      (*table)->CopyRow(r, row.data());
      row[0] += 1;
      vecs.insert(vecs.end(), row.begin(), row.end());
    }
    ASSERT_TRUE(text::WriteWordVectorTable(root + "/moved/" + nn::kVocabularyFile, words, vecs, (*table)->dim(), "F32").ok());
  }
  auto bad = nn::LoadCheckpoint(root + "/moved");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr("content hash"));
}

class EvaluateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing::MakeTempDir("eval_protocol");
    auto trips = Triplets(40, 21);
    // A tempo edit of a gait moved into the test split (this seed's has
    // none), for the retimed-identity reference row.
    auto tempo = std::find_if(trips.begin(), trips.end(), [](const data::Triplet& t) {
      return t.info.split != "test" && (t.info.family == "faster" || t.info.family == "slower") &&
             (t.info.action == "walk" || t.info.action == "jog");
    });
    ASSERT_NE(tempo, trips.end());
    tempo->info.split = "test";
    ASSERT_TRUE(data::WriteDataset(root_ + "/ds", trips, {}).ok());
    model_ = TinyCheckpoint(root_ + "/model", trips);
    auto ds = data::Dataset::Load(root_ + "/ds");
    test_count_ = static_cast<int>(ds->Split("test").size());
  }
  std::string root_, model_;
  int test_count_ = 0;
};

TEST_F(EvaluateTest, ReferenceRowsAndAModelRow) {
  ASSERT_GE(test_count_, 3);
  EvalOptions o;
  o.samplings = *ParseSamplings("dpmpp2m-3,ddim-2");
  o.engine.threads = 1;
  int calls = 0;
  o.progress = [&](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 2 * test_count_);
    EXPECT_LE(done, total);
  };
  auto r = Evaluate({model_}, root_ + "/ds", o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(calls, 2 * test_count_);
  EXPECT_EQ(r->samples, test_count_);
  EXPECT_EQ(r->embedder, "kinematic-dct-v1");
  ASSERT_EQ(r->rows.size(), 5u);
  const MetricRow &gt = r->rows[0], &id = r->rows[1], &rt = r->rows[2], &m = r->rows[3];
  // Ground truth: perfect target retrieval, FID 0, every edit a success, no
  // preservation error. Identity: perfect source retrieval, no edit succeeds.
  EXPECT_EQ(gt.name, "ground truth");
  EXPECT_DOUBLE_EQ(gt.g2t_all.r1, 100.0);
  EXPECT_DOUBLE_EQ(gt.g2t_batch.avg_rank, 1.0);
  EXPECT_NEAR(gt.fid, 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(gt.edit_success, 100.0);
  EXPECT_GT(gt.edit_success_n, 0);
  EXPECT_DOUBLE_EQ(gt.preservation_cm, 0.0);
  EXPECT_EQ(id.name, "identity (source)");
  EXPECT_DOUBLE_EQ(id.g2s_all.r1, 100.0);
  EXPECT_DOUBLE_EQ(id.edit_success, 0.0);
  EXPECT_GT(id.fid, 0.0);
  EXPECT_FALSE(gt.joint_auc.has_value());
  // The random model: a row per sampling, with its joint-head AUC.
  EXPECT_EQ(m.kind, "model");
  EXPECT_EQ(m.sampling, "dpmpp2m-3");
  EXPECT_EQ(r->rows[4].sampling, "ddim-2");
  ASSERT_TRUE(m.joint_auc.has_value());
  EXPECT_GE(*m.joint_auc, 0.0);
  EXPECT_LE(*m.joint_auc, 1.0);
  EXPECT_EQ(m.g2t_all.queries, test_count_);
  EXPECT_GT(m.seconds, 0.0);
  // Per-triplet distances: ground truth 0, identity > 0 on the changed joints,
  // and the model's success rate is the share of triplets it brings closer.
  ASSERT_EQ(r->sample_ids.size(), static_cast<size_t>(test_count_));
  ASSERT_EQ(m.changed_cm.size(), r->sample_ids.size());
  ASSERT_EQ(m.kept_cm.size(), r->sample_ids.size());
  int closer = 0, with_changed = 0;
  for (size_t i = 0; i < r->sample_ids.size(); ++i) {
    if (id.changed_cm[i] < 0) continue;
    ++with_changed;
    EXPECT_EQ(gt.changed_cm[i], 0.0);
    EXPECT_GT(id.changed_cm[i], 0.0) << r->sample_ids[i];
    closer += m.changed_cm[i] < id.changed_cm[i];
  }
  EXPECT_EQ(with_changed, m.edit_success_n);
  // Identity retimed: the source itself where source and target have one
  // length; retimed to the target's length, a tempo edit's source lies closer
  // to its target than the source as it is.
  EXPECT_EQ(rt.name, "identity retimed (source at the target's length)");
  EXPECT_EQ(rt.kind, "reference");
  int retimed = 0;
  for (size_t i = 0; i < r->sample_ids.size(); ++i) {
    if (id.changed_cm[i] < 0) continue;
    if (r->sample_families[i] == "faster" || r->sample_families[i] == "slower") {
      ++retimed;
      EXPECT_LT(rt.changed_cm[i], id.changed_cm[i]) << r->sample_ids[i];
    } else {
      EXPECT_DOUBLE_EQ(rt.changed_cm[i], id.changed_cm[i]) << r->sample_ids[i];
    }
  }
  EXPECT_GT(retimed, 0);
  EXPECT_GT(rt.edit_success, 0.0);
  EXPECT_NEAR(m.edit_success, 100.0 * closer / with_changed, 1e-9);
  // JSON and Markdown carry every row.
  auto j = nlohmann::json::parse(ReportToJson(*r));
  EXPECT_EQ(j["format"], "motionedit-eval/1");
  EXPECT_EQ(j["rows"].size(), 5u);
  EXPECT_EQ(j["rows"][3]["sampling"], "dpmpp2m-3");
  EXPECT_TRUE(j["rows"][3]["joint_auc"].is_number());
  EXPECT_TRUE(j["rows"][0]["joint_auc"].is_null());
  EXPECT_EQ(j["rows"][3]["changed_cm"].size(), r->sample_ids.size());
  ASSERT_EQ(j["triplets"].size(), r->sample_ids.size());
  EXPECT_EQ(j["triplets"][0]["id"], r->sample_ids[0]);
  const std::string md = ReportToMarkdown(*r);
  EXPECT_THAT(md, HasSubstr("| ground truth | 100.0 |"));
  EXPECT_THAT(md, HasSubstr("(dpmpp2m-3)"));
  EXPECT_THAT(md, HasSubstr("kinematic-dct-v1"));
}

TEST(ParseSamplingsTest, GuidanceScalesAreOptional) {
  auto s = ParseSamplings("ddpm-300,dpmpp2m-20@2:1,ddim-5@0.5:0");
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_EQ(s->size(), 3u);
  EXPECT_EQ((*s)[0].guidance_text, -1);  // the model's default
  EXPECT_EQ((*s)[0].Name(), "ddpm-300");
  EXPECT_EQ((*s)[1].sampler, "dpmpp2m");
  EXPECT_EQ((*s)[1].steps, 20);
  EXPECT_EQ((*s)[1].guidance_text, 2.0);
  EXPECT_EQ((*s)[1].guidance_motion, 1.0);
  EXPECT_EQ((*s)[1].Name(), "dpmpp2m-20@2:1");
  EXPECT_EQ((*s)[2].guidance_text, 0.5);
  EXPECT_EQ((*s)[2].Name(), "ddim-5@0.5:0");
  for (const char* bad : {"ddpm-10@", "ddpm-10@2", "ddpm-10@a:1", "ddpm-10@-1:1", "ddpm-10@1:200", "ddpm-10@1:1:1"})
    EXPECT_THAT(std::string(ParseSamplings(bad).status().message()), HasSubstr(std::string("'") + bad + "'")) << bad;
}

TEST_F(EvaluateTest, SkipEvaluatesALaterSliceWithTheSameSeeds) {
  ASSERT_GE(test_count_, 3);
  EvalOptions o;
  o.samplings = *ParseSamplings("dpmpp2m-3");
  o.engine.threads = 1;
  o.max_slots = 1;  // one edit at a time, so both runs batch alike
  auto all = Evaluate({model_}, root_ + "/ds", o);
  ASSERT_TRUE(all.ok()) << all.status();
  o.skip = 1;
  o.limit = test_count_ - 2;
  auto part = Evaluate({model_}, root_ + "/ds", o);
  ASSERT_TRUE(part.ok()) << part.status();
  ASSERT_EQ(part->sample_ids.size(), static_cast<size_t>(test_count_ - 2));
  for (size_t i = 0; i < part->sample_ids.size(); ++i) {
    EXPECT_EQ(part->sample_ids[i], all->sample_ids[i + 1]);
    // The same triplet gets the same sampling seed, so the same edit.
    EXPECT_DOUBLE_EQ(part->rows[3].changed_cm[i], all->rows[3].changed_cm[i + 1]) << part->sample_ids[i];
  }
  EXPECT_THAT(ReportToMarkdown(*part), HasSubstr("(after the first 1)"));
  EXPECT_EQ(nlohmann::json::parse(ReportToJson(*part))["skip"], 1);
  o.skip = test_count_;
  EXPECT_THAT(std::string(Evaluate({model_}, root_ + "/ds", o).status().message()), HasSubstr("leaves none"));
}

TEST_F(EvaluateTest, ErrorsNameTheProblem) {
  EXPECT_THAT(std::string(ParseSamplings("ddpm-0").status().message()), HasSubstr("ddpm-0"));
  EXPECT_THAT(std::string(ParseSamplings("euler-10").status().message()), HasSubstr("euler-10"));
  EvalOptions o;
  o.split = "nope";
  EXPECT_THAT(std::string(Evaluate({model_}, root_ + "/ds", o).status().message()), HasSubstr("'nope'"));
  o.split = "test";
  EXPECT_THAT(std::string(Evaluate({root_ + "/missing"}, root_ + "/ds", o).status().message()), HasSubstr("missing"));
}

TEST_F(EvaluateTest, CommandWritesJsonAndMarkdown) {
  std::string out;
  const std::string tool = testing::BinaryPath("motionedit-train");
  const int rc = testing::RunCommand(tool + " eval --model " + model_ + " --dataset " + root_ +
                                         "/ds --limit 3 --sampling dpmpp2m-2 --threads 1 --progress=false --out " +
                                         root_ + "/ev --motions " + root_ + "/mo",
                                     &out);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_THAT(out, HasSubstr("| ground truth |"));
  std::ifstream f(root_ + "/ev/eval.json");
  auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["samples"], 3);
  EXPECT_TRUE(fs::exists(root_ + "/ev/eval.md"));
  // --motions: each triplet's source, target and edit, the edit at the
  // target's length (what the protocol asks for).
  for (const auto& t : j["triplets"]) {
    const std::string id = t["id"];
    auto src = motion::ReadMotionFile(root_ + "/mo/source/" + id + ".npz");
    auto tgt = motion::ReadMotionFile(root_ + "/mo/target/" + id + ".npz");
    auto gen = motion::ReadMotionFile(root_ + "/mo/1-dpmpp2m-2/" + id + ".npz");
    ASSERT_TRUE(src.ok() && tgt.ok() && gen.ok()) << id;
    EXPECT_GT(src->num_frames, 0);
    EXPECT_EQ(gen->num_frames, tgt->num_frames) << id;
  }
  EXPECT_EQ(RowFolderName(2, "dpmpp2m-20@1:1"), "2-dpmpp2m-20@1_1");
  EXPECT_EQ(testing::RunCommand(tool + " eval --model " + model_ + " --dataset " + root_ +
                                    "/ds --sampling fast-3 --progress=false",
                                &out),
            2)
      << out;
  EXPECT_THAT(out, HasSubstr("bad sampling 'fast-3'"));
}

}  // namespace
}  // namespace motionedit::eval
