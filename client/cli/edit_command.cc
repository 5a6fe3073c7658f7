#include "client/cli/edit_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "client/cli/batch_edit.h"
#include "client/cli/connection.h"
#include "client/motion_proto.h"
#include "model/tools/progress_bar.h"
#include "model/motion/motion_file.h"
#include "model/motion/skeleton.h"
#include "nlohmann/json.hpp"

namespace motionedit::cli {
namespace {

constexpr char kUsage[] =
    "usage: motionedit edit --in SRC --instruction TEXT --out OUT [flags]\n"
    "       motionedit edit --batch MANIFEST.jsonl --out-dir DIR [--concurrency K] [--json]\n"
    "\n"
    "Edits SRC (.npz AMASS, .npy features, .bvh) on the server and writes OUT\n"
    "(.npz with poses, trans and joints; .npy features; .bvh). Prints the joints\n"
    "the model says it changed. A progress bar goes to a terminal; --json prints\n"
    "one JSON object per event on stdout instead.\n"
    "\n"
    "Sampling:\n"
    "  --sampler ddpm|ddim|dpmpp2m  (default: the server's)   --steps N   --seed S\n"
    "  --guidance-text G  --guidance-motion G  (default: the model's)\n"
    "Controls:\n"
    "  --strength S        in (0, 1]: start from the noised source (SDEdit)\n"
    "  --lock-joints LIST  SMPL joints kept as in the source: indices or names, e.g. 0,left_wrist\n"
    "  --lock-frames LIST  frames kept as in the source: e.g. 0-9,50\n"
    "  --target-frames N   length of the edit at 30 fps (default: the source's)\n"
    "  --features-fps F    frame rate of a .npy source (default 30)\n"
    "  --joint-map FILE    JSON joint map for a BVH rig whose names are not recognised\n"
    "  --id ID             request id (default: the output file name)\n"
    "Batch (pipelines): each manifest line is {\"in\": SRC, \"instruction\": TEXT,\n"
    "  \"out\": NAME, optional \"id\", \"sampler\", \"steps\", \"seed\", \"target_frames\",\n"
    "  \"strength\"}; outputs already in DIR are skipped (resumable); a summary lists\n"
    "  every failure with its status code; exit 1 if any failed.\n";

absl::StatusOr<std::vector<int>> ParseJoints(const std::string& list) {
  std::vector<int> out;
  for (absl::string_view item : absl::StrSplit(list, ',', absl::SkipEmpty())) {
    int j;
    if (absl::SimpleAtoi(item, &j)) {
      if (j < 0 || j >= motion::kNumJoints)
        return absl::InvalidArgumentError(absl::StrFormat("--lock-joints: joint %d is not in 0..21", j));
      out.push_back(j);
      continue;
    }
    auto named = motion::JointIndex(std::string(item));
    if (!named.ok()) return absl::InvalidArgumentError(absl::StrCat("--lock-joints: ", named.status().message()));
    out.push_back(*named);
  }
  return out;
}

absl::StatusOr<std::vector<int>> ParseFrames(const std::string& list) {
  std::vector<int> out;
  for (absl::string_view item : absl::StrSplit(list, ',', absl::SkipEmpty())) {
    std::vector<std::string> range = absl::StrSplit(item, '-');
    int a, b;
    if (range.size() == 1 && absl::SimpleAtoi(range[0], &a) && a >= 0) {
      out.push_back(a);
    } else if (range.size() == 2 && absl::SimpleAtoi(range[0], &a) && absl::SimpleAtoi(range[1], &b) && 0 <= a &&
               a <= b) {
      for (int f = a; f <= b; ++f) out.push_back(f);
    } else {
      return absl::InvalidArgumentError(absl::StrFormat("--lock-frames: '%s' is not a frame or a range A-B",
                                                        std::string(item)));
    }
  }
  return out;
}

// The joints the model says it changed, largest first: scores above a tenth of
// the largest (and above zero).
std::vector<std::pair<std::string, float>> ChangedJoints(const v1::EditResult& r) {
  std::vector<std::pair<std::string, float>> out;
  float top = 0;
  for (float v : r.joint_change()) top = std::max(top, v);
  for (int i = 0; i < r.joint_change_size(); ++i)
    if (r.joint_change(i) > 0 && r.joint_change(i) >= 0.1f * top)
      out.push_back({motion::kJointNames[i + 1], r.joint_change(i)});
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  return out;
}

constexpr absl::string_view kEditFlags[] = {
    "batch",       "out_dir",     "concurrency",     "in",           "out",         "instruction",
    "sampler",     "steps",       "seed",            "guidance_text", "guidance_motion", "strength",
    "lock_joints", "lock_frames", "target_frames",   "features_fps", "joint_map",   "id",
    "json"};

int Run(const std::vector<std::string>& args) {
  ParsedArgs parsed;
  if (absl::Status s = ParseFlags("edit", {kConnectionFlagNames, kEditFlags}, args, &parsed); !s.ok())
    return UsageError(std::string(s.message()));
  if (parsed.help) return std::fputs(kUsage, stdout), std::fputs(kConnectionUsage, stdout), kExitOk;
  const std::vector<std::string>& positional = parsed.positional;
  const ConnectionFlags conn = ReadConnectionFlags(parsed);
  const std::string in = absl::GetFlag(FLAGS_in), out = absl::GetFlag(FLAGS_out);
  const std::string instruction = absl::GetFlag(FLAGS_instruction), sampler = absl::GetFlag(FLAGS_sampler);
  const std::string lock_joints = absl::GetFlag(FLAGS_lock_joints), lock_frames = absl::GetFlag(FLAGS_lock_frames);
  const std::string id = absl::GetFlag(FLAGS_id), joint_map = absl::GetFlag(FLAGS_joint_map);
  const std::string batch = absl::GetFlag(FLAGS_batch), out_dir = absl::GetFlag(FLAGS_out_dir);
  const double g_text = absl::GetFlag(FLAGS_guidance_text), g_motion = absl::GetFlag(FLAGS_guidance_motion);
  const double strength = absl::GetFlag(FLAGS_strength), features_fps = absl::GetFlag(FLAGS_features_fps);
  const int64_t steps = absl::GetFlag(FLAGS_steps), target_frames = absl::GetFlag(FLAGS_target_frames);
  const uint64_t seed = absl::GetFlag(FLAGS_seed);
  const int64_t concurrency = parsed.Given("concurrency") ? absl::GetFlag(FLAGS_concurrency) : 4;
  const bool json = absl::GetFlag(FLAGS_json);
  if (!positional.empty()) return UsageError("edit: unexpected argument '" + positional[0] + "'");
  if (!batch.empty()) {
    if (!in.empty() || !out.empty() || !instruction.empty())
      return UsageError("edit: --batch takes its inputs from the manifest (no --in, --out, --instruction)");
    if (out_dir.empty()) return UsageError("edit: --batch needs --out-dir");
    if (concurrency < 1 || concurrency > 4096) return UsageError("edit: --concurrency must be a whole number in 1..4096");
    auto client = Connect(conn);
    if (!client.ok()) return Failure(client.status());
    BatchOptions bo;
    bo.manifest = batch;
    bo.out_dir = out_dir;
    bo.concurrency = static_cast<int>(concurrency);
    bo.timeout_s = conn.timeout_s;
    bo.json = json;
    return RunBatchEdit(**client, bo);
  }
  if (in.empty() || out.empty() || instruction.empty())
    return UsageError("edit: --in, --out and --instruction are required (see 'motionedit help edit')");
  if (steps < 0 || steps > (1 << 30)) return UsageError("edit: --steps must be a whole number >= 0");
  if (target_frames < 0 || target_frames > (1 << 30)) return UsageError("edit: --target-frames must be >= 0");
  if (auto f = motion::MotionFormatFromPath(out); !f.ok()) return UsageError("edit: --out: " + std::string(f.status().message()));
  auto joints = ParseJoints(lock_joints);
  if (!joints.ok()) return UsageError(std::string(joints.status().message()));
  auto frames = ParseFrames(lock_frames);
  if (!frames.ok()) return UsageError(std::string(frames.status().message()));
  auto source = client::ReadSource(in, features_fps, joint_map);
  if (!source.ok()) return Failure(source.status());

  v1::EditRequest r;
  r.set_request_id(id.empty() ? out : id);
  *r.mutable_source() = *source;
  r.set_instruction(instruction);
  r.mutable_sampling()->set_sampler(sampler);
  r.mutable_sampling()->set_steps(static_cast<int>(steps));
  r.mutable_sampling()->set_seed(seed);
  r.mutable_sampling()->set_guidance_text(static_cast<float>(g_text));
  r.mutable_sampling()->set_guidance_motion(static_cast<float>(g_motion));
  r.mutable_controls()->set_strength(static_cast<float>(strength));
  for (int j : *joints) r.mutable_controls()->add_locked_joints(j);
  for (int f : *frames) r.mutable_controls()->add_locked_frames(f);
  r.set_target_frames(static_cast<int>(target_frames));

  auto client = Connect(conn);
  if (!client.ok()) return Failure(client.status());
  tools::ProgressBar bar("edit", !json && isatty(2));  // the project's one progress bar, on a terminal only
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  client::EditCallbacks cb;
  cb.on_queued = [&](const v1::Queued& q) {
    if (json) std::printf("%s\n", nlohmann::json({{"event", "queued"}, {"position", q.position()}}).dump().c_str());
  };
  cb.on_progress = [&](const v1::Progress& pr) {
    if (json)
      std::printf("%s\n", nlohmann::json({{"event", "progress"}, {"step", pr.step()}, {"total_steps", pr.total_steps()},
                                          {"elapsed_s", elapsed()}})
                              .dump()
                              .c_str());
    bar.Update(pr.step(), pr.total_steps());
  };
  client::CallOptions call;
  call.timeout_s = conn.timeout_s;
  auto result = (*client)->Edit(r, cb, call);
  bar.Finish();
  if (!result.ok()) {
    return Failure(absl::Status(result.status().code(), absl::StrFormat("%s: %s", absl::StatusCodeToString(result.status().code()),
                                                                        result.status().message())));
  }
  if (absl::Status s = client::WriteResult(out, *result); !s.ok()) return Failure(s);
  const auto changed = ChangedJoints(*result);
  const v1::SourceDistance& sd = result->source_distance();
  const bool far = sd.warn_above() > 0 && sd.worst() > sd.warn_above();
  if (far)
    std::fprintf(stderr,
                 "motionedit: warning: the source lies far from the model's training data (%s %.1f, above %.1f; "
                 "docs/api.md \"Source distance\"): the edit may not follow the instruction\n",
                 sd.worst_group().c_str(), sd.worst(), sd.warn_above());
  if (json) {
    nlohmann::json cj = nlohmann::json::array();
    for (const auto& [name, v] : changed) cj.push_back({{"joint", name}, {"score", v}});
    std::printf("%s\n", nlohmann::json({{"event", "result"}, {"out", out}, {"frames", result->motion().num_frames()},
                                        {"steps", result->steps()}, {"seconds", elapsed()}, {"changed_joints", cj},
                                        {"source_distance", {{"overall", sd.overall()}, {"worst_group", sd.worst_group()},
                                                             {"worst", sd.worst()}, {"far", far}}}})
                            .dump()
                            .c_str());
  } else {
    std::vector<std::string> names;
    for (const auto& [name, v] : changed) names.push_back(absl::StrFormat("%s (%.2g)", name, v));
    std::printf("wrote %s (%d frames, %d steps, %.1f s)\nchanged joints: %s\n", out.c_str(),
                result->motion().num_frames(), result->steps(), elapsed(),
                names.empty() ? "none predicted" : absl::StrJoin(names, ", ").c_str());
  }
  return kExitOk;
}

}  // namespace

const Command& EditCommand() {
  static const Command c{"edit", "edit a motion on a server from a text instruction", kUsage, Run};
  return c;
}

}  // namespace motionedit::cli
