// Edit-effect probes on motions the generator did not make (assets/samples,
// docs/evaluation.md "Probes"): each check names a sample file, an
// instruction, a measure of the motion (e.g. the left wrist's height above
// the pelvis) and the direction the edit should move it by at least a
// minimum. The model edits the sample with several seeds; a check passes when
// a majority of them move the measure that way by that much.
//
// Plain value types and free functions; RunProbes owns its engine and is
// thread-compatible (call it from one thread).
#ifndef MOTIONEDIT_MODEL_EVAL_PROBE_H_
#define MOTIONEDIT_MODEL_EVAL_PROBE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "model/data/stats.h"
#include "model/engine/engine.h"
#include "model/eval/evaluate.h"
#include "model/motion/motion.h"

namespace motionedit::eval {

struct ProbeCheck {
  std::string file;         // sample file, relative to the samples folder
  std::string instruction;
  std::string measure;      // one of ProbeMeasures()
  int direction = 1;        // +1: the edit should raise the measure, -1: lower it
  double min_change = 0;    // in the measure's unit
};

// The measures, computed by forward kinematics on the default skeleton
// (world z-up, metres; degrees for headings):
//   left_wrist_height, right_wrist_height  mean height above the pelvis
//   pelvis_min_height                      lowest pelvis height
//   path_length                            ground distance the pelvis travels
//   heading_change                         last heading minus first, unwrapped, CCW positive
//   arm_motion                             mean over both wrists of the spread (RMS
//                                          distance from their mean) of the
//                                          wrist's position relative to the pelvis
const std::vector<std::string>& ProbeMeasures();
absl::StatusOr<double> Measure(const std::string& measure, const motion::Motion& motion);

// Reads the "checks" of SAMPLES/samples.json: [{"file", "instruction",
// "measure", "direction": "+"|"-", "min_change"}, ...]. Errors name the entry.
absl::StatusOr<std::vector<ProbeCheck>> LoadProbeChecks(const std::string& samples_dir);

struct ProbeOptions {
  Sampling sampling;        // dpmpp2m-20 with the model's guidance by default
  int seeds = 3;            // edits per check (seeds 1..seeds)
  engine::EngineOptions engine;
  // Non-empty: write every edit there as SAMPLE/INSTRUCTION-seedK.npz
  // (spaces in the instruction made '_'; motion_dump.h).
  std::string motions_dir;
};

struct ProbeResult {
  ProbeCheck check;
  double source = 0;                // the measure on the source (at the model's frame rate)
  std::vector<double> edited;       // per seed
  int passed = 0;                   // seeds that moved the measure enough
  // How far the sample lies outside the model's training features (its
  // statistics): far out (tens of std) is where edits stop following the
  // instruction (docs/evaluation.md "Probes").
  data::FeatureDeviation source_deviation;
  bool ok() const { return 2 * passed > static_cast<int>(edited.size()); }
};

absl::StatusOr<std::vector<ProbeResult>> RunProbes(const std::string& model_dir, const std::string& samples_dir,
                                                   const ProbeOptions& options);
std::string ProbesToMarkdown(const std::vector<ProbeResult>& results, const std::string& model_name,
                             const std::string& sampling);

}  // namespace motionedit::eval

#endif  // MOTIONEDIT_MODEL_EVAL_PROBE_H_
