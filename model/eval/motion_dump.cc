#include "model/eval/motion_dump.h"

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "model/motion/motion_file.h"
#include "model/motion/skeleton.h"

namespace motionedit::eval {

std::string RowFolderName(int model_number, const std::string& sampling_name) {
  return absl::StrCat(model_number, "-", absl::StrReplaceAll(sampling_name, {{":", "_"}}));
}

absl::Status DumpMotion(const std::string& dir, const std::string& folder, const std::string& id,
                        const motion::Features& features) {
  const std::filesystem::path sub = std::filesystem::path(dir) / folder;
  std::error_code ec;
  std::filesystem::create_directories(sub, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot create ", sub.string(), ": ", ec.message()));
  auto m = motion::DecodeFeatures(features);
  const std::string path = (sub / (id + ".npz")).string();
  if (!m.ok()) return absl::Status(m.status().code(), absl::StrCat(path, ": ", m.status().message()));
  return motion::WriteMotionFile(path, *m, motion::Skeleton::Default());
}

}  // namespace motionedit::eval
