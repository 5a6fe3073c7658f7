// `motionedit-train train --config train.json --out DIR [--resume] ...`:
// trains the edit model (model/train/trainer.h, docs/training.md). Returns the
// process exit code (0 ok, 1 failure, 2 usage); errors are one line.
#ifndef MOTIONEDIT_MODEL_TOOLS_TRAIN_COMMAND_H_
#define MOTIONEDIT_MODEL_TOOLS_TRAIN_COMMAND_H_

#include <string>
#include <vector>

namespace motionedit::tools {

// args: the positional arguments after "train" (none expected).
int RunTrainCommand(const std::vector<std::string>& args);
extern const char kTrainUsage[];

}  // namespace motionedit::tools

#endif  // MOTIONEDIT_MODEL_TOOLS_TRAIN_COMMAND_H_
