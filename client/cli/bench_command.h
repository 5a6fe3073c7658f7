// `motionedit bench`: a load generator for a motionedit server (docs/cli.md).
#ifndef MOTIONEDIT_CLIENT_CLI_BENCH_COMMAND_H_
#define MOTIONEDIT_CLIENT_CLI_BENCH_COMMAND_H_

#include "client/cli/cli_common.h"

namespace motionedit::cli {
const Command& BenchCommand();
}  // namespace motionedit::cli

#endif  // MOTIONEDIT_CLIENT_CLI_BENCH_COMMAND_H_
