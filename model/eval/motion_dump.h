// Writes the motions an evaluation compares as AMASS-style .npz files (with
// `joints`), so that a failed edit can be looked at or replayed:
//   DIR/source/ID.npz, DIR/target/ID.npz   the triplet, decoded canonically
//   DIR/ROW/ID.npz                         a model's edit, ROW = RowFolderName
// Plain functions; each touches only the files it names; thread-safe.
#ifndef MOTIONEDIT_MODEL_EVAL_MOTION_DUMP_H_
#define MOTIONEDIT_MODEL_EVAL_MOTION_DUMP_H_

#include <string>

#include "absl/status/status.h"
#include "model/motion/features.h"

namespace motionedit::eval {

// "2-dpmpp2m-20@1_1" for the second model and that sampling: the model's
// 1-based position on the command line, the sampling with ':' made '_'.
std::string RowFolderName(int model_number, const std::string& sampling_name);

// Decodes `features` canonically and writes DIR/FOLDER/ID.npz, creating the
// folder. Errors name the file.
absl::Status DumpMotion(const std::string& dir, const std::string& folder, const std::string& id,
                        const motion::Features& features);

}  // namespace motionedit::eval

#endif  // MOTIONEDIT_MODEL_EVAL_MOTION_DUMP_H_
