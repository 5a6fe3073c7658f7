#include "client/cli/bench_command.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <map>
#include <numeric>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_format.h"
#include "client/cli/connection.h"
#include "client/motion_proto.h"
#include "model/motion/rotation.h"
#include "nlohmann/json.hpp"

namespace motionedit::cli {
namespace {

using Clock = std::chrono::steady_clock;

constexpr char kUsage[] =
    "usage: motionedit bench (--concurrency C | --rate R) [--requests N] [--duration D] [flags]\n"
    "\n"
    "Load-tests a server with Edit calls and reports requests/s, end-to-end\n"
    "latency and time to first progress (p50/p90/p99), and errors by status.\n"
    "  --concurrency C   closed loop: C clients, each sending its next edit when\n"
    "                    the last one ends (default 1)\n"
    "  --rate R          open loop: R edits per second, whatever the server does\n"
    "  --requests N      stop after N edits (default 20)\n"
    "  --duration D      or after D seconds (whichever comes first; 0 = no limit)\n"
    "  --in SRC          the source motion (default: a 4 s standing pose, 120 frames)\n"
    "  --instruction T   (default \"raise your left arm higher\")\n"
    "  --sampler S --steps N --seed S   sampling (default: the server's)\n"
    "  --soak            a soak mix instead of valid edits only: of every 20\n"
    "                    edits 12 valid, 2 invalid (empty instruction, unknown\n"
    "                    sampler, too many steps), 3 cancelled at their first\n"
    "                    progress, 3 with a deadline of 0.05-0.5 s; any status\n"
    "                    other than the one each kind should end with (or OK\n"
    "                    for a cancel or deadline that lost the race) fails\n"
    "  --json            print the report as JSON\n";

// What a soak edit is (--soak), and the status it must end with.
enum class Kind { kValid, kInvalid, kCancel, kDeadline };

Kind SoakKind(int index) {
  const int k = index % 20;
  if (k < 12) return Kind::kValid;
  if (k < 14) return Kind::kInvalid;
  if (k < 17) return Kind::kCancel;
  return Kind::kDeadline;
}

const char* KindName(Kind k) {
  switch (k) {
    case Kind::kValid: return "valid";
    case Kind::kInvalid: return "invalid";
    case Kind::kCancel: return "cancel";
    case Kind::kDeadline: return "deadline";
  }
  return "?";
}

bool Expected(Kind k, absl::StatusCode code) {
  switch (k) {
    case Kind::kValid: return code == absl::StatusCode::kOk;
    case Kind::kInvalid: return code == absl::StatusCode::kInvalidArgument;
    case Kind::kCancel: return code == absl::StatusCode::kCancelled || code == absl::StatusCode::kOk;
    case Kind::kDeadline: return code == absl::StatusCode::kDeadlineExceeded || code == absl::StatusCode::kOk;
  }
  return false;
}

struct Sample {
  double latency_s = 0;
  std::optional<double> first_progress_s;
  absl::StatusCode code = absl::StatusCode::kOk;
  Kind kind = Kind::kValid;
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = p / 100.0 * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos)), hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - lo);
}

// A 4-second standing pose at 30 fps (upright, facing -y, pelvis at 0.93 m).
v1::Motion StandingPose() {
  motion::Motion m = motion::Motion::Zeros(120, 30.0);
  const motion::Vec3 upright = motion::MatrixToAxisAngle(motion::RotX(M_PI / 2));
  for (int f = 0; f < m.num_frames; ++f) {
    m.poses[static_cast<size_t>(f) * 66] = upright.x;
    m.poses[static_cast<size_t>(f) * 66 + 1] = upright.y;
    m.poses[static_cast<size_t>(f) * 66 + 2] = upright.z;
    m.trans[static_cast<size_t>(f) * 3 + 2] = 0.93;
  }
  return client::MotionToProto(m);
}

constexpr absl::string_view kBenchFlags[] = {"concurrency", "rate", "requests", "duration", "in", "instruction",
                                             "sampler",     "steps", "seed",    "json",     "soak"};

int Run(const std::vector<std::string>& args) {
  ParsedArgs parsed;
  if (absl::Status s = ParseFlags("bench", {kConnectionFlagNames, kBenchFlags}, args, &parsed); !s.ok())
    return UsageError(std::string(s.message()));
  if (parsed.help) return std::fputs(kUsage, stdout), std::fputs(kConnectionUsage, stdout), kExitOk;
  const std::vector<std::string>& positional = parsed.positional;
  const ConnectionFlags conn = ReadConnectionFlags(parsed);
  int64_t concurrency = absl::GetFlag(FLAGS_concurrency);
  const double rate = absl::GetFlag(FLAGS_rate), duration = absl::GetFlag(FLAGS_duration);
  const int64_t requests = absl::GetFlag(FLAGS_requests), steps = absl::GetFlag(FLAGS_steps);
  const uint64_t seed = absl::GetFlag(FLAGS_seed);
  const std::string in = absl::GetFlag(FLAGS_in), sampler = absl::GetFlag(FLAGS_sampler);
  const std::string instruction =
      parsed.Given("instruction") ? absl::GetFlag(FLAGS_instruction) : "raise your left arm higher";
  const bool json = absl::GetFlag(FLAGS_json), soak = absl::GetFlag(FLAGS_soak);
  if (!positional.empty()) return UsageError("bench: unexpected argument '" + positional[0] + "'");
  if (concurrency > 0 && rate > 0) return UsageError("bench: give --concurrency or --rate, not both");
  if (concurrency == 0 && rate <= 0) concurrency = 1;
  if (concurrency < 0 || concurrency > 1024) return UsageError("bench: --concurrency must be a whole number in [1, 1024]");
  if (rate < 0) return UsageError("bench: --rate must be > 0");
  if (requests < 1 || requests > (int64_t{1} << 30))
    return UsageError("bench: --requests must be a whole number in [1, 2^30]");
  if (duration < 0) return UsageError("bench: --duration must be >= 0");
  if (steps < 0 || steps > (1 << 30)) return UsageError("bench: --steps must be a whole number >= 0");

  v1::EditRequest base;
  if (in.empty()) {
    *base.mutable_source() = StandingPose();
  } else {
    auto src = client::ReadSource(in);
    if (!src.ok()) return Failure(src.status());
    *base.mutable_source() = *src;
  }
  base.set_instruction(instruction);
  base.mutable_sampling()->set_sampler(sampler);
  base.mutable_sampling()->set_steps(static_cast<int>(steps));
  auto client = Connect(conn);
  if (!client.ok()) return Failure(client.status());

  const int total = static_cast<int>(requests);
  std::atomic<int> issued{0};
  std::mutex mu;
  std::vector<Sample> samples;
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  auto expired = [&] { return duration > 0 && elapsed() >= duration; };
  // One edit, recorded.
  auto one = [&](int index) {
    v1::EditRequest r = base;
    r.set_request_id(absl::StrFormat("bench-%d", index));
    r.mutable_sampling()->set_seed(seed > 0 ? seed + static_cast<uint64_t>(index) : 0);
    Sample s;
    s.kind = soak ? SoakKind(index) : Kind::kValid;
    client::CallOptions call;
    call.timeout_s = conn.timeout_s;
    if (s.kind == Kind::kInvalid) {
      if (index % 3 == 0) r.set_instruction("");
      if (index % 3 == 1) r.mutable_sampling()->set_sampler("no-such-sampler");
      if (index % 3 == 2) r.mutable_sampling()->set_steps(1 << 30);
    } else if (s.kind == Kind::kDeadline) {
      call.timeout_s = 0.05 + 0.45 * ((index * 7919) % 100) / 100.0;
    }
    const auto t0 = Clock::now();
    std::mutex first_mu;
    std::condition_variable first_cv;
    client::EditCallbacks cb;
    cb.on_progress = [&](const v1::Progress&) {
      std::lock_guard<std::mutex> l(first_mu);
      if (!s.first_progress_s) s.first_progress_s = std::chrono::duration<double>(Clock::now() - t0).count();
      first_cv.notify_all();
    };
    absl::StatusCode code;
    if (s.kind == Kind::kCancel) {
      auto pending = (*client)->EditAsync(r, cb, call);
      {
        std::unique_lock<std::mutex> l(first_mu);  // cancelled at its first progress (or after 10 s)
        first_cv.wait_for(l, std::chrono::seconds(10), [&] { return s.first_progress_s.has_value(); });
      }
      pending->Cancel();
      auto res = pending->Wait();
      code = res.ok() ? absl::StatusCode::kOk : res.status().code();
    } else {
      auto res = (*client)->Edit(r, cb, call);
      code = res.ok() ? absl::StatusCode::kOk : res.status().code();
    }
    s.latency_s = std::chrono::duration<double>(Clock::now() - t0).count();
    s.code = code;
    std::lock_guard<std::mutex> l(mu);
    samples.push_back(s);
  };
  std::vector<std::thread> threads;
  if (concurrency > 0) {
    for (int c = 0; c < static_cast<int>(concurrency); ++c)
      threads.emplace_back([&] {
        for (int i; (i = issued.fetch_add(1)) < total && !expired();) one(i);
      });
  } else {
    const auto interval = std::chrono::duration<double>(1.0 / rate);
    for (int i = 0; i < total && !expired(); ++i) {
      std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(interval * i));
      threads.emplace_back([&, i] { one(i); });
    }
  }
  for (auto& t : threads) t.join();
  const double wall = elapsed();

  std::vector<double> lat, ttfp;
  std::map<std::string, int> by_status;
  std::map<std::string, std::map<std::string, int>> by_kind;  // --soak: kind -> status -> count
  int ok = 0, valid_ok = 0, unexpected = 0;
  for (const Sample& s : samples) {
    by_status[absl::StatusCodeToString(s.code)]++;
    by_kind[KindName(s.kind)][absl::StatusCodeToString(s.code)]++;
    if (!Expected(s.kind, s.code)) ++unexpected;
    if (s.code != absl::StatusCode::kOk) continue;
    ++ok;
    if (s.kind != Kind::kValid) continue;
    ++valid_ok;
    lat.push_back(s.latency_s);
    if (s.first_progress_s) ttfp.push_back(*s.first_progress_s);
  }
  const std::string mode = (concurrency > 0 ? absl::StrFormat("concurrency %d", static_cast<int>(concurrency))
                                            : absl::StrFormat("rate %g/s", rate)) +
                           (soak ? ", soak mix" : "");
  if (json) {
    nlohmann::json j = {{"server", conn.server}, {"mode", mode}, {"requests", samples.size()}, {"ok", ok},
                        {"seconds", wall}, {"requests_per_s", valid_ok / wall}, {"status", by_status}};
    if (soak) j["soak"] = {{"by_kind", by_kind}, {"unexpected", unexpected}};
    for (auto [name, v] : {std::pair<const char*, std::vector<double>*>{"latency_s", &lat}, {"first_progress_s", &ttfp}})
      j[name] = {{"p50", Percentile(*v, 50)}, {"p90", Percentile(*v, 90)}, {"p99", Percentile(*v, 99)},
                 {"mean", v->empty() ? NAN : std::accumulate(v->begin(), v->end(), 0.0) / v->size()}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("server %s, %s: %zu edits in %.2f s, %d OK\n", conn.server.c_str(), mode.c_str(), samples.size(), wall, ok);
    std::printf("throughput        %.3f edits/s\n", valid_ok / wall);
    std::printf("latency           p50 %.3f s  p90 %.3f s  p99 %.3f s\n", Percentile(lat, 50), Percentile(lat, 90),
                Percentile(lat, 99));
    std::printf("first progress    p50 %.3f s  p90 %.3f s  p99 %.3f s\n", Percentile(ttfp, 50), Percentile(ttfp, 90),
                Percentile(ttfp, 99));
    std::printf("status           ");
    for (const auto& [name, n] : by_status) std::printf(" %s %d", name.c_str(), n);
    std::printf("\n");
    if (soak) {
      for (const auto& [kind, statuses] : by_kind) {
        std::printf("  %-9s", kind.c_str());
        for (const auto& [name, n] : statuses) std::printf(" %s %d", name.c_str(), n);
        std::printf("\n");
      }
      std::printf("unexpected        %d\n", unexpected);
    }
  }
  if (soak) return unexpected == 0 ? kExitOk : kExitFailure;
  return ok == static_cast<int>(samples.size()) ? kExitOk : kExitFailure;
}

}  // namespace

const Command& BenchCommand() {
  static const Command c{"bench", "load-test a server: throughput, latency percentiles, errors", kUsage, Run};
  return c;
}

}  // namespace motionedit::cli
