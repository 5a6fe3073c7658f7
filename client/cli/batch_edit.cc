#include "client/cli/batch_edit.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "absl/strings/str_format.h"
#include "client/cli/cli_common.h"
#include "client/motion_proto.h"
#include "model/motion/motion_file.h"
#include "nlohmann/json.hpp"

namespace motionedit::cli {
namespace {

namespace fs = std::filesystem;

struct Item {
  int line = 0;
  std::string in, out, error;  // error: the manifest line is unusable
  v1::EditRequest request;
};

Item ParseLine(const std::string& text, int line, const fs::path& base, const fs::path& out_dir) {
  Item it;
  it.line = line;
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return it.error = "not a JSON object", it;
  try {
    if (!j.contains("in") || !j.contains("instruction") || !j.contains("out"))
      return it.error = "needs \"in\", \"instruction\" and \"out\"", it;
    fs::path in = j["in"].get<std::string>();
    it.in = (in.is_relative() ? base / in : in).string();
    const fs::path out = j["out"].get<std::string>();
    if (out.is_absolute() || out.lexically_normal().string().rfind("..", 0) == 0)
      return it.error = "\"out\" must be a relative path inside --out-dir", it;
    it.out = (out_dir / out).string();
    if (auto f = motion::MotionFormatFromPath(it.out); !f.ok()) return it.error = std::string(f.status().message()), it;
    v1::EditRequest& r = it.request;
    r.set_request_id(j.value("id", out.string()));
    r.set_instruction(j["instruction"].get<std::string>());
    r.mutable_sampling()->set_sampler(j.value("sampler", ""));
    r.mutable_sampling()->set_steps(j.value("steps", 0));
    r.mutable_sampling()->set_seed(j.value("seed", uint64_t{0}));
    r.set_target_frames(j.value("target_frames", 0));
    r.mutable_controls()->set_strength(j.value("strength", 0.0f));
  } catch (const std::exception& e) {
    it.error = std::string("bad field type: ") + e.what();
  }
  return it;
}

}  // namespace

int RunBatchEdit(client::Client& client, const BatchOptions& o) {
  std::ifstream f(o.manifest);
  if (!f) return Failure("cannot read the manifest " + o.manifest);
  if (o.out_dir.empty()) return UsageError("edit --batch needs --out-dir");
  if (o.concurrency < 1 || o.concurrency > 256) return UsageError("--concurrency must be in [1, 256]");
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) return Failure("cannot create " + o.out_dir + ": " + ec.message());
  const fs::path base = fs::path(o.manifest).parent_path();
  std::vector<Item> items;
  std::string line;
  for (int n = 1; std::getline(f, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    items.push_back(ParseLine(line, n, base, o.out_dir));
  }
  std::atomic<size_t> next{0};
  std::mutex mu;
  int done = 0, skipped = 0;
  std::vector<std::string> failures;
  auto report = [&](const std::string& text) {
    std::lock_guard<std::mutex> l(mu);
    std::fprintf(o.json ? stdout : stderr, "%s\n", text.c_str());
    std::fflush(o.json ? stdout : stderr);
  };
  auto fail = [&](const Item& it, const std::string& status, const std::string& message) {
    const std::string text = absl::StrFormat("line %d (%s): %s: %s", it.line, it.out.empty() ? it.in : it.out, status, message);
    {
      std::lock_guard<std::mutex> l(mu);
      failures.push_back(text);
    }
    if (o.json)
      report(nlohmann::json({{"line", it.line}, {"out", it.out}, {"status", status}, {"error", message}}).dump());
  };
  auto worker = [&] {
    for (size_t i; (i = next.fetch_add(1)) < items.size();) {
      Item& it = items[i];
      if (!it.error.empty()) {
        fail(it, "INVALID_ARGUMENT", it.error);
        continue;
      }
      if (fs::exists(it.out)) {
        std::lock_guard<std::mutex> l(mu);
        ++skipped;
        continue;
      }
      auto src = client::ReadSource(it.in);
      if (!src.ok()) {
        fail(it, absl::StatusCodeToString(src.status().code()), std::string(src.status().message()));
        continue;
      }
      *it.request.mutable_source() = *src;
      client::CallOptions call;
      call.timeout_s = o.timeout_s;
      auto res = client.Edit(it.request, {}, call);
      if (!res.ok()) {
        fail(it, absl::StatusCodeToString(res.status().code()), std::string(res.status().message()));
        continue;
      }
      // Temporary name with the same extension, then an atomic rename.
      const fs::path out(it.out);
      fs::create_directories(out.parent_path(), ec);
      const std::string tmp =
          (out.parent_path() / absl::StrFormat(".%s.tmp-%d%s", out.stem().string(), getpid(), out.extension().string()))
              .string();
      absl::Status w = client::WriteResult(tmp, *res);
      std::error_code rename_ec;
      if (w.ok()) fs::rename(tmp, out, rename_ec);
      if (!w.ok() || rename_ec) {
        fs::remove(tmp, rename_ec);
        fail(it, "WRITE", w.ok() ? "cannot rename into place" : std::string(w.message()));
        continue;
      }
      {
        std::lock_guard<std::mutex> l(mu);
        ++done;
      }
      if (o.json) report(nlohmann::json({{"line", it.line}, {"out", it.out}, {"status", "OK"}}).dump());
    }
  };
  std::vector<std::thread> threads;
  for (int k = 0; k < std::min<int>(o.concurrency, static_cast<int>(items.size())); ++k) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  std::fprintf(stderr, "batch: %zu edits: %d written, %d skipped (already there), %zu failed\n", items.size(), done,
               skipped, failures.size());
  for (const std::string& fl : failures) std::fprintf(stderr, "  %s\n", fl.c_str());
  return failures.empty() ? kExitOk : kExitFailure;
}

}  // namespace motionedit::cli
