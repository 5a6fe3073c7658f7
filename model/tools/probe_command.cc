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

ABSL_FLAG(std::string, samples, "assets/samples", "probe: the samples folder with samples.json");
ABSL_FLAG(int, seeds, 3, "probe: edits per check");

namespace motionedit::tools {

const char kProbeUsage[] =
    "  probe --model DIR [--samples DIR] [--sampling dpmpp2m-20] [--seeds 3] [--out FILE.md]\n"
    "        [--motions DIR] [--anchor_to_floor=false]\n"
    "      edit the hand-written samples and check each edit moves its measure the expected way\n"
    "      (exit 0 all pass, 3 some fail)\n";

int RunProbeCommand(const std::vector<std::string>& args) {
  auto fail = [](int code, const std::string& m) {
    std::fprintf(stderr, "motionedit-train probe: error: %s\n", m.c_str());
    return code;
  };
  if (!args.empty()) return fail(2, "unexpected argument '" + args[0] + "'");
  const std::string model = absl::GetFlag(FLAGS_model);
  if (model.empty()) return fail(2, "--model is required");
  const std::string samples = absl::GetFlag(FLAGS_samples);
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
  auto results = eval::RunProbes(model, samples, options);
  if (!results.ok()) return fail(1, std::string(results.status().message()));
  auto config = nn::LoadModelConfig(model + "/config.json");
  const std::string md =
      eval::ProbesToMarkdown(*results, config.ok() ? config->name : model, options.sampling.Name());
  std::printf("%s", md.c_str());
  if (const std::string out = absl::GetFlag(FLAGS_out); !out.empty()) {
    std::ofstream f(out);
    f << md;
    if (!f) return fail(1, "cannot write " + out);
  }
  for (const auto& r : *results)
    if (!r.ok()) return 3;
  return 0;
}

}  // namespace motionedit::tools
