// `motionedit-train data ...`: synth, sources, inspect, stats, targets, distance. Each returns the
// process exit code (0 ok, 1 failure, 2 usage) and prints errors as one line.
#ifndef MOTIONEDIT_MODEL_TOOLS_DATA_COMMAND_H_
#define MOTIONEDIT_MODEL_TOOLS_DATA_COMMAND_H_

#include <string>
#include <vector>

namespace motionedit::tools {

// args: the positional arguments after "data" (verb first).
int RunDataCommand(const std::vector<std::string>& args);
extern const char kDataUsage[];

}  // namespace motionedit::tools

#endif  // MOTIONEDIT_MODEL_TOOLS_DATA_COMMAND_H_
