#include "model/tools/eval_command.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "absl/flags/declare.h"
#include "absl/flags/flag.h"
#include "absl/strings/str_split.h"
#include "model/eval/evaluate.h"
#include "model/tools/progress_bar.h"

ABSL_DECLARE_FLAG(std::string, out);
ABSL_DECLARE_FLAG(int, threads);
ABSL_DECLARE_FLAG(bool, progress);
ABSL_DECLARE_FLAG(std::string, dataset);
ABSL_DECLARE_FLAG(std::string, device);
ABSL_DECLARE_FLAG(std::string, split);
ABSL_DECLARE_FLAG(uint64_t, seed);

ABSL_FLAG(std::string, model, "", "eval: checkpoint folder(s), comma-separated");
ABSL_FLAG(int, skip, 0, "eval: leave out the first N samples of the split (a slice disjoint from --limit N)");
ABSL_FLAG(int, limit, 0, "eval: evaluate the first N samples of the split, after --skip (0 = all)");
ABSL_FLAG(std::string, sampling, "dpmpp2m-20", "eval: sampler settings SAMPLER-STEPS[@TEXT:MOTION guidance], e.g. ddpm-300,dpmpp2m-20@2:1");
ABSL_FLAG(int, max_slots, 32, "eval: edits denoised together");
ABSL_FLAG(bool, anchor_to_floor, true, "eval: stand every edit on its source's floor (docs/engine.md)");
ABSL_FLAG(std::string, motions, "", "eval, probe: also write every edit (eval: and its source and target) as .npz under this folder");

namespace motionedit::tools {

const char kEvalUsage[] =
    "  eval --model DIR[,DIR...] --dataset DIR [--split test] [--skip N] [--limit N] [--sampling ddpm-300,dpmpp2m-20@2:1]\n"
    "       [--seed S] [--out DIR] [--device cpu|cuda] [--threads N] [--max_slots K]\n"
    "       [--motions DIR] [--anchor_to_floor=false]\n"
    "      evaluate models against ground truth and identity (docs/evaluation.md)\n";

int RunEvalCommand(const std::vector<std::string>& args) {
  auto usage = [](const std::string& m) {
    std::fprintf(stderr, "motionedit-train eval: error: %s\n", m.c_str());
    return 2;
  };
  auto fail = [](const std::string& m) {
    std::fprintf(stderr, "motionedit-train eval: error: %s\n", m.c_str());
    return 1;
  };
  if (!args.empty()) return usage("unexpected argument '" + args[0] + "'");
  std::vector<std::string> models = absl::StrSplit(absl::GetFlag(FLAGS_model), ',', absl::SkipEmpty());
  const std::string dataset = absl::GetFlag(FLAGS_dataset);
  if (models.empty() || dataset.empty()) return usage("--model and --dataset are required");
  eval::EvalOptions options;
  options.split = absl::GetFlag(FLAGS_split).empty() ? "test" : absl::GetFlag(FLAGS_split);
  options.skip = absl::GetFlag(FLAGS_skip);
  options.limit = absl::GetFlag(FLAGS_limit);
  options.seed = absl::GetFlag(FLAGS_seed);
  options.max_slots = absl::GetFlag(FLAGS_max_slots);
  options.motions_dir = absl::GetFlag(FLAGS_motions);
  if (options.limit < 0) return usage("--limit must be >= 0");
  if (options.skip < 0) return usage("--skip must be >= 0");
  if (options.max_slots < 1) return usage("--max_slots must be >= 1");
  auto samplings = eval::ParseSamplings(absl::GetFlag(FLAGS_sampling));
  if (!samplings.ok()) return usage(std::string(samplings.status().message()));
  options.samplings = *samplings;
  options.engine.device = absl::GetFlag(FLAGS_device).empty() ? "cpu" : absl::GetFlag(FLAGS_device);
  options.engine.threads = absl::GetFlag(FLAGS_threads);
  options.engine.anchor_to_floor = absl::GetFlag(FLAGS_anchor_to_floor);
  std::unique_ptr<ProgressBar> bar;
  if (absl::GetFlag(FLAGS_progress)) {
    options.progress = [&bar](int done, int total) {
      if (!bar) bar = std::make_unique<ProgressBar>("edits");
      bar->Update(done, total);
    };
  }
  auto report = eval::Evaluate(models, dataset, options);
  if (bar) bar->Finish();
  if (!report.ok()) return fail(std::string(report.status().message()));
  const std::string md = eval::ReportToMarkdown(*report);
  std::printf("%s", md.c_str());
  const std::string out = absl::GetFlag(FLAGS_out);
  if (!out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec) return fail("cannot create " + out + ": " + ec.message());
    for (const auto& [name, text] : {std::pair<std::string, std::string>{"eval.json", eval::ReportToJson(*report)},
                                     {"eval.md", md}}) {
      const std::string path = (std::filesystem::path(out) / name).string();
      const std::string tmp = path + ".tmp";
      std::ofstream f(tmp);
      f << text << "\n";
      f.close();
      if (!f || std::rename(tmp.c_str(), path.c_str()) != 0) return fail("cannot write " + path);
    }
  }
  return 0;
}

}  // namespace motionedit::tools
