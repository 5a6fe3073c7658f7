// `motionedit edit`: one edit on a remote server (docs/cli.md).
#ifndef MOTIONEDIT_CLIENT_CLI_EDIT_COMMAND_H_
#define MOTIONEDIT_CLIENT_CLI_EDIT_COMMAND_H_

#include "client/cli/cli_common.h"

namespace motionedit::cli {
const Command& EditCommand();
}  // namespace motionedit::cli

#endif  // MOTIONEDIT_CLIENT_CLI_EDIT_COMMAND_H_
