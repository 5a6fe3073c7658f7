// `motionedit convert IN OUT`: converts a motion file between the formats of
// model/motion/motion_file.h (.npz AMASS, .npy N x 207 features, .bvh), with
// optional resampling. Runs on the CLI's thread; not thread-safe.
#ifndef MOTIONEDIT_CLIENT_CLI_CONVERT_COMMAND_H_
#define MOTIONEDIT_CLIENT_CLI_CONVERT_COMMAND_H_

#include "client/cli/cli_common.h"

namespace motionedit::cli {

// The subcommand's description and entry point (a static constant).
const Command& ConvertCommand();

}  // namespace motionedit::cli

#endif  // MOTIONEDIT_CLIENT_CLI_CONVERT_COMMAND_H_
