#include "model/tools/probe_command.h"

#include <cstdio>
#include <fstream>
#include <string>

#include "absl/flags/declare.h"
#include "absl/flags/flag.h"
#include "model/eval/probe.h"
#include "model/nn/checkpoint.h"

ABSL_DECLARE_FLAG(std::string, model);
ABSL_DECLARE_FLAG(std::string, sampling);
ABSL_DECLARE_FLAG(std::string, out);
ABSL_DECLARE_FLAG(std::string, device);
ABSL_DECLARE_FLAG(int, threads);

ABSL_DECLARE_FLAG(bool, anchor_to_floor);  // eval_command.cc
ABSL_DECLARE_FLAG(std::string, motions);   // eval_command.cc

ABSL_FLAG(std::string, probes, "assets/probes", "probe: the probe folder with cases.json and its motions");
ABSL_FLAG(int, seeds, 3, "probe: edits per case");
ABSL_FLAG(bool, training_wording, false,
          "probe: word every case with its intent's first training phrasing instead of its own (a diagnostic: "
          "what fails then is the edit, not the wording)");
ABSL_FLAG(double, min_success, 1.0, "probe: exit 3 when fewer than this share of the cases pass (0..1)");

namespace motionedit::tools {

const char kProbeUsage[] =
    "  probe --model DIR [--probes assets/probes] [--sampling dpmpp2m-20] [--seeds 3] [--out FILE.md]\n"
    "        [--min_success 1] [--motions DIR] [--anchor_to_floor=false] [--training_wording]\n"
    "      edit the probe motions and judge each edit as a user would (docs/evaluation.md)\n"
    "      (exit 0 when at least --min_success of the cases pass, 3 otherwise)\n";

int RunProbeCommand(const std::vector<std::string>& args) {
  auto fail = [](int code, const std::string& m) {
    std::fprintf(stderr, "motionedit-train probe: error: %s\n", m.c_str());
    return code;
  };
  if (!args.empty()) return fail(2, "unexpected argument '" + args[0] + "'");
  const std::string model = absl::GetFlag(FLAGS_model);
  if (model.empty()) return fail(2, "--model is required");
  const std::string probes = absl::GetFlag(FLAGS_probes);
  const double min_success = absl::GetFlag(FLAGS_min_success);
  if (!(min_success >= 0 && min_success <= 1)) return fail(2, "--min_success must be between 0 and 1");
  eval::ProbeOptions options;
  auto sampling = eval::ParseSamplings(absl::GetFlag(FLAGS_sampling));
  if (!sampling.ok()) return fail(2, std::string(sampling.status().message()));
  if (sampling->size() != 1) return fail(2, "probe takes one --sampling setting");
  options.sampling = sampling->front();
  options.seeds = absl::GetFlag(FLAGS_seeds);
  if (options.seeds < 1) return fail(2, "--seeds must be >= 1");
  options.engine.device = absl::GetFlag(FLAGS_device).empty() ? "cpu" : absl::GetFlag(FLAGS_device);
  options.engine.threads = absl::GetFlag(FLAGS_threads);
  options.engine.anchor_to_floor = absl::GetFlag(FLAGS_anchor_to_floor);
  options.motions_dir = absl::GetFlag(FLAGS_motions);
  options.training_wording = absl::GetFlag(FLAGS_training_wording);
  auto results = eval::RunProbes(model, probes, options);
  if (!results.ok()) return fail(1, std::string(results.status().message()));
  auto config = nn::LoadModelConfig(model + "/config.json");
  std::string md = eval::ProbesToMarkdown(*results, config.ok() ? config->name : model, options.sampling.Name());
  if (options.training_wording)
    md = "Every case worded with its intent's first training phrasing (--training_wording), not its own.\n\n" + md;
  std::printf("%s", md.c_str());
  if (const std::string out = absl::GetFlag(FLAGS_out); !out.empty()) {
    std::ofstream f(out);
    f << md;
    if (!f) return fail(1, "cannot write " + out);
  }
  return eval::ProbeSuccess(*results) + 1e-9 >= min_success ? 0 : 3;
}

}  // namespace motionedit::tools
