// motionedit-train: the model-side tool: `data` (synthetic dataset,
// inspection, statistics, targets) and, when built with LibTorch, `train`.
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/strings/match.h"
#include "model/tools/data_command.h"
#ifdef MOTIONEDIT_WITH_TORCH
#include "model/tools/eval_command.h"
#include "model/tools/probe_command.h"
#include "model/tools/text_command.h"
#include "model/tools/train_command.h"
#endif

namespace {

constexpr char kUsage[] =
    "usage: motionedit-train <command> [args] [--flags]\n"
    "commands:\n";

std::string UsageText() {
  std::string u = std::string(kUsage) + motionedit::tools::kDataUsage;
#ifdef MOTIONEDIT_WITH_TORCH
  u += motionedit::tools::kEvalUsage;
  u += motionedit::tools::kProbeUsage;
  u += motionedit::tools::kTextUsage;
  u += motionedit::tools::kTrainUsage;
#endif
  return u;
}

void PrintUsage() { std::fprintf(stderr, "%s", UsageText().c_str()); }

}  // namespace

int main(int argc, char** argv) {
  // --help lists this tool's own flags (they live in several files).
  absl::FlagsUsageConfig usage;
  usage.contains_help_flags = [](absl::string_view file) { return absl::StrContains(file, "model/tools/"); };
  usage.contains_helpshort_flags = usage.contains_help_flags;
  absl::SetFlagsUsageConfig(usage);
  absl::SetProgramUsageMessage(UsageText());
  std::vector<char*> positional = absl::ParseCommandLine(argc, argv);
  std::vector<std::string> args(positional.begin() + 1, positional.end());
  if (args.empty() || args[0] == "help") {
    PrintUsage();
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "data") return motionedit::tools::RunDataCommand({args.begin() + 1, args.end()});
#ifdef MOTIONEDIT_WITH_TORCH
  if (args[0] == "train") return motionedit::tools::RunTrainCommand({args.begin() + 1, args.end()});
  if (args[0] == "eval") return motionedit::tools::RunEvalCommand({args.begin() + 1, args.end()});
  if (args[0] == "probe") return motionedit::tools::RunProbeCommand({args.begin() + 1, args.end()});
  if (args[0] == "text") return motionedit::tools::RunTextCommand({args.begin() + 1, args.end()});
#endif
  std::fprintf(stderr, "motionedit-train: error: unknown command '%s'\n", args[0].c_str());
  PrintUsage();
  return 2;
}
