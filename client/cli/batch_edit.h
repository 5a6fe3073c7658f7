// `motionedit edit --batch MANIFEST.jsonl --out-dir DIR --concurrency K`:
// many edits for pipelines (docs/cli.md). Each manifest line is a JSON object
// {"in": SRC, "instruction": TEXT, "out": NAME, optional "id", "sampler",
// "steps", "seed", "target_frames", "strength"}; relative "in" paths are
// resolved against the manifest's folder, "out" against DIR. Resumable: an
// output that already exists is skipped; outputs are written to a temporary
// name and renamed, so a killed run leaves no partial file. Prints a summary
// with every failure's status code; the exit code is 1 if any edit failed.
// Runs on the CLI thread plus K worker threads of its own.
#ifndef MOTIONEDIT_CLIENT_CLI_BATCH_EDIT_H_
#define MOTIONEDIT_CLIENT_CLI_BATCH_EDIT_H_

#include <string>

#include "client/client.h"

namespace motionedit::cli {

struct BatchOptions {
  std::string manifest, out_dir;
  int concurrency = 4;
  double timeout_s = 0;
  bool json = false;
};

int RunBatchEdit(client::Client& client, const BatchOptions& options);

}  // namespace motionedit::cli

#endif  // MOTIONEDIT_CLIENT_CLI_BATCH_EDIT_H_
