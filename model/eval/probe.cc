#include "model/eval/probe.h"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "model/data/edits.h"
#include "model/eval/motion_dump.h"
#include "model/motion/features.h"
#include "model/motion/motion_file.h"
#include "model/motion/resample.h"
#include "model/nn/checkpoint.h"
#include "nlohmann/json.hpp"

namespace motionedit::eval {
namespace {

using json = nlohmann::json;

std::string Normalise(const std::string& s) {
  std::string out;
  for (char c : absl::AsciiStrToLower(s)) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else {
      out += c;
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == '.' || out.back() == '!' || out.back() == '?'))
    out.pop_back();
  return out;
}

}  // namespace

bool IsTrainingWording(const std::string& instruction) {
  static const std::set<std::string>* const kWordings = [] {
    auto* set = new std::set<std::string>;
    for (size_t f = 0; f < data::AllEditFamilies().size(); ++f)
      for (const std::string& w : data::TrainingWordings(static_cast<int>(f))) set->insert(Normalise(w));
    return set;
  }();
  return kWordings->count(Normalise(instruction)) > 0;
}

std::string TrainingWordingOf(ProbeIntent intent, int side) {
  const std::string family = intent == ProbeIntent::kWaveHigher ? "raise_arm" : ProbeIntentName(intent);
  const absl::StatusOr<int> f = data::EditFamilyIndex(family);
  // Every intent but wave_higher is named after its family (tested).
  if (!f.ok()) return "";
  // TrainingWordings lists each phrasing for the left arm, hand, leg, foot, then the right.
  return data::TrainingWordings(*f)[side == 1 ? 4 : 0];
}

absl::StatusOr<std::vector<ProbeCase>> LoadProbeCases(const std::string& dir) {
  const std::string path = dir + "/cases.json";
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrFormat("cannot read %s", path));
  std::vector<ProbeCase> out;
  try {
    const json j = json::parse(in);
    if (!j.contains("cases") || !j["cases"].is_array())
      return absl::InvalidArgumentError(absl::StrFormat("%s: no \"cases\" array", path));
    for (size_t i = 0; i < j["cases"].size(); ++i) {
      const json& c = j["cases"][i];
      auto bad = [&](const std::string& why) {
        return absl::InvalidArgumentError(absl::StrFormat("%s: case %d: %s", path, i, why));
      };
      for (const char* key : {"file", "instruction", "intent"})
        if (!c.contains(key) || !c[key].is_string()) return bad(absl::StrFormat("\"%s\" must be a string", key));
      ProbeCase p;
      p.file = c["file"].get<std::string>();
      p.instruction = c["instruction"].get<std::string>();
      if (p.instruction.empty()) return bad("empty instruction");
      auto intent = ParseProbeIntent(c["intent"].get<std::string>());
      if (!intent.ok()) return bad(std::string(intent.status().message()));
      p.intent = *intent;
      const std::string side = c.value("side", "");
      if (side == "left") p.side = 0;
      else if (side == "right") p.side = 1;
      else if (!side.empty()) return bad(absl::StrFormat("side must be \"left\", \"right\" or \"\", got \"%s\"", side));
      if (IntentHasSide(p.intent) && p.side < 0) return bad(absl::StrFormat("intent %s needs a side", c["intent"].get<std::string>()));
      p.novel_wording = !IsTrainingWording(p.instruction);
      out.push_back(p);
    }
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(absl::StrFormat("%s: %s", path, e.what()));
  }
  if (out.empty()) return absl::InvalidArgumentError(absl::StrFormat("%s: no cases", path));
  return out;
}

absl::StatusOr<std::vector<ProbeResult>> RunProbes(const std::string& model_dir, const std::string& probe_dir,
                                                   const ProbeOptions& options) {
  if (options.seeds < 1) return absl::InvalidArgumentError("probe: seeds must be >= 1");
  auto cases = LoadProbeCases(probe_dir);
  if (!cases.ok()) return cases.status();
  if (options.training_wording)
    for (ProbeCase& c : *cases) {
      c.instruction = TrainingWordingOf(c.intent, c.side);
      c.novel_wording = false;
    }
  auto ck = nn::LoadCheckpoint(model_dir);
  if (!ck.ok()) return ck.status();
  const data::FeatureStats stats = ck->stats;
  auto eng = engine::Engine::Create(*std::move(ck), options.engine);
  if (!eng.ok()) return eng.status();
  // Each motion file, read, resampled and encoded once.
  struct Sample {
    motion::Motion at_rate;  // at the model's frame rate
    motion::Features features;
    motion::Placement placement;
    data::FeatureDeviation deviation;
    data::SourceDistance distance;
  };
  std::map<std::string, Sample> samples;
  std::vector<ProbeResult> results;
  for (const ProbeCase& c : *cases) {
    if (samples.find(c.file) == samples.end()) {
      const std::string path = probe_dir + "/" + c.file;
      auto m = motion::ReadMotionFile(path);
      if (!m.ok()) return absl::Status(m.status().code(), absl::StrFormat("%s: %s", path, m.status().message()));
      auto resampled = motion::Resample(*m, engine::kModelFps);
      if (!resampled.ok()) return resampled.status();
      auto f = motion::EncodeFeatures(*resampled, motion::Skeleton::Default());
      if (!f.ok()) return f.status();
      const motion::Placement placement = motion::PlacementOf(*resampled);
      const data::FeatureDeviation deviation = data::LargestDeviation(stats, *f);
      const data::SourceDistance distance = data::ComputeSourceDistance(stats, *f);
      samples.emplace(c.file, Sample{*std::move(resampled), *std::move(f), placement, deviation, distance});
    }
    ProbeResult r;
    r.probe = c;
    r.source_deviation = samples.at(c.file).deviation;
    r.source_distance = samples.at(c.file).distance;
    results.push_back(r);
  }
  // One slot per (case, seed), all denoised together.
  std::vector<std::vector<motion::Motion>> edited(results.size(), std::vector<motion::Motion>(options.seeds));
  std::map<int64_t, size_t> slot_to_edit;
  for (size_t i = 0; i < results.size(); ++i) {
    const ProbeCase& c = results[i].probe;
    for (int s = 0; s < options.seeds; ++s) {
      engine::EditRequest req;
      req.id = absl::StrFormat("%s: %s (seed %d)", c.file, c.instruction, s + 1);
      const Sample& sample = samples.at(c.file);
      req.source = sample.features;
      req.placement = sample.placement;
      req.instruction = c.instruction;
      req.sampler = options.sampling.sampler;
      req.steps = options.sampling.steps;
      req.guidance_text = options.sampling.guidance_text;
      req.guidance_motion = options.sampling.guidance_motion;
      req.seed = static_cast<uint64_t>(s + 1);
      auto slot = (*eng)->Add(req);
      if (!slot.ok()) return absl::Status(slot.status().code(), absl::StrFormat("%s: %s", req.id, slot.status().message()));
      slot_to_edit[*slot] = i * options.seeds + s;
    }
  }
  size_t finished = 0;
  while (finished < slot_to_edit.size()) {
    for (engine::SlotEvent& ev : (*eng)->Step()) {
      if (!ev.error.ok()) return absl::Status(ev.error.code(), absl::StrFormat("%s: %s", ev.id, ev.error.message()));
      if (!ev.result) continue;
      const size_t k = slot_to_edit.at(ev.slot);
      const ProbeCase& c = results[k / options.seeds].probe;
      edited[k / options.seeds][k % options.seeds] = ev.result->motion;
      if (!options.motions_dir.empty()) {
        const std::string stem = std::filesystem::path(c.file).stem().string();
        const std::string name = absl::StrFormat(
            "%s-seed%d", absl::StrReplaceAll(c.instruction, {{" ", "_"}, {"/", "_"}}), k % options.seeds + 1);
        if (absl::Status st = DumpMotion(options.motions_dir, stem, name, ev.result->features); !st.ok()) return st;
      }
      ++finished;
    }
  }
  // Each case's own check, then every contrasting case's edits against it.
  for (size_t i = 0; i < results.size(); ++i) {
    ProbeResult& r = results[i];
    const motion::Motion& source = samples.at(r.probe.file).at_rate;
    for (const motion::Motion& m : edited[i]) {
      auto j = JudgeEdit(r.probe.intent, r.probe.side, source, m);
      if (!j.ok()) return absl::Status(j.status().code(), absl::StrFormat("%s: %s", r.probe.file, j.status().message()));
      r.passed += j->pass;
      r.seeds.push_back(*std::move(j));
    }
    for (size_t k = 0; k < results.size(); ++k) {
      const ProbeCase& other = results[k].probe;
      if (k == i || other.file != r.probe.file || !Contrasts(r.probe.intent, r.probe.side, other.intent, other.side))
        continue;
      int passed = 0;
      for (const motion::Motion& m : edited[k]) {
        auto j = JudgeEdit(r.probe.intent, r.probe.side, source, m);
        if (!j.ok()) return j.status();
        passed += j->pass;
      }
      if (2 * passed > options.seeds)
        r.contrast_passed.push_back(absl::StrFormat("\"%s\" (%d/%d)", other.instruction, passed, options.seeds));
    }
  }
  return results;
}

double ProbeSuccess(const std::vector<ProbeResult>& results) {
  if (results.empty()) return 0;
  int ok = 0;
  for (const ProbeResult& r : results) ok += r.ok();
  return static_cast<double>(ok) / results.size();
}

std::string ProbesToMarkdown(const std::vector<ProbeResult>& results, const std::string& model_name,
                             const std::string& sampling) {
  std::string md = absl::StrFormat(
      "Probes of %s (%s): each case's asked-for change and what it must keep (first seed's measures), the seeds "
      "that passed, and contrasting cases whose edits passed this case's check too.\n\n",
      model_name, sampling);
  md += "| motion | instruction | intent | wording | first seed | seeds passed | contrast passed too | pass |\n";
  md += "|---|---|---|---|---|---:|---|---|\n";
  int ok = 0, novel = 0, novel_ok = 0;
  for (const ProbeResult& r : results) {
    const std::string intent = IntentHasSide(r.probe.intent)
                                   ? absl::StrFormat("%s %s", ProbeIntentName(r.probe.intent), r.probe.side == 0 ? "left" : "right")
                                   : ProbeIntentName(r.probe.intent);
    absl::StrAppendFormat(&md, "| %s | %s | %s | %s | %s | %d/%d | %s | %s |\n", r.probe.file, r.probe.instruction,
                          intent, r.probe.novel_wording ? "new" : "training", r.seeds.empty() ? "" : r.seeds[0].detail,
                          r.passed, r.seeds.size(), r.contrast_passed.empty() ? "–" : absl::StrJoin(r.contrast_passed, ", "),
                          r.ok() ? "yes" : "no");
    ok += r.ok();
    novel += r.probe.novel_wording;
    novel_ok += r.probe.novel_wording && r.ok();
  }
  absl::StrAppendFormat(&md, "\n%d of %d cases pass (%.1f %%); new wordings %d of %d, training wordings %d of %d.\n", ok,
                        results.size(), 100.0 * ProbeSuccess(results), novel_ok, novel, ok - novel_ok,
                        results.size() - novel);
  std::string deviations;
  std::set<std::string> seen;
  for (const ProbeResult& r : results) {
    if (!seen.insert(r.probe.file).second || r.source_deviation.dim < 0) continue;
    absl::StrAppendFormat(&deviations, "%s%s %.1f (%s, frame %d)", deviations.empty() ? "" : "; ", r.probe.file,
                          r.source_deviation.z, motion::FeatureDimName(r.source_deviation.dim),
                          r.source_deviation.frame);
  }
  if (!deviations.empty())
    absl::StrAppendFormat(&md, "Farthest source feature from the training data, |x − mean| / std: %s.\n", deviations);
  // Per source: its distance (the server's EditResult.source_distance) and its cases' passes.
  std::string distances;
  std::map<std::string, std::pair<int, int>> passes;  // file -> (passed, cases)
  for (const ProbeResult& r : results) {
    passes[r.probe.file].first += r.ok();
    ++passes[r.probe.file].second;
  }
  seen.clear();
  for (const ProbeResult& r : results) {
    if (!seen.insert(r.probe.file).second) continue;
    const int w = r.source_distance.worst();
    const auto [passed, cases] = passes.at(r.probe.file);
    absl::StrAppendFormat(&distances, "%s%s %.2f (%s%s; %d of %d pass)", distances.empty() ? "" : "; ", r.probe.file,
                          r.source_distance.group[w], data::JointGroupNames()[w],
                          r.source_distance.group[w] > data::kSourceDistanceWarn ? ", warned" : "", passed, cases);
  }
  absl::StrAppendFormat(&md, "Source distance, worst joint group (warned above %.1f): %s.\n", data::kSourceDistanceWarn,
                        distances);
  return md;
}

}  // namespace motionedit::eval
