// The client library and the remote CLI subcommands (edit, info, health)
// against the real server on loopback: every output format, exit codes,
// one-line errors, cancellation and retry on UNAVAILABLE.
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "client/backoff.h"
#include "client/client.h"
#include "nlohmann/json.hpp"
#include "client/motion_proto.h"
#include "model/motion/motion_file.h"
#include "tests/server_test_process.h"
#include "tests/test_util.h"
#include "tests/tiny_checkpoint.h"

namespace motionedit {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string ClientModel() {
  static const std::string dir = testing::WriteTinyCheckpoint(testing::MakeTempDir("client_model") + "/ck", 128);
  return dir;
}

class ClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(server_.Start({"--model=" + ClientModel(), "--max_frames=128"})) << server_.log();
    dir_ = testing::MakeTempDir("client_cli");
  }
  int Cli(const std::string& args, std::string* out) {
    return testing::RunCommand(testing::BinaryPath("motionedit") + " " + args, out);
  }
  std::string Server() const { return " --server " + server_.address(); }
  testing::ServerProcess server_;
  std::string dir_;
  const std::string walk_ = std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/samples/walk.npz";
};

TEST_F(ClientTest, SeedsKeepEveryDigit) {
  // 2^53 + 1 and 2^53 + 2 are one double: parsed as numbers they would be the
  // same seed and give the same edit.
  std::string out;
  for (const char* seed : {"9007199254740993", "9007199254740994", "18446744073709551615"})
    ASSERT_EQ(Cli("edit" + Server() + " --in " + walk_ + " --instruction 'raise your left arm' --out " + dir_ + "/s" +
                      seed + ".npz --sampler ddpm --steps 3 --seed " + seed,
                  &out),
              0)
        << out;
  auto a = motion::ReadMotionFile(dir_ + "/s9007199254740993.npz");
  auto b = motion::ReadMotionFile(dir_ + "/s9007199254740994.npz");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a->poses, b->poses) << "two seeds gave one edit";
  EXPECT_EQ(Cli("edit" + Server() + " --in " + walk_ + " --instruction x --out " + dir_ + "/x.npz --seed 1.5", &out), 2);
  EXPECT_THAT(out, HasSubstr("--seed' expects a whole number"));
}

TEST_F(ClientTest, EditWritesEveryFormat) {
  std::string out;
  // .npz in -> .npz out with joints; the edit comes back at the sample's own
  // 60 fps, frame for frame (the model works at 30).
  ASSERT_EQ(Cli("edit" + Server() + " --in " + walk_ + " --instruction 'raise your left arm' --out " + dir_ +
                    "/a.npz --sampler ddim --steps 3",
                &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("wrote " + dir_ + "/a.npz (240 frames, 3 steps"));
  EXPECT_THAT(out, HasSubstr("changed joints:"));
  auto a = motion::ReadMotionFile(dir_ + "/a.npz");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->num_frames, 240);
  EXPECT_DOUBLE_EQ(a->fps, 60.0);
  // .bvh and .npy out; then those as inputs.
  ASSERT_EQ(Cli("edit" + Server() + " --in " + dir_ + "/a.npz --instruction 'walk faster' --out " + dir_ +
                    "/b.bvh --sampler ddim --steps 2",
                &out),
            0)
      << out;
  ASSERT_EQ(Cli("edit" + Server() + " --in " + dir_ + "/b.bvh --instruction 'turn left' --out " + dir_ +
                    "/c.npy --sampler ddim --steps 2 --target-frames 50",
                &out),
            0)
      << out;
  auto c = motion::ReadFeaturesNpy(dir_ + "/c.npy");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->num_frames, 50);
  ASSERT_EQ(Cli("edit" + Server() + " --in " + dir_ + "/c.npy --instruction 'squat deeper' --out " + dir_ +
                    "/d.npz --sampler ddim --steps 2 --json --lock-joints 0,left_wrist --lock-frames 0-4",
                &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("\"event\":\"queued\""));
  EXPECT_THAT(out, HasSubstr("\"event\":\"progress\""));
  EXPECT_THAT(out, HasSubstr("\"event\":\"result\""));
}

// A source far outside the training data (its pelvis leaping 10 m a frame)
// is edited, with a warning naming the group; an ordinary one gets none.
TEST_F(ClientTest, WarnsWhenTheSourceLiesFarFromTheTrainingData) {
  std::string out;
  ASSERT_EQ(Cli("edit" + Server() + " --in " + walk_ + " --instruction 'turn left' --out " + dir_ +
                    "/ok.npz --sampler ddim --steps 2 --json",
                &out),
            0)
      << out;
  EXPECT_THAT(out, Not(HasSubstr("warning")));
  EXPECT_THAT(out, HasSubstr("\"far\":false"));
  auto walk = motion::ReadMotionFile(walk_);
  ASSERT_TRUE(walk.ok());
  for (int f = 0; f < walk->num_frames; ++f) walk->trans[f * 3] += 10.0 * f;
  ASSERT_TRUE(motion::WriteMotionFile(dir_ + "/leap.npz", *walk, motion::Skeleton::Default()).ok());
  ASSERT_EQ(Cli("edit" + Server() + " --in " + dir_ + "/leap.npz --instruction 'turn left' --out " + dir_ +
                    "/leap_edit.npz --sampler ddim --steps 2",
                &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("warning: the source lies far from the model's training data (root "));
  EXPECT_THAT(out, HasSubstr("wrote " + dir_ + "/leap_edit.npz"));
}

TEST_F(ClientTest, InfoHealthAndErrors) {
  std::string out;
  ASSERT_EQ(Cli("info" + Server(), &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("tiny (fusion)"));
  ASSERT_EQ(Cli("info --json" + Server(), &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("\"architecture\": \"fusion\""));
  EXPECT_EQ(Cli("health" + Server(), &out), 0) << out;
  EXPECT_EQ(Cli("health --lb round_robin --server dns:///" + server_.address(), &out), 0) << out;
  EXPECT_EQ(Cli("health --lb random" + Server(), &out), 1) << out;
  EXPECT_THAT(out, HasSubstr("'random' is not round_robin"));
  EXPECT_EQ(Cli("health --server 127.0.0.1:1 --timeout 2", &out), 1) << out;
  EXPECT_THAT(out, HasSubstr("UNAVAILABLE"));
  // Usage errors: exit 2, one line.
  EXPECT_EQ(Cli("edit" + Server() + " --in " + walk_ + " --out " + dir_ + "/x.npz", &out), 2);
  EXPECT_THAT(out, HasSubstr("--instruction"));
  EXPECT_EQ(Cli("edit" + Server() + " --in " + walk_ + " --instruction hi --out " + dir_ + "/x.txt", &out), 2);
  EXPECT_THAT(out, HasSubstr("x.txt"));
  EXPECT_EQ(Cli("edit" + Server() + " --in " + walk_ + " --instruction hi --out " + dir_ + "/x.npz --lock-joints elbowz",
                &out),
            2);
  EXPECT_THAT(out, HasSubstr("elbowz"));
  // A missing input and a server-side rejection: exit 1, the status named.
  EXPECT_EQ(Cli("edit" + Server() + " --in " + dir_ + "/missing.npz --instruction hi --out " + dir_ + "/x.npz", &out), 1);
  EXPECT_THAT(out, HasSubstr("missing.npz"));
  EXPECT_EQ(Cli("edit" + Server() + " --in " + walk_ + " --instruction hi --out " + dir_ + "/x.npz --steps 5000", &out),
            1);
  EXPECT_THAT(out, HasSubstr("INVALID_ARGUMENT: sampling.steps 5000"));
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_FALSE(std::ifstream(dir_ + "/x.npz").good()) << "nothing is written on failure";
}

TEST_F(ClientTest, BatchWritesTheGoodOnesAndReportsTheBadOne) {
  std::string out;
  std::ofstream(dir_ + "/manifest.jsonl")
      << "{\"in\": \"" << walk_ << "\", \"instruction\": \"raise your left arm\", \"out\": \"one.npz\", \"sampler\": \"ddim\", \"steps\": 2}\n"
      << "{\"in\": \"missing.npz\", \"instruction\": \"walk\", \"out\": \"two.npz\"}\n"
      << "\n"
      << "{\"in\": \"" << walk_ << "\", \"instruction\": \"turn left\", \"out\": \"sub/three.bvh\", \"sampler\": \"ddim\", \"steps\": 2}\n"
      << "{\"in\": \"" << walk_ << "\", \"instruction\": \"\", \"out\": \"four.npy\", \"sampler\": \"ddim\"}\n"
      << "not json\n";
  const std::string cmd = "edit" + Server() + " --batch " + dir_ + "/manifest.jsonl --out-dir " + dir_ + "/out --concurrency 2";
  EXPECT_EQ(Cli(cmd, &out), 1) << out;
  EXPECT_THAT(out, HasSubstr("5 edits: 2 written, 0 skipped (already there), 3 failed"));
  EXPECT_THAT(out, HasSubstr("line 2"));
  EXPECT_THAT(out, HasSubstr("missing.npz"));
  EXPECT_THAT(out, HasSubstr("INVALID_ARGUMENT: instruction is empty"));
  EXPECT_THAT(out, HasSubstr("line 6"));
  EXPECT_TRUE(motion::ReadMotionFile(dir_ + "/out/one.npz").ok());
  EXPECT_TRUE(motion::ReadMotionFile(dir_ + "/out/sub/three.bvh").ok());
  EXPECT_FALSE(std::ifstream(dir_ + "/out/four.npy").good());
  // Run again: the written ones are skipped, the bad ones fail again.
  EXPECT_EQ(Cli(cmd, &out), 1) << out;
  EXPECT_THAT(out, HasSubstr("0 written, 2 skipped (already there), 3 failed"));
}

TEST_F(ClientTest, BenchReportsSaneFigures) {
  std::string out;
  ASSERT_EQ(Cli("bench" + Server() + " --concurrency 3 --requests 6 --sampler ddim --steps 4 --json", &out), 0) << out;
  auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["requests"], 6);
  EXPECT_EQ(j["ok"], 6);
  EXPECT_EQ(j["status"]["OK"], 6);
  EXPECT_GT(j["requests_per_s"].get<double>(), 0.0);
  const double p50 = j["latency_s"]["p50"], p99 = j["latency_s"]["p99"], first = j["first_progress_s"]["p50"];
  EXPECT_GT(p50, 0.0);
  EXPECT_LE(p50, p99);
  EXPECT_LE(first, p50);  // the first step comes before the end
  EXPECT_LE(j["requests_per_s"].get<double>(), 3 / p50 * 1.5);  // 3 clients cannot beat ~3 / latency
  // Open loop, text report; failures are counted by status and make the exit code 1.
  ASSERT_EQ(Cli("bench" + Server() + " --rate 20 --requests 4 --sampler ddim --steps 2", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("edits/s"));
  EXPECT_THAT(out, HasSubstr("OK 4"));
  EXPECT_EQ(Cli("bench" + Server() + " --concurrency 2 --requests 2 --steps 5000", &out), 1) << out;
  EXPECT_THAT(out, HasSubstr("INVALID_ARGUMENT 2"));
  EXPECT_EQ(Cli("bench" + Server() + " --concurrency 2 --rate 3", &out), 2);
}

// What scripts/serve runs: the server with its default model (the bundled
// assets/models/default, no --model) answers a real edit of a sample.
TEST(BundledModelTest, DefaultServerAnswersARealEdit) {
  const std::string model = std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/models/default";
  ASSERT_TRUE(std::ifstream(model + "/config.json").good()) << "no bundled model at " << model;
  testing::ServerProcess server;
  ASSERT_TRUE(server.Start({})) << server.log();
  EXPECT_THAT(server.log(), HasSubstr("from " + model));
  const std::string dir = testing::MakeTempDir("bundled");
  std::string out;
  ASSERT_EQ(testing::RunCommand(testing::BinaryPath("motionedit") + " edit --server " + server.address() + " --in " +
                                    MOTIONEDIT_SOURCE_DIR + "/assets/samples/squat.npz --instruction 'squat deeper' --out " +
                                    dir + "/squat_deeper.npz --sampler dpmpp2m --steps 10",
                                &out),
            0)
      << out;
  auto m = motion::ReadMotionFile(dir + "/squat_deeper.npz");
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->num_frames, 240);  // back at the sample's 60 fps, frame for frame
  for (double v : m->poses) ASSERT_TRUE(std::isfinite(v));
}

v1::EditRequest WalkRequest(const std::string& path, const std::string& sampler, int steps) {
  v1::EditRequest r;
  auto src = client::ReadSource(path);
  EXPECT_TRUE(src.ok()) << src.status();
  *r.mutable_source() = *src;
  r.set_instruction("raise your left arm");
  r.mutable_sampling()->set_sampler(sampler);
  r.mutable_sampling()->set_steps(steps);
  return r;
}

TEST_F(ClientTest, LibraryCallbacksAsyncCancelAndRetry) {
  client::ClientOptions o;
  o.target = server_.address();
  auto c = client::Client::Create(o);
  ASSERT_TRUE(c.ok()) << c.status();
  int queued = 0, progress = 0, previews = 0;
  client::EditCallbacks cb;
  cb.on_queued = [&](const v1::Queued&) { ++queued; };
  cb.on_progress = [&](const v1::Progress&) { ++progress; };
  cb.on_preview = [&](const v1::Preview&) { ++previews; };
  v1::EditRequest r = WalkRequest(walk_, "ddim", 4);
  r.set_preview_every(2);
  auto res = (*c)->Edit(r, cb);
  ASSERT_TRUE(res.ok()) << res.status();
  EXPECT_EQ(queued, 1);
  EXPECT_GE(progress, 1);
  EXPECT_GE(previews, 1);
  EXPECT_EQ(res->motion().num_frames(), 240);  // the walk's own 240 frames at 60 fps
  EXPECT_FLOAT_EQ(res->motion().fps(), 60.0f);
  EXPECT_TRUE((*c)->Health().ok());
  EXPECT_EQ((*c)->GetModelInfo()->name(), "tiny");
  // Async + cancel.
  std::promise<void> running;
  std::once_flag once;
  client::EditCallbacks on_first;
  on_first.on_progress = [&](const v1::Progress&) { std::call_once(once, [&] { running.set_value(); }); };
  auto pending = (*c)->EditAsync(WalkRequest(walk_, "ddpm", 300), on_first);
  ASSERT_EQ(running.get_future().wait_for(std::chrono::seconds(60)), std::future_status::ready);  // it runs
  pending->Cancel();
  EXPECT_EQ(pending->Wait().status().code(), absl::StatusCode::kCancelled);
  // A deadline: a quarter of what the same edit takes on this machine.
  const auto begin = std::chrono::steady_clock::now();
  ASSERT_TRUE((*c)->Edit(WalkRequest(walk_, "ddpm", 300)).ok());
  client::CallOptions call;
  call.timeout_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count() / 4;
  EXPECT_EQ((*c)->Edit(WalkRequest(walk_, "ddpm", 300), {}, call).status().code(),
            absl::StatusCode::kDeadlineExceeded) << "deadline " << call.timeout_s << " s";
  // Retry on UNAVAILABLE: a server that comes up while the client backs off.
  testing::ServerProcess late;
  client::ClientOptions lo;
  lo.target = "127.0.0.1:" + std::to_string(testing::FreeTcpPort());
  lo.max_attempts = 100;  // ~100 s of 1 s retries: a loaded CI machine can take long to start a server
  lo.initial_backoff_s = 0.3;
  lo.max_backoff_s = 1.0;
  auto lc = client::Client::Create(lo);
  // Its first attempt finds nothing listening: starting a server process and
  // loading its model takes far longer than the attempt.
  auto waiting = (*lc)->EditAsync(WalkRequest(walk_, "ddim", 2));
  ASSERT_TRUE(late.Start({"--model=" + ClientModel(), "--max_frames=128", "--listen=" + lo.target})) << late.log();
  auto after = waiting->Wait();
  EXPECT_TRUE(after.ok()) << after.status();
  // No retry on other errors: INVALID_ARGUMENT comes back at once.
  v1::EditRequest bad = WalkRequest(walk_, "ddim", 2);
  bad.set_instruction("");
  EXPECT_EQ((*lc)->Edit(bad).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(BackoffTest, GrowsToItsCapWithBoundedJitter) {
  client::Backoff b(0.2, 1.0, 0.2, /*seed=*/7);
  const double expected[] = {0.2, 0.4, 0.8, 1.0, 1.0, 1.0};
  std::vector<double> waits;
  for (double e : expected) {
    const double w = b.Next();
    EXPECT_GE(w, e * 0.8);
    EXPECT_LE(w, e * 1.2);
    waits.push_back(w);
  }
  // Jittered: two clients that failed together wait differently.
  client::Backoff other(0.2, 1.0, 0.2, /*seed=*/8);
  EXPECT_NE(other.Next(), waits[0]);
  client::Backoff none(0.2, 1.0, 0.0, 9);
  EXPECT_DOUBLE_EQ(none.Next(), 0.2);
}

// A copy of the tiny model whose config.json is a FIFO: the server listens,
// and its load waits until the test writes the config in.
struct LoadingModel {
  std::string dir, config;
  LoadingModel() {
    dir = testing::MakeTempDir("client_loading_model");
    for (const auto& e : std::filesystem::directory_iterator(ClientModel()))
      std::filesystem::copy(e.path(), dir + "/" + e.path().filename().string());
    std::ifstream in(dir + "/config.json");
    config.assign(std::istreambuf_iterator<char>(in), {});
    std::filesystem::remove(dir + "/config.json");
    EXPECT_EQ(mkfifo((dir + "/config.json").c_str(), 0600), 0);
  }
  void FinishLoading() const {
    std::ofstream f(dir + "/config.json");  // opens once the server reads
    f << config;
  }
};

TEST(ClientRetryTest, ModelInfoRetriesWhileTheModelLoads) {
  LoadingModel model;
  testing::ServerProcess s;
  ASSERT_TRUE(s.Start({"--model=" + model.dir, "--max_frames=128"}, {}, "loading the model")) << s.log();
  client::ClientOptions o;
  o.target = s.address();
  o.max_attempts = 1000;
  o.initial_backoff_s = 0.05;
  o.max_backoff_s = 0.2;
  std::promise<void> retried;
  std::once_flag once;
  o.on_retry = [&](const absl::Status& status, int attempt, double wait_s) {
    EXPECT_EQ(status.code(), absl::StatusCode::kUnavailable) << status;
    EXPECT_GT(wait_s, 0);
    std::call_once(once, [&] { retried.set_value(); });
  };
  auto c = client::Client::Create(o);
  ASSERT_TRUE(c.ok()) << c.status();
  client::CallOptions call;
  call.timeout_s = 120;
  auto info = std::async(std::launch::async, [&] { return (*c)->GetModelInfo(call); });
  // It was told "not loaded yet" and backs off; then the load finishes.
  ASSERT_EQ(retried.get_future().wait_for(std::chrono::seconds(60)), std::future_status::ready);
  model.FinishLoading();
  auto got = info.get();
  ASSERT_TRUE(got.ok()) << got.status() << "\n" << s.log();
  EXPECT_EQ(got->name(), "tiny");
  EXPECT_TRUE((*c)->Health().ok());
}

TEST(ClientRetryTest, CancelEndsABackoffWaitAtOnce) {
  client::ClientOptions o;
  o.target = "127.0.0.1:" + std::to_string(testing::FreeTcpPort());  // nothing listens
  o.max_attempts = 10;
  o.initial_backoff_s = 3600;  // an hour: only Cancel can end the wait
  o.max_backoff_s = 3600;
  std::promise<void> waiting;
  std::once_flag once;
  o.on_retry = [&](const absl::Status&, int, double) { std::call_once(once, [&] { waiting.set_value(); }); };
  auto c = client::Client::Create(o);
  ASSERT_TRUE(c.ok()) << c.status();
  client::CallOptions no_deadline;
  no_deadline.timeout_s = -1;
  v1::EditRequest r;
  r.set_instruction("raise your left arm higher");
  auto pending = (*c)->EditAsync(r, {}, no_deadline);
  ASSERT_EQ(waiting.get_future().wait_for(std::chrono::seconds(60)), std::future_status::ready);
  pending->Cancel();
  auto done = std::async(std::launch::async, [&] { return pending->Wait(); });
  ASSERT_EQ(done.wait_for(std::chrono::seconds(60)), std::future_status::ready) << "Cancel did not end the wait";
  EXPECT_EQ(done.get().status().code(), absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace motionedit
