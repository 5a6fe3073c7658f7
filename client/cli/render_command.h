// `motionedit render IN [IN2] --out FILE.png|FILE.gif`: stick-figure pictures
// of one motion, or of a source and an edited motion overlaid in two colours
// (motion_render.h). Runs on the CLI's thread; not thread-safe.
#ifndef MOTIONEDIT_CLIENT_CLI_RENDER_COMMAND_H_
#define MOTIONEDIT_CLIENT_CLI_RENDER_COMMAND_H_

#include "client/cli/cli_common.h"

namespace motionedit::cli {

// The subcommand's description and entry point (a static constant).
const Command& RenderCommand();

}  // namespace motionedit::cli

#endif  // MOTIONEDIT_CLIENT_CLI_RENDER_COMMAND_H_
