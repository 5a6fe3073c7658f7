// `motionedit info` (the server's model and limits) and `motionedit health`
// (exit 0 when serving: usable in scripts and container probes).
#ifndef MOTIONEDIT_CLIENT_CLI_REMOTE_INFO_COMMANDS_H_
#define MOTIONEDIT_CLIENT_CLI_REMOTE_INFO_COMMANDS_H_

#include "client/cli/cli_common.h"

namespace motionedit::cli {
const Command& InfoCommand();
const Command& HealthCommand();
}  // namespace motionedit::cli

#endif  // MOTIONEDIT_CLIENT_CLI_REMOTE_INFO_COMMANDS_H_
