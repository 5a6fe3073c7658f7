#include "model/eval/evaluate.h"

#include <algorithm>
#include <chrono>
#include <map>

#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "model/diffusion/sampler_names.h"
#include "model/eval/alignment.h"
#include "model/eval/eval_joints.h"
#include "model/eval/motion_dump.h"
#include "model/motion/resample.h"
#include "model/nn/checkpoint.h"
#include "nlohmann/json.hpp"

namespace motionedit::eval {
namespace {

using nlohmann::json;

struct Sample {
  data::Triplet triplet;
  EvalJoints source, target;
  std::vector<float> source_emb, target_emb;
  JointSet changed{}, kept{};
  bool has_changed = false, has_kept = false;
  double source_distance = -1;  // aligned source-to-target distance on the changed joints
};

double Mean(double sum, int n) { return n > 0 ? sum / n : 0.0; }

// What every row scores a motion by: its evaluation points and its embedding.
struct Measured {
  EvalJoints joints;
  std::vector<float> emb;
};

absl::StatusOr<Measured> Measure(const motion::Features& f, const MotionEmbedder& embedder, double fps) {
  auto joints = ComputeEvalJoints(f);
  if (!joints.ok()) return joints.status();
  auto emb = embedder.Embed(f, fps);
  if (!emb.ok()) return emb.status();
  return Measured{*std::move(joints), *std::move(emb)};
}

// Scores one set of generated motions (one per sample, same order).
absl::StatusOr<MetricRow> Score(const std::vector<Sample>& samples, const std::vector<EvalJoints>& gen_joints,
                                const Embeddings& gen_emb, const std::vector<std::vector<float>>& joint_change,
                                const EvalOptions& options) {
  MetricRow row;
  Embeddings targets, sources;
  for (const Sample& s : samples) targets.push_back(s.target_emb), sources.push_back(s.source_emb);
  const uint64_t shuffle_seed = options.seed * 0x9E3779B97F4A7C15ULL + 17;
  auto g2t = Retrieval(gen_emb, targets, options.retrieval_batch, shuffle_seed);
  if (!g2t.ok()) return g2t.status();
  row.g2t_batch = *g2t;
  row.g2s_batch = *Retrieval(gen_emb, sources, options.retrieval_batch, shuffle_seed);
  row.g2t_all = *Retrieval(gen_emb, targets, 0, 0);
  row.g2s_all = *Retrieval(gen_emb, sources, 0, 0);
  if (samples.size() >= 2) {
    auto fid = FrechetDistance(gen_emb, targets);
    if (!fid.ok()) return fid.status();
    row.fid = std::max(0.0, *fid);  // rounding can leave -1e-12 for identical sets
  }
  double pres = 0;
  std::map<std::string, std::pair<int, int>> family;  // successes, count
  int held = 0, held_n = 0, seen = 0, seen_n = 0;
  std::vector<double> scores;
  std::vector<int> labels;
  row.changed_cm.assign(samples.size(), -1);
  row.kept_cm.assign(samples.size(), -1);
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    if (s.has_changed) {
      const double d = AlignedJointDistance(gen_joints[i], s.target, s.changed, options.band);
      row.changed_cm[i] = 100.0 * d;
      const bool ok = d < s.source_distance;
      row.edit_success += ok;
      ++row.edit_success_n;
      auto& f = family[s.triplet.info.family.empty() ? "(unknown)" : s.triplet.info.family];
      f.first += ok, f.second += 1;
      if (s.triplet.info.held_out_phrasing) held += ok, ++held_n;
      else seen += ok, ++seen_n;
    }
    if (s.has_kept) {
      const double d = AlignedJointDistance(gen_joints[i], s.target, s.kept, options.band);
      row.kept_cm[i] = 100.0 * d;
      pres += d;
      ++row.preservation_n;
    }
    if (!joint_change.empty() && joint_change[i].size() == motion::kNumJoints - 1 && s.triplet.has_labels) {
      for (int j = 1; j < motion::kNumJoints; ++j) {
        scores.push_back(joint_change[i][j - 1]);
        labels.push_back(s.triplet.changed_joints[j] ? 1 : 0);
      }
    }
  }
  row.edit_success = 100.0 * Mean(row.edit_success, row.edit_success_n);
  row.preservation_cm = 100.0 * Mean(pres, row.preservation_n);
  for (const auto& [name, c] : family) row.success_by_family[name] = 100.0 * Mean(c.first, c.second);
  row.success_held_out = 100.0 * Mean(held, held_n);
  row.success_seen = 100.0 * Mean(seen, seen_n);
  if (!scores.empty()) {
    auto auc = RocAuc(scores, labels);
    if (auc.ok()) row.joint_auc = *auc;
  }
  return row;
}

// Edits every sample with one model and sampling setting through the engine.
absl::Status Generate(engine::Engine& eng, const std::vector<Sample>& samples, const Sampling& sampling,
                      const EvalOptions& options, int* done, int total, std::vector<engine::EditResult>* out) {
  out->assign(samples.size(), {});
  size_t next = 0;
  int finished = 0;
  std::map<int64_t, size_t> slot_to_sample;
  while (finished < static_cast<int>(samples.size())) {
    while (next < samples.size() && eng.active() < std::max(1, options.max_slots)) {
      const data::Triplet& t = samples[next].triplet;
      engine::EditRequest r;
      r.id = t.info.id;
      r.source = t.source;
      r.instruction = t.info.instruction;
      r.target_frames = t.target.num_frames;  // the protocol generates at the target's length
      r.sampler = sampling.sampler;
      r.steps = sampling.steps;
      r.guidance_text = sampling.guidance_text;
      r.guidance_motion = sampling.guidance_motion;
      r.seed = options.seed * 1000003ULL + static_cast<uint64_t>(options.skip) + next;  // by place in the split
      auto slot = eng.Add(r);
      if (!slot.ok())
        return absl::Status(slot.status().code(),
                            absl::StrFormat("sample %s: %s", t.info.id, slot.status().message()));
      slot_to_sample[*slot] = next++;
    }
    for (engine::SlotEvent& ev : eng.Step()) {
      if (!ev.error.ok())
        return absl::Status(ev.error.code(), absl::StrFormat("sample %s: %s", ev.id, ev.error.message()));
      if (!ev.result) continue;
      (*out)[slot_to_sample.at(ev.slot)] = std::move(*ev.result);
      ++finished;
      ++*done;
      if (options.progress) options.progress(*done, total);
    }
  }
  return absl::OkStatus();
}

json ScoresJson(const RetrievalScores& s) {
  return {{"R@1", s.r1}, {"R@2", s.r2}, {"R@3", s.r3}, {"AvgR", s.avg_rank}, {"queries", s.queries}, {"pool", s.pool}};
}

}  // namespace

std::string Sampling::Name() const {
  std::string name = absl::StrFormat("%s-%d", sampler, steps);
  if (guidance_text >= 0) absl::StrAppendFormat(&name, "@%g:%g", guidance_text, guidance_motion);
  return name;
}

absl::StatusOr<std::vector<Sampling>> ParseSamplings(const std::string& list) {
  std::vector<Sampling> out;
  for (absl::string_view item : absl::StrSplit(list, ',', absl::SkipEmpty())) {
    const auto bad = [&] {
      return absl::InvalidArgumentError(absl::StrFormat(
          "bad sampling '%s' (expected SAMPLER-STEPS[@TEXT:MOTION] with SAMPLER %s and "
          "guidance scales in [0, 100], e.g. ddpm-300 or dpmpp2m-20@2:1)",
          std::string(item), diffusion::SamplerNameList()));
    };
    std::vector<absl::string_view> at = absl::StrSplit(item, absl::MaxSplits('@', 1));
    std::vector<std::string> parts = absl::StrSplit(at[0], '-');
    Sampling s;
    if (parts.size() != 2 || !absl::SimpleAtoi(parts[1], &s.steps) || s.steps < 1) return bad();
    auto name = diffusion::CanonicalSamplerName(parts[0]);
    if (!name.ok()) return bad();
    s.sampler = *name;
    if (at.size() == 2) {
      std::vector<std::string> g = absl::StrSplit(at[1], ':');
      if (g.size() != 2 || !absl::SimpleAtod(g[0], &s.guidance_text) || !absl::SimpleAtod(g[1], &s.guidance_motion))
        return bad();
      for (double v : {s.guidance_text, s.guidance_motion})
        if (!(v >= 0 && v <= 100)) return bad();
    }
    out.push_back(s);
  }
  if (out.empty()) return absl::InvalidArgumentError("no sampling settings given");
  return out;
}

absl::StatusOr<EvalReport> Evaluate(const std::vector<std::string>& model_dirs, const std::string& dataset_dir,
                                    const EvalOptions& options, const MotionEmbedder* embedder) {
  KinematicDctEmbedder default_embedder;
  if (!embedder) embedder = &default_embedder;
  auto ds = data::Dataset::Load(dataset_dir);
  if (!ds.ok()) return ds.status();
  std::vector<size_t> idx = ds->Split(options.split);
  if (idx.empty()) return absl::InvalidArgumentError(absl::StrFormat("%s has no '%s' samples", dataset_dir, options.split));
  if (options.skip < 0) return absl::InvalidArgumentError("skip must be >= 0");
  if (static_cast<size_t>(options.skip) >= idx.size())
    return absl::InvalidArgumentError(absl::StrFormat("skipping %d of the %d '%s' samples of %s leaves none",
                                                      options.skip, idx.size(), options.split, dataset_dir));
  idx.erase(idx.begin(), idx.begin() + options.skip);
  if (options.limit > 0 && static_cast<size_t>(options.limit) < idx.size()) idx.resize(options.limit);
  const double fps = ds->meta().fps;
  std::vector<Sample> samples;
  for (size_t i : idx) {
    Sample s;
    s.triplet = ds->Get(i);
    auto src = Measure(s.triplet.source, *embedder, fps);
    auto tgt = Measure(s.triplet.target, *embedder, fps);
    for (const absl::Status& st : {src.status(), tgt.status()})
      if (!st.ok()) return absl::Status(st.code(), absl::StrFormat("sample %s: %s", s.triplet.info.id, st.message()));
    s.source = std::move(src->joints), s.source_emb = std::move(src->emb);
    s.target = std::move(tgt->joints), s.target_emb = std::move(tgt->emb);
    if (s.triplet.has_labels) {
      // A changed rotation moves the joints below it, not the joint itself:
      // the local points of the changed body joints and their descendants
      // (joints are in topological order); a changed root (path, facing,
      // tilt) counts the world points of the whole body. Preservation: the
      // local points of the other body joints, and the root's world
      // position (point 0) when the root is not changed.
      std::array<bool, motion::kNumJoints> moved{};
      for (int j = 1; j < motion::kNumJoints; ++j) {
        const int parent = motion::kJointParents[j];
        moved[j] = s.triplet.changed_joints[j] != 0 || (parent > 0 && (moved[parent] || s.triplet.changed_joints[parent]));
        s.changed[j] = moved[j];
        s.kept[j] = !moved[j];
      }
      if (s.triplet.changed_joints[0])
        for (int j = 0; j < motion::kNumJoints; ++j) s.changed[kWorldPoint0 + j] = true;
      else
        s.kept[0] = true;  // an unchanged root: its path and height must be kept too
      for (int p = 0; p < kNumEvalPoints; ++p) s.has_changed |= s.changed[p], s.has_kept |= s.kept[p];
      if (s.has_changed) s.source_distance = AlignedJointDistance(s.source, s.target, s.changed, options.band);
    }
    if (!options.motions_dir.empty())
      for (const auto& [folder, f] : {std::pair<const char*, const motion::Features*>{"source", &s.triplet.source},
                                      {"target", &s.triplet.target}})
        if (absl::Status st = DumpMotion(options.motions_dir, folder, s.triplet.info.id, *f); !st.ok()) return st;
    samples.push_back(std::move(s));
  }

  EvalReport report;
  report.dataset = dataset_dir;
  report.split = options.split;
  report.embedder = embedder->name();
  report.samples = static_cast<int>(samples.size());
  for (const Sample& s : samples) {
    report.sample_ids.push_back(s.triplet.info.id);
    report.sample_families.push_back(s.triplet.info.family);
    report.sample_instructions.push_back(s.triplet.info.instruction);
  }
  report.options = options;
  // Reference rows: generated = target; generated = source; generated = the
  // source retimed to the target's frame count (what a model with
  // retime_source returns when it copies its input: the ceiling of a pure
  // tempo change, and the same as identity where the lengths agree).
  const char* kReferenceNames[] = {"ground truth", "identity (source)",
                                   "identity retimed (source at the target's length)"};
  for (int ref = 0; ref < 3; ++ref) {
    std::vector<EvalJoints> joints;
    Embeddings emb;
    for (const Sample& s : samples) {
      if (ref == 2 && s.triplet.source.num_frames != s.triplet.target.num_frames) {
        auto rt = motion::RetimeFeatures(s.triplet.source, s.triplet.target.num_frames,
                                         motion::Skeleton::Default());
        auto m = rt.ok() ? Measure(*rt, *embedder, fps) : rt.status();
        if (!m.ok())
          return absl::Status(m.status().code(), absl::StrFormat("sample %s: the retimed source: %s",
                                                                 s.triplet.info.id, m.status().message()));
        joints.push_back(std::move(m->joints));
        emb.push_back(std::move(m->emb));
        continue;
      }
      joints.push_back(ref == 0 ? s.target : s.source);
      emb.push_back(ref == 0 ? s.target_emb : s.source_emb);
    }
    auto row = Score(samples, joints, emb, {}, options);
    if (!row.ok()) return row.status();
    row->name = kReferenceNames[ref];
    row->kind = "reference";
    report.rows.push_back(*row);
  }
  int done = 0;
  const int total = static_cast<int>(model_dirs.size() * options.samplings.size() * samples.size());
  int model_number = 0;
  for (const std::string& dir : model_dirs) {
    ++model_number;
    auto ck = nn::LoadCheckpoint(dir);
    if (!ck.ok()) return ck.status();
    const std::string name = ck->config.name;
    auto eng = engine::Engine::Create(*std::move(ck), options.engine);
    if (!eng.ok()) return eng.status();
    for (const Sampling& sampling : options.samplings) {
      const auto start = std::chrono::steady_clock::now();
      std::vector<engine::EditResult> results;
      if (absl::Status st = Generate(**eng, samples, sampling, options, &done, total, &results); !st.ok()) return st;
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::vector<EvalJoints> joints;
      Embeddings emb;
      std::vector<std::vector<float>> change;
      for (size_t i = 0; i < results.size(); ++i) {
        auto m = Measure(results[i].features, *embedder, fps);
        if (!m.ok())
          return absl::InternalError(absl::StrFormat("%s on sample %s produced an undecodable motion: %s", name,
                                                     samples[i].triplet.info.id, m.status().message()));
        joints.push_back(std::move(m->joints));
        emb.push_back(std::move(m->emb));
        change.push_back(results[i].joint_change);
        if (!options.motions_dir.empty())
          if (absl::Status st = DumpMotion(options.motions_dir, RowFolderName(model_number, sampling.Name()),
                                           samples[i].triplet.info.id, results[i].features);
              !st.ok())
            return st;
      }
      auto row = Score(samples, joints, emb, change, options);
      if (!row.ok()) return row.status();
      row->name = name;
      row->kind = "model";
      row->sampling = sampling.Name();
      row->checkpoint = dir;
      row->seconds = seconds;
      report.rows.push_back(*row);
    }
  }
  return report;
}

std::string ReportToJson(const EvalReport& r) {
  json rows = json::array();
  for (const MetricRow& m : r.rows) {
    json j = {{"name", m.name}, {"kind", m.kind}, {"sampling", m.sampling}, {"checkpoint", m.checkpoint},
              {"g2t_batch", ScoresJson(m.g2t_batch)}, {"g2s_batch", ScoresJson(m.g2s_batch)},
              {"g2t_all", ScoresJson(m.g2t_all)}, {"g2s_all", ScoresJson(m.g2s_all)}, {"fid", m.fid},
              {"edit_success", m.edit_success}, {"edit_success_n", m.edit_success_n},
              {"preservation_cm", m.preservation_cm}, {"preservation_n", m.preservation_n},
              {"success_by_family", m.success_by_family}, {"success_held_out_phrasing", m.success_held_out},
              {"success_seen_phrasing", m.success_seen}, {"seconds", m.seconds}};
    j["joint_auc"] = m.joint_auc ? json(*m.joint_auc) : json(nullptr);
    j["changed_cm"] = m.changed_cm;
    j["kept_cm"] = m.kept_cm;
    rows.push_back(j);
  }
  std::vector<std::string> samplings;
  for (const Sampling& s : r.options.samplings) samplings.push_back(s.Name());
  json out = {{"format", "motionedit-eval/1"}, {"dataset", r.dataset}, {"split", r.split},
              {"samples", r.samples}, {"skip", r.options.skip}, {"embedder", r.embedder}, {"samplings", samplings},
              {"retrieval_batch", r.options.retrieval_batch}, {"seed", r.options.seed},
              {"alignment_band_frames", r.options.band}, {"rows", rows}};
  json per = json::array();
  for (size_t i = 0; i < r.sample_ids.size(); ++i)
    per.push_back({{"id", r.sample_ids[i]}, {"family", r.sample_families[i]}, {"instruction", r.sample_instructions[i]}});
  out["triplets"] = per;
  return out.dump(2);
}

std::string ReportToMarkdown(const EvalReport& r) {
  std::string md = absl::StrFormat(
      "Split `%s` of `%s`: %d triplets%s; embedder `%s`; retrieval within shuffled batches of %d (seed %d) "
      "and over all %d; alignment band ±%d frames.\n\n",
      r.split, r.dataset, r.samples,
      r.options.skip > 0 ? absl::StrFormat(" (after the first %d)", r.options.skip) : "", r.embedder, r.options.retrieval_batch, r.options.seed, r.samples, r.options.band);
  auto label = [](const MetricRow& m) { return m.sampling.empty() ? m.name : m.name + " (" + m.sampling + ")"; };
  md += "| | G2T R@1 | R@2 | R@3 | AvgR | G2S R@1 | R@2 | R@3 | AvgR | FID | edit success % | preservation cm | joint AUC |\n";
  md += "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const MetricRow& m : r.rows) {
    md += absl::StrFormat("| %s | %.1f | %.1f | %.1f | %.2f | %.1f | %.1f | %.1f | %.2f | %.3f | %.1f | %.2f | %s |\n",
                          label(m), m.g2t_batch.r1, m.g2t_batch.r2, m.g2t_batch.r3, m.g2t_batch.avg_rank,
                          m.g2s_batch.r1, m.g2s_batch.r2, m.g2s_batch.r3, m.g2s_batch.avg_rank, m.fid, m.edit_success,
                          m.preservation_cm, m.joint_auc ? absl::StrFormat("%.3f", *m.joint_auc) : "–");
  }
  md += absl::StrFormat("\nWhole set (%d candidates per query):\n\n", r.samples);
  md += "| | G2T R@1 | R@2 | R@3 | AvgR | G2S R@1 | R@2 | R@3 | AvgR | seconds |\n";
  md += "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const MetricRow& m : r.rows)
    md += absl::StrFormat("| %s | %.1f | %.1f | %.1f | %.2f | %.1f | %.1f | %.1f | %.2f | %s |\n", label(m),
                          m.g2t_all.r1, m.g2t_all.r2, m.g2t_all.r3, m.g2t_all.avg_rank, m.g2s_all.r1, m.g2s_all.r2,
                          m.g2s_all.r3, m.g2s_all.avg_rank, m.kind == "model" ? absl::StrFormat("%.0f", m.seconds) : "–");
  // Edit success by family (model rows and identity).
  std::vector<std::string> families;
  for (const auto& [f, v] : r.rows.front().success_by_family) families.push_back(f);
  md += "\nEdit success by family, % (and by phrasing: seen in training / held out; ground truth fails where the source already equals the target on the changed joints):\n\n| |";
  for (const auto& f : families) md += " " + f + " |";
  md += " seen | held out |\n|---|";
  for (size_t i = 0; i < families.size() + 2; ++i) md += "---:|";
  md += "\n";
  for (const MetricRow& m : r.rows) {
    md += "| " + label(m) + " |";
    for (const auto& f : families) {
      auto it = m.success_by_family.find(f);
      md += it == m.success_by_family.end() ? " – |" : absl::StrFormat(" %.0f |", it->second);
    }
    md += absl::StrFormat(" %.0f | %.0f |\n", m.success_seen, m.success_held_out);
  }
  return md;
}

}  // namespace motionedit::eval
