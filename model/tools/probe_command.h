// `motionedit-train probe --model DIR [--samples DIR] [--sampling S] [--seeds N]`:
// the edit-effect probes of model/eval/probe.h on the hand-written samples
// (docs/evaluation.md "Probes"); prints a Markdown table. Returns the exit
// code: 0 every check passes, 3 some check fails, 1 failure, 2 usage.
#ifndef MOTIONEDIT_MODEL_TOOLS_PROBE_COMMAND_H_
#define MOTIONEDIT_MODEL_TOOLS_PROBE_COMMAND_H_

#include <string>
#include <vector>

namespace motionedit::tools {

int RunProbeCommand(const std::vector<std::string>& args);
extern const char kProbeUsage[];

}  // namespace motionedit::tools

#endif  // MOTIONEDIT_MODEL_TOOLS_PROBE_COMMAND_H_
