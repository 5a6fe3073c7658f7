// User-grade probes (docs/evaluation.md "Probes"): motions the generator did
// not make (assets/probes, written by someone who had not read it), each with
// instructions a person would type and what they ask for (an intent and a
// side). The model edits each case with several seeds; probe_judge.h decides
// whether a user would call each edit done. A case passes when a majority of
// its seeds pass and no contrasting case on the same motion (left vs right,
// raise vs lower, faster vs slower, ...) passes its check by a majority too —
// an edit that ignores the instruction cannot pass both.
//
// Plain value types and free functions; RunProbes owns its engine and is
// thread-compatible (call it from one thread).
#ifndef MOTIONEDIT_MODEL_EVAL_PROBE_H_
#define MOTIONEDIT_MODEL_EVAL_PROBE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "model/data/source_distance.h"
#include "model/data/stats.h"
#include "model/engine/engine.h"
#include "model/eval/evaluate.h"
#include "model/eval/probe_judge.h"
#include "model/motion/motion.h"

namespace motionedit::eval {

struct ProbeCase {
  std::string file;  // motion file, relative to the probe folder
  std::string instruction;
  ProbeIntent intent = ProbeIntent::kRaiseArm;
  int side = -1;  // 0 left, 1 right, -1 none
  // No training phrasing of any family, filled in any way, reads like it.
  bool novel_wording = false;
};

// Whether `instruction` is, up to case, spacing and end punctuation, one of
// the training phrasings of an edit family (edits.h) filled with a side and a
// limb.
bool IsTrainingWording(const std::string& instruction);

// The first training phrasing of the edit family an intent asks for (wave
// higher: raise_arm), filled with `side` (0 left, 1 right, -1 none).
std::string TrainingWordingOf(ProbeIntent intent, int side);

// Reads DIR/cases.json: {"cases": [{"file", "instruction", "intent",
// "side": "left"|"right"|""}, ...]}. Errors name the entry and the field.
absl::StatusOr<std::vector<ProbeCase>> LoadProbeCases(const std::string& dir);

struct ProbeOptions {
  Sampling sampling;        // dpmpp2m-20 with the model's guidance by default
  int seeds = 3;            // edits per case (seeds 1..seeds)
  engine::EngineOptions engine;
  // A diagnostic: every case is worded with its intent's first training
  // phrasing (TrainingWordingOf) instead of its own, so that what fails with
  // a wording the model knows is the edit, not the text.
  bool training_wording = false;
  // Non-empty: write every edit there as FILE-STEM/INSTRUCTION-seedK.npz
  // (spaces in the instruction made '_'; motion_dump.h).
  std::string motions_dir;
};

struct ProbeResult {
  ProbeCase probe;
  std::vector<Judgement> seeds;     // the case's own check, per seed
  int passed = 0;                   // seeds that passed it
  // Contrasting cases whose edits passed this case's check ("instruction (2/3)").
  std::vector<std::string> contrast_passed;
  // How far the source lies outside the model's training features.
  data::FeatureDeviation source_deviation;
  // The server's source distance (RMS z per joint group) of the same source.
  data::SourceDistance source_distance;
  bool own_ok() const { return 2 * passed > static_cast<int>(seeds.size()); }
  bool ok() const { return own_ok() && contrast_passed.empty(); }
};

absl::StatusOr<std::vector<ProbeResult>> RunProbes(const std::string& model_dir, const std::string& probe_dir,
                                                   const ProbeOptions& options);
// Share of cases that pass, in [0, 1].
double ProbeSuccess(const std::vector<ProbeResult>& results);
std::string ProbesToMarkdown(const std::vector<ProbeResult>& results, const std::string& model_name,
                             const std::string& sampling);

}  // namespace motionedit::eval

#endif  // MOTIONEDIT_MODEL_EVAL_PROBE_H_
