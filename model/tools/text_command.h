// `motionedit-train text vocab --out FILE [--table PATH] [--words N]`: writes
// the word table a learned text encoder trains with (and that its checkpoints
// carry): the table's N most frequent words (its first N rows; the fetched
// table is in frequency order) plus every word of the synthetic edits'
// phrasings that is not among them. Returns the process exit code (0 ok,
// 1 failure, 2 usage); errors are one line.
#ifndef MOTIONEDIT_MODEL_TOOLS_TEXT_COMMAND_H_
#define MOTIONEDIT_MODEL_TOOLS_TEXT_COMMAND_H_

#include <string>
#include <vector>

namespace motionedit::tools {

// args: the positional arguments after "text".
int RunTextCommand(const std::vector<std::string>& args);
extern const char kTextUsage[];

}  // namespace motionedit::tools

#endif  // MOTIONEDIT_MODEL_TOOLS_TEXT_COMMAND_H_
