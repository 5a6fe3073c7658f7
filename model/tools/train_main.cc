// motionedit-train: the model-side tool. Today: `data` (synthetic dataset,
// inspection, statistics, targets). `train` and `eval` come with the model.
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "model/tools/data_command.h"

namespace {

constexpr char kUsage[] =
    "usage: motionedit-train <command> [args] [--flags]\n"
    "commands:\n";

void PrintUsage() { std::fprintf(stderr, "%s%s", kUsage, motionedit::tools::kDataUsage); }

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(std::string(kUsage) + motionedit::tools::kDataUsage);
  std::vector<char*> positional = absl::ParseCommandLine(argc, argv);
  std::vector<std::string> args(positional.begin() + 1, positional.end());
  if (args.empty() || args[0] == "help") {
    PrintUsage();
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "data") return motionedit::tools::RunDataCommand({args.begin() + 1, args.end()});
  std::fprintf(stderr, "motionedit-train: error: unknown command '%s'\n", args[0].c_str());
  PrintUsage();
  return 2;
}
