// `motionedit-train eval --model DIR[,DIR...] --dataset DIR [--out DIR] ...`:
// the evaluation protocol of model/eval/evaluate.h (docs/evaluation.md);
// prints the Markdown tables and writes OUT/eval.json and OUT/eval.md.
// Returns the process exit code (0 ok, 1 failure, 2 usage); errors are one line.
#ifndef MOTIONEDIT_MODEL_TOOLS_EVAL_COMMAND_H_
#define MOTIONEDIT_MODEL_TOOLS_EVAL_COMMAND_H_

#include <string>
#include <vector>

namespace motionedit::tools {

int RunEvalCommand(const std::vector<std::string>& args);
extern const char kEvalUsage[];

}  // namespace motionedit::tools

#endif  // MOTIONEDIT_MODEL_TOOLS_EVAL_COMMAND_H_
