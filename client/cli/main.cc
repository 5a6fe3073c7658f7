// `motionedit`: the user-facing command-line tool. A small dispatcher: each
// subcommand lives in its own file and is listed in kCommands.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "client/cli/bench_command.h"
#include "client/cli/cli_common.h"
#include "client/cli/convert_command.h"
#include "client/cli/edit_command.h"
#include "client/cli/remote_info_commands.h"
#include "client/cli/render_command.h"

namespace motionedit::cli {
namespace {

std::vector<const Command*> Commands() {
  return {&EditCommand(), &InfoCommand(), &HealthCommand(), &ConvertCommand(), &RenderCommand(),
          &BenchCommand()};
}

void PrintUsage(std::FILE* out) {
  std::fputs("usage: motionedit COMMAND [ARGS...]\n\nCommands:\n", out);
  for (const Command* c : Commands()) std::fprintf(out, "  %-10s %s\n", c->name, c->summary);
  std::fputs(
      "  help       show this help, or `motionedit help COMMAND` for one command\n"
      "\n"
      "Remote commands (edit, info, health, bench) talk to a motionedit server\n"
      "(--server HOST:PORT, default 127.0.0.1:50051, or $MOTIONEDIT_SERVER).\n",
      out);
}

const Command* Find(const std::string& name) {
  for (const Command* c : Commands())
    if (name == c->name) return c;
  return nullptr;
}

int Main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(stderr);
    return kExitUsage;
  }
  const std::string name = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);
  if (name == "help" || name == "--help" || name == "-h") {
    if (args.empty()) {
      PrintUsage(stdout);
      return kExitOk;
    }
    const Command* c = Find(args[0]);
    if (c == nullptr) return UsageError("unknown command '" + args[0] + "' (see 'motionedit help')");
    std::fputs(c->usage, stdout);
    return kExitOk;
  }
  const Command* c = Find(name);
  if (c == nullptr) return UsageError("unknown command '" + name + "' (see 'motionedit help')");
  return c->run(args);
}

}  // namespace
}  // namespace motionedit::cli

int main(int argc, char** argv) {
  try {
    return motionedit::cli::Main(argc, argv);
  } catch (const std::exception& e) {  // e.g. std::bad_alloc: report, never abort
    return motionedit::cli::Failure(std::string("internal error: ") + e.what());
  }
}
