#include "model/eval/probe.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <set>

#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "model/eval/motion_dump.h"
#include "model/motion/features.h"
#include "model/motion/kinematics.h"
#include "model/motion/motion_file.h"
#include "model/motion/resample.h"
#include "model/nn/checkpoint.h"
#include "nlohmann/json.hpp"

namespace motionedit::eval {
namespace {

using json = nlohmann::json;
constexpr int kPelvis = 0, kLeftWrist = 20, kRightWrist = 21;

double Z(const std::vector<double>& xyz, int frame, int joint) {
  return xyz[(static_cast<size_t>(frame) * motion::kNumJoints + joint) * 3 + 2];
}

// RMS distance from its mean of a wrist's position relative to the pelvis.
double Spread(const std::vector<double>& xyz, int frames, int joint) {
  std::vector<double> rel(static_cast<size_t>(frames) * 3);
  double mean[3] = {0, 0, 0};
  for (int f = 0; f < frames; ++f)
    for (int k = 0; k < 3; ++k) {
      const size_t base = static_cast<size_t>(f) * motion::kNumJoints * 3;
      rel[f * 3 + k] = xyz[base + joint * 3 + k] - xyz[base + kPelvis * 3 + k];
      mean[k] += rel[f * 3 + k] / frames;
    }
  double ss = 0;
  for (int f = 0; f < frames; ++f)
    for (int k = 0; k < 3; ++k) ss += (rel[f * 3 + k] - mean[k]) * (rel[f * 3 + k] - mean[k]);
  return std::sqrt(ss / frames);
}

}  // namespace

const std::vector<std::string>& ProbeMeasures() {
  static const std::vector<std::string> kMeasures = {"left_wrist_height", "right_wrist_height", "pelvis_min_height",
                                                     "path_length",       "heading_change",     "arm_motion"};
  return kMeasures;
}

absl::StatusOr<double> Measure(const std::string& measure, const motion::Motion& m) {
  if (m.num_frames < 1) return absl::InvalidArgumentError("measure: the motion has no frames");
  const int n = m.num_frames;
  if (measure == "path_length") {
    if (absl::Status s = motion::ValidateMotion(m); !s.ok()) return s;
    double len = 0;
    for (int f = 1; f < n; ++f) {
      const motion::Vec3 a = m.Translation(f - 1), b = m.Translation(f);
      len += std::hypot(b.x - a.x, b.y - a.y);
    }
    return len;
  }
  if (measure == "heading_change") {
    if (absl::Status s = motion::ValidateMotion(m); !s.ok()) return s;
    double total = 0, prev = motion::HeadingOf(motion::AxisAngleToMatrix(m.Rotation(0, 0)));
    for (int f = 1; f < n; ++f) {
      const double h = motion::HeadingOf(motion::AxisAngleToMatrix(m.Rotation(f, 0)));
      total += std::remainder(h - prev, 2 * M_PI);
      prev = h;
    }
    return total * 180.0 / M_PI;
  }
  auto xyz = motion::ForwardKinematics(motion::Skeleton::Default(), m);
  if (!xyz.ok()) return xyz.status();
  if (measure == "left_wrist_height" || measure == "right_wrist_height") {
    const int j = measure == "left_wrist_height" ? kLeftWrist : kRightWrist;
    double sum = 0;
    for (int f = 0; f < n; ++f) sum += Z(*xyz, f, j) - Z(*xyz, f, kPelvis);
    return sum / n;
  }
  if (measure == "pelvis_min_height") {
    double lo = Z(*xyz, 0, kPelvis);
    for (int f = 1; f < n; ++f) lo = std::min(lo, Z(*xyz, f, kPelvis));
    return lo;
  }
  if (measure == "arm_motion") return 0.5 * (Spread(*xyz, n, kLeftWrist) + Spread(*xyz, n, kRightWrist));
  return absl::InvalidArgumentError(absl::StrFormat("unknown probe measure '%s'", measure));
}

absl::StatusOr<std::vector<ProbeCheck>> LoadProbeChecks(const std::string& samples_dir) {
  const std::string path = samples_dir + "/samples.json";
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrFormat("cannot read %s", path));
  std::vector<ProbeCheck> out;
  try {
    const json j = json::parse(in);
    if (!j.contains("checks") || !j["checks"].is_array())
      return absl::InvalidArgumentError(absl::StrFormat("%s: no \"checks\" array", path));
    for (size_t i = 0; i < j["checks"].size(); ++i) {
      const json& c = j["checks"][i];
      ProbeCheck p;
      p.file = c.at("file").get<std::string>();
      p.instruction = c.at("instruction").get<std::string>();
      p.measure = c.at("measure").get<std::string>();
      const std::string dir = c.at("direction").get<std::string>();
      p.min_change = c.at("min_change").get<double>();
      const auto& ms = ProbeMeasures();
      if (std::find(ms.begin(), ms.end(), p.measure) == ms.end())
        return absl::InvalidArgumentError(absl::StrFormat("%s: check %d: unknown measure '%s'", path, i, p.measure));
      if (dir != "+" && dir != "-")
        return absl::InvalidArgumentError(absl::StrFormat("%s: check %d: direction must be \"+\" or \"-\"", path, i));
      if (!(p.min_change >= 0))
        return absl::InvalidArgumentError(absl::StrFormat("%s: check %d: min_change must be >= 0", path, i));
      p.direction = dir == "+" ? 1 : -1;
      out.push_back(p);
    }
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(absl::StrFormat("%s: %s", path, e.what()));
  }
  if (out.empty()) return absl::InvalidArgumentError(absl::StrFormat("%s: no checks", path));
  return out;
}

absl::StatusOr<std::vector<ProbeResult>> RunProbes(const std::string& model_dir, const std::string& samples_dir,
                                                   const ProbeOptions& options) {
  if (options.seeds < 1) return absl::InvalidArgumentError("probe: seeds must be >= 1");
  auto checks = LoadProbeChecks(samples_dir);
  if (!checks.ok()) return checks.status();
  auto ck = nn::LoadCheckpoint(model_dir);
  if (!ck.ok()) return ck.status();
  const data::FeatureStats stats = ck->stats;
  auto eng = engine::Engine::Create(*std::move(ck), options.engine);
  if (!eng.ok()) return eng.status();
  std::vector<ProbeResult> results;
  // Each sample file, read, resampled and encoded once.
  struct Sample {
    motion::Motion at_rate;  // at the model's frame rate
    motion::Features features;
    motion::Placement placement;
    data::FeatureDeviation deviation;
  };
  std::map<std::string, Sample> samples;
  std::map<int64_t, size_t> slot_to_result;
  for (const ProbeCheck& c : *checks) {
    ProbeResult r;
    r.check = c;
    auto it = samples.find(c.file);
    if (it == samples.end()) {
      const std::string path = samples_dir + "/" + c.file;
      auto m = motion::ReadMotionFile(path);
      if (!m.ok()) return absl::Status(m.status().code(), absl::StrFormat("%s: %s", path, m.status().message()));
      auto resampled = motion::Resample(*m, engine::kModelFps);
      if (!resampled.ok()) return resampled.status();
      auto f = motion::EncodeFeatures(*resampled, motion::Skeleton::Default());
      if (!f.ok()) return f.status();
      const motion::Placement placement = motion::PlacementOf(*resampled);
      const data::FeatureDeviation deviation = data::LargestDeviation(stats, *f);
      it = samples.emplace(c.file, Sample{*std::move(resampled), *std::move(f), placement, deviation}).first;
    }
    r.source_deviation = it->second.deviation;
    auto source = Measure(c.measure, it->second.at_rate);
    if (!source.ok()) return source.status();
    r.source = *source;
    results.push_back(r);
  }
  // One slot per (check, seed), all denoised together.
  for (size_t i = 0; i < results.size(); ++i) {
    results[i].edited.assign(options.seeds, 0);
    for (int s = 0; s < options.seeds; ++s) {
      engine::EditRequest req;
      req.id = absl::StrFormat("%s: %s (seed %d)", results[i].check.file, results[i].check.instruction, s + 1);
      const Sample& sample = samples.at(results[i].check.file);
      req.source = sample.features;
      req.placement = sample.placement;
      req.instruction = results[i].check.instruction;
      req.sampler = options.sampling.sampler;
      req.steps = options.sampling.steps;
      req.guidance_text = options.sampling.guidance_text;
      req.guidance_motion = options.sampling.guidance_motion;
      req.seed = static_cast<uint64_t>(s + 1);
      auto slot = (*eng)->Add(req);
      if (!slot.ok()) return absl::Status(slot.status().code(), absl::StrFormat("%s: %s", req.id, slot.status().message()));
      slot_to_result[*slot] = i * options.seeds + s;
    }
  }
  size_t finished = 0;
  while (finished < slot_to_result.size()) {
    for (engine::SlotEvent& ev : (*eng)->Step()) {
      if (!ev.error.ok()) return absl::Status(ev.error.code(), absl::StrFormat("%s: %s", ev.id, ev.error.message()));
      if (!ev.result) continue;
      const size_t k = slot_to_result.at(ev.slot);
      ProbeResult& r = results[k / options.seeds];
      auto v = Measure(r.check.measure, ev.result->motion);
      if (!v.ok()) return absl::InternalError(absl::StrFormat("%s: %s", ev.id, v.status().message()));
      r.edited[k % options.seeds] = *v;
      if (!options.motions_dir.empty()) {
        const std::string stem = std::filesystem::path(r.check.file).stem().string();
        const std::string name = absl::StrFormat("%s-seed%d", absl::StrReplaceAll(r.check.instruction, {{" ", "_"}, {"/", "_"}}),
                                                 k % options.seeds + 1);
        if (absl::Status st = DumpMotion(options.motions_dir, stem, name, ev.result->features); !st.ok()) return st;
      }
      r.passed += r.check.direction * (*v - r.source) >= r.check.min_change;
      ++finished;
    }
  }
  return results;
}

std::string ProbesToMarkdown(const std::vector<ProbeResult>& results, const std::string& model_name,
                             const std::string& sampling) {
  std::string md = absl::StrFormat("Probes of %s (%s) on assets/samples: the measure on the source, its mean "
                                   "change after the edit, and the seeds that moved it as expected.\n\n",
                                   model_name, sampling);
  md += "| sample | instruction | measure | expected | source | mean change | seeds passed | pass |\n";
  md += "|---|---|---|---:|---:|---:|---:|---|\n";
  int ok = 0;
  for (const ProbeResult& r : results) {
    const double mean = std::accumulate(r.edited.begin(), r.edited.end(), 0.0) / std::max<size_t>(1, r.edited.size());
    absl::StrAppendFormat(&md, "| %s | %s | %s | %s%g | %.3f | %+.3f | %d/%d | %s |\n", r.check.file,
                          r.check.instruction, r.check.measure, r.check.direction > 0 ? "≥ +" : "≤ −",
                          r.check.min_change, r.source, mean - r.source, r.passed, r.edited.size(),
                          r.ok() ? "yes" : "no");
    ok += r.ok();
  }
  absl::StrAppendFormat(&md, "\n%d of %d checks pass.\n", ok, results.size());
  // Each sample once: its farthest feature from the training data.
  std::string deviations;
  std::set<std::string> seen;
  for (const ProbeResult& r : results) {
    if (!seen.insert(r.check.file).second || r.source_deviation.dim < 0) continue;
    absl::StrAppendFormat(&deviations, "%s%s %.1f (%s, frame %d)", deviations.empty() ? "" : "; ", r.check.file,
                          r.source_deviation.z, motion::FeatureDimName(r.source_deviation.dim),
                          r.source_deviation.frame);
  }
  if (!deviations.empty())
    absl::StrAppendFormat(&md, "Farthest source feature from the training data, |x − mean| / std: %s.\n", deviations);
  return md;
}

}  // namespace motionedit::eval
