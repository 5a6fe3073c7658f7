// End to end: the real motionedit-server binary on loopback ports with a tiny
// random-weight checkpoint made here, driven through the generated gRPC stubs:
// streamed edits, model info, validation naming the field, health and
// reflection, concurrency and metrics, queue limits, cancellation and
// deadlines, the three batching policies, bearer tokens over TLS, environment
// configuration and the SIGTERM drain.
#include <signal.h>
#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <functional>
#include <future>
#include <memory>
#include <thread>

#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "grpc/health/v1/health.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "model/data/synth.h"
#include "model/motion/features.h"
#include "model/motion/motion.h"
#include "motionedit/v1/motionedit.grpc.pb.h"
#include "nlohmann/json.hpp"
#include "tests/server_test_process.h"
#include "tests/test_util.h"
#include "tests/tiny_checkpoint.h"

namespace motionedit {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string Model() {
  static const std::string dir = testing::WriteTinyCheckpoint(testing::MakeTempDir("server_model") + "/ck", 128);
  return dir;
}

// A synthetic source as poses + trans at 30 fps (n frames).
v1::Motion SourceMotion(int n = 40, int index = 0) {
  data::SynthOptions opt;
  opt.compute_softdtw = false;
  motion::Features f;
  for (int i = index; f.num_frames < n; ++i) f = data::GenerateTriplet(opt, i)->source;
  f.num_frames = n;
  f.data.resize(static_cast<size_t>(n) * motion::kFeatureDims);
  auto m = motion::DecodeFeatures(f);
  v1::Motion out;
  out.set_fps(30);
  out.set_num_frames(n);
  out.mutable_poses()->Assign(m->poses.begin(), m->poses.end());
  out.mutable_trans()->Assign(m->trans.begin(), m->trans.end());
  return out;
}

v1::EditRequest Request(const std::string& id, const std::string& sampler = "ddim", int steps = 5) {
  v1::EditRequest r;
  r.set_request_id(id);
  *r.mutable_source() = SourceMotion();
  r.set_instruction("raise your left arm higher");
  r.mutable_sampling()->set_sampler(sampler);
  r.mutable_sampling()->set_steps(steps);
  return r;
}

struct EditOutcome {
  grpc::Status status;
  std::vector<v1::EditEvent> events;
};

// on_event, when set, is called after each event arrives (from the calling thread).
EditOutcome RunEdit(v1::MotionEditor::Stub& stub, const v1::EditRequest& r, double deadline_s = 60,
                    const std::string& token = "", const std::function<void(const v1::EditEvent&)>& on_event = {}) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(static_cast<int>(deadline_s * 1000)));
  if (!token.empty()) ctx.AddMetadata("authorization", "Bearer " + token);
  EditOutcome out;
  auto reader = stub.Edit(&ctx, r);
  v1::EditEvent ev;
  while (reader->Read(&ev)) {
    out.events.push_back(ev);
    if (on_event) on_event(ev);
  }
  out.status = reader->Finish();
  return out;
}

std::unique_ptr<v1::MotionEditor::Stub> Stub(const testing::ServerProcess& s) {
  return v1::MotionEditor::NewStub(grpc::CreateChannel(s.address(), grpc::InsecureChannelCredentials()));
}

// Runs an edit (by default DDPM-300 of a source of `frames` frames) on its
// own thread and returns once its first denoising step has been reported, so
// that it is surely in flight (not queued, not done). `on_event` sees every
// event on the edit's thread. Used from the test's thread only.
// How long `r` takes run alone to the end on this machine, in seconds (as
// request id r's + "-timing"); -1 if it fails. Tests that need an edit to
// outlast a deadline set the deadline to a fraction of it, so that a faster
// machine does not finish the edit in time.
double SecondsToFinish(v1::MotionEditor::Stub& stub, v1::EditRequest r) {
  r.set_request_id(r.request_id() + "-timing");
  const auto begin = std::chrono::steady_clock::now();
  if (!RunEdit(stub, r, 120).status.ok()) return -1;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
}

class InFlightEdit {
 public:
  InFlightEdit(const testing::ServerProcess& server, int frames) : InFlightEdit(server, InFlightRequest(frames)) {}
  InFlightEdit(const testing::ServerProcess& server, v1::EditRequest r,
               std::function<void(const v1::EditEvent&)> on_event = {})
      : stub_(Stub(server)) {
    std::promise<void> started;
    std::future<void> running = started.get_future();
    // Told once, from the edit's thread: at its first step, or at its end.
    thread_ = std::thread([this, r, on_event, started = std::move(started)]() mutable {
      bool told = false;
      auto tell = [&] {
        if (!told) started.set_value(), told = true;
      };
      outcome_ = RunEdit(*stub_, r, 120, "", [&](const v1::EditEvent& ev) {
        if (ev.has_progress()) tell();
        if (on_event) on_event(ev);
      });
      done_ = true;
      tell();
    });
    running.wait();
  }
  ~InFlightEdit() {
    if (thread_.joinable()) thread_.join();
  }
  // Whether the edit has ended.
  bool done() const { return done_; }
  // Waits for the edit to end and returns how it ended.
  EditOutcome Finish() {
    if (thread_.joinable()) thread_.join();
    return outcome_;
  }

 private:
  static v1::EditRequest InFlightRequest(int frames) {
    v1::EditRequest r = Request("inflight", "ddpm", 300);
    *r.mutable_source() = SourceMotion(frames);
    return r;
  }
  std::unique_ptr<v1::MotionEditor::Stub> stub_;
  EditOutcome outcome_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// Scrapes the metrics until `name` reads `value` (the server records a
// request's end just before or after the client sees it); false after 20 s.
bool WaitForMetric(int port, const std::string& name, double value) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (testing::MetricValue(testing::ScrapeMetrics(port), name) != value) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::yield();
  }
  return true;
}

class ServerTest : public ::testing::Test {
 protected:
  void StartServer(std::vector<std::string> args = {}, const std::vector<std::string>& env = {}) {
    args.push_back("--model=" + Model());
    args.push_back("--max_frames=128");
    ASSERT_TRUE(server_.Start(args, env)) << server_.log();
    stub_ = Stub(server_);
  }
  testing::ServerProcess server_;
  std::unique_ptr<v1::MotionEditor::Stub> stub_;
};

TEST_F(ServerTest, EditStreamsQueuedProgressPreviewsAndResult) {
  StartServer();
  v1::EditRequest r = Request("first", "ddim", 6);
  r.set_preview_every(2);
  EditOutcome out = RunEdit(*stub_, r);
  ASSERT_TRUE(out.status.ok()) << out.status.error_message() << server_.log();
  ASSERT_GE(out.events.size(), 3u);
  EXPECT_TRUE(out.events.front().has_queued());
  EXPECT_EQ(out.events.front().queued().request_id(), "first");
  ASSERT_TRUE(out.events.back().has_result());
  int last_step = 0, previews = 0;
  for (const auto& ev : out.events) {
    if (ev.has_progress()) {
      EXPECT_GT(ev.progress().step(), last_step);
      EXPECT_EQ(ev.progress().total_steps(), 6);
      last_step = ev.progress().step();
    }
    if (ev.has_preview()) {
      ++previews;
      EXPECT_EQ(ev.preview().motion().features_size(), 40 * 207);
    }
  }
  EXPECT_EQ(last_step, 6);  // progress ends at N (intermediate steps may coalesce)
  EXPECT_GE(previews, 1);
  const v1::EditResult& res = out.events.back().result();
  EXPECT_EQ(res.request_id(), "first");
  EXPECT_EQ(res.motion().num_frames(), 40);
  EXPECT_FLOAT_EQ(res.motion().fps(), 30.0f);
  EXPECT_EQ(res.motion().poses_size(), 40 * 66);
  EXPECT_EQ(res.motion().trans_size(), 40 * 3);
  EXPECT_EQ(res.joints_size(), 40 * 22 * 3);
  EXPECT_EQ(res.joint_change_size(), 21);
  EXPECT_EQ(res.frame_similarity_size(), 40);
  EXPECT_EQ(res.features_size(), 40 * 207);
  EXPECT_EQ(res.steps(), 6);
  // How far the source lies from the training data, per joint group.
  EXPECT_EQ(res.source_distance().groups_size(), 6);
  EXPECT_GT(res.source_distance().overall(), 0);
  EXPECT_EQ(res.source_distance().worst(), res.source_distance().groups().at(res.source_distance().worst_group()));
  for (const auto& [group, d] : res.source_distance().groups()) EXPECT_LE(d, res.source_distance().worst()) << group;
  EXPECT_DOUBLE_EQ(res.source_distance().warn_above(), 3.0);
  // The request log: one JSON line for the finished edit, and one for a refused one
  // (written after the reply, so waited for).
  EXPECT_TRUE(server_.WaitForLog("\"request_id\":\"first\"")) << server_.log();
  EXPECT_THAT(server_.log(), HasSubstr("\"request_id\":\"first\""));
  EXPECT_THAT(server_.log(), HasSubstr("\"status\":\"OK\""));
  EXPECT_THAT(server_.log(), HasSubstr("\"sampler\":\"ddim\""));
  v1::EditRequest bad = Request("refused-one");
  bad.set_instruction("");
  EXPECT_EQ(RunEdit(*stub_, bad).status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(server_.WaitForLog("\"request_id\":\"refused-one\"")) << server_.log();
  EXPECT_THAT(server_.log(), HasSubstr("\"status\":\"INVALID_ARGUMENT\""));
  // The result stands where the source does.
  EXPECT_NEAR(res.motion().trans(0), r.source().trans(0), 1e-4);
  EXPECT_NEAR(res.motion().trans(1), r.source().trans(1), 1e-4);
  // Another frame rate is resampled to the model's, and a target length is honoured.
  v1::EditRequest r60 = Request("sixty");
  r60.mutable_source()->set_fps(60);
  r60.set_target_frames(30);
  EditOutcome o60 = RunEdit(*stub_, r60);
  ASSERT_TRUE(o60.status.ok()) << o60.status.error_message();
  // The motion comes back at the source's 60 fps: 30 model frames (29/30 s) are 59 frames.
  EXPECT_FLOAT_EQ(o60.events.back().result().motion().fps(), 60.0f);
  EXPECT_EQ(o60.events.back().result().motion().num_frames(), 59);
  EXPECT_EQ(o60.events.back().result().joints_size(), 59 * 22 * 3);
  EXPECT_EQ(o60.events.back().result().features_size(), 30 * 207);  // features stay at the model's rate
  EXPECT_EQ(o60.events.back().result().frame_similarity_size(), 20);  // 40 frames at 60 fps = 20 at 30
  // At the source's length the edit goes back frame for frame; every frame
  // of the source as sent can be locked.
  v1::EditRequest same = Request("sixty-same");
  same.mutable_source()->set_fps(60);
  for (int f = 0; f < 40; ++f) same.mutable_controls()->add_locked_frames(f);
  EditOutcome o_same = RunEdit(*stub_, same);
  ASSERT_TRUE(o_same.status.ok()) << o_same.status.error_message();
  EXPECT_EQ(o_same.events.back().result().motion().num_frames(), 40);
  EXPECT_FLOAT_EQ(o_same.events.back().result().motion().fps(), 60.0f);
  EXPECT_GE(o_same.events.back().result().queue_seconds(), 0);
  // output_fps asks for another rate.
  v1::EditRequest at30 = Request("sixty-at-30");
  at30.mutable_source()->set_fps(60);
  at30.set_output_fps(30);
  EditOutcome o30 = RunEdit(*stub_, at30);
  ASSERT_TRUE(o30.status.ok()) << o30.status.error_message();
  EXPECT_EQ(o30.events.back().result().motion().num_frames(), 20);
  EXPECT_FLOAT_EQ(o30.events.back().result().motion().fps(), 30.0f);
}

TEST_F(ServerTest, ModelInfo) {
  StartServer({"--max_active=5", "--batching=request"});
  grpc::ClientContext ctx;
  v1::ModelInfo info;
  ASSERT_TRUE(stub_->GetModelInfo(&ctx, {}, &info).ok());
  EXPECT_EQ(info.name(), "tiny");
  EXPECT_EQ(info.architecture(), "fusion");
  EXPECT_FLOAT_EQ(info.fps(), 30.0f);
  EXPECT_EQ(info.samplers_size(), 3);
  EXPECT_EQ(info.device(), "cpu");
  EXPECT_EQ(info.batching(), "request");
  EXPECT_EQ(info.limits().max_active(), 5);
  EXPECT_EQ(info.limits().max_frames(), 128);
  EXPECT_THAT(info.config_json(), HasSubstr("\"d_model\": 32"));
  // The model folder's name, not the server's filesystem path.
  EXPECT_FALSE(info.checkpoint().empty());
  EXPECT_EQ(info.checkpoint().find('/'), std::string::npos) << info.checkpoint();
}

TEST_F(ServerTest, BadInputIsInvalidArgumentNamingTheField) {
  StartServer({"--max_instruction_bytes=64"});
  struct Case {
    std::string expect;
    std::function<void(v1::EditRequest*)> mutate;
  };
  const std::vector<Case> cases = {
      {"source.poses has", [](v1::EditRequest* r) { r->mutable_source()->mutable_poses()->RemoveLast(); }},
      {"source.trans has", [](v1::EditRequest* r) { r->mutable_source()->mutable_trans()->Add(0); }},
      {"source.trans[4] is not finite", [](v1::EditRequest* r) { r->mutable_source()->set_trans(4, NAN); }},
      {"source.poses[7] is not finite", [](v1::EditRequest* r) { r->mutable_source()->set_poses(7, INFINITY); }},
      {"source.num_frames must be > 0", [](v1::EditRequest* r) { r->mutable_source()->set_num_frames(0); }},
      {"source.fps must be > 0", [](v1::EditRequest* r) { r->mutable_source()->set_fps(-5); }},
      {"at most 128", [](v1::EditRequest* r) { r->mutable_source()->set_fps(5); }},  // 40 frames at 5 fps = 240
      {"source.features has", [](v1::EditRequest* r) {
         r->mutable_source()->clear_poses();
         r->mutable_source()->clear_trans();
         r->mutable_source()->add_features(0.5f);
       }},
      {"source is missing", [](v1::EditRequest* r) { r->clear_source(); }},
      {"instruction is empty", [](v1::EditRequest* r) { r->set_instruction(""); }},
      {"instruction has 100 bytes; at most 64", [](v1::EditRequest* r) { r->set_instruction(std::string(100, 'a')); }},
      {"sampling.sampler 'euler'", [](v1::EditRequest* r) { r->mutable_sampling()->set_sampler("euler"); }},
      {"sampling.steps 5000", [](v1::EditRequest* r) { r->mutable_sampling()->set_steps(5000); }},
      {"controls.locked_joints: joint 30", [](v1::EditRequest* r) { r->mutable_controls()->add_locked_joints(30); }},
      {"controls.locked_frames: frame 99", [](v1::EditRequest* r) { r->mutable_controls()->add_locked_frames(99); }},
      {"controls.strength", [](v1::EditRequest* r) { r->mutable_controls()->set_strength(1.5f); }},
      {"target_frames 500", [](v1::EditRequest* r) { r->set_target_frames(500); }},
  };
  for (const Case& c : cases) {
    v1::EditRequest r = Request("bad");
    c.mutate(&r);
    EditOutcome out = RunEdit(*stub_, r);
    EXPECT_EQ(out.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.expect;
    EXPECT_THAT(out.status.error_message(), HasSubstr(c.expect));
    EXPECT_TRUE(out.events.empty()) << c.expect;
  }
  // The server is unharmed.
  EXPECT_TRUE(RunEdit(*stub_, Request("good")).status.ok());
  // A sampler alias that diffusion/ accepts is accepted at the edge too.
  EXPECT_TRUE(RunEdit(*stub_, Request("alias", "DPM++2M", 3)).status.ok());
}

TEST_F(ServerTest, HealthAndReflection) {
  StartServer();
  auto channel = grpc::CreateChannel(server_.address(), grpc::InsecureChannelCredentials());
  auto health = grpc::health::v1::Health::NewStub(channel);
  for (const std::string service : {"", "motionedit.v1.MotionEditor"}) {
    grpc::ClientContext ctx;
    grpc::health::v1::HealthCheckRequest req;
    req.set_service(service);
    grpc::health::v1::HealthCheckResponse resp;
    ASSERT_TRUE(health->Check(&ctx, req, &resp).ok()) << service;
    EXPECT_EQ(resp.status(), grpc::health::v1::HealthCheckResponse::SERVING) << service;
  }
  auto reflection = grpc::reflection::v1alpha::ServerReflection::NewStub(channel);
  grpc::ClientContext ctx;
  auto stream = reflection->ServerReflectionInfo(&ctx);
  grpc::reflection::v1alpha::ServerReflectionRequest req;
  req.set_list_services("");
  ASSERT_TRUE(stream->Write(req));
  grpc::reflection::v1alpha::ServerReflectionResponse resp;
  ASSERT_TRUE(stream->Read(&resp));
  std::vector<std::string> names;
  for (const auto& s : resp.list_services_response().service()) names.push_back(s.name());
  EXPECT_THAT(names, ::testing::Contains("motionedit.v1.MotionEditor"));
  EXPECT_THAT(names, ::testing::Contains("grpc.health.v1.Health"));
  stream->WritesDone();
}

TEST_F(ServerTest, ConcurrentEditsShareBatchesAndAreCounted) {
  StartServer();
  std::vector<std::thread> threads;
  std::atomic<int> ok{0};
  for (int i = 0; i < 6; ++i)
    threads.emplace_back([&, i] {
      auto stub = Stub(server_);
      if (RunEdit(*stub, Request("c" + std::to_string(i), "ddpm", 60)).status.ok()) ++ok;
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(ok.load(), 6);
  const std::string m = testing::ScrapeMetrics(server_.metrics_port());
  EXPECT_EQ(testing::MetricValue(m, "motionedit_requests_total{status=\"OK\"}"), 6) << m;
  const double steps = testing::MetricValue(m, "motionedit_denoising_steps_total");
  const double slot_steps = testing::MetricValue(m, "motionedit_slot_steps_total");
  EXPECT_EQ(slot_steps, 6 * 60);
  EXPECT_LT(steps, slot_steps) << "edits never shared a step";
  EXPECT_EQ(testing::MetricValue(m, "motionedit_request_latency_seconds_count"), 6);
  EXPECT_EQ(testing::MetricValue(m, "motionedit_time_to_first_progress_seconds_count"), 6);
  EXPECT_EQ(testing::MetricValue(m, "motionedit_source_distance_count"), 6);
  EXPECT_EQ(testing::MetricValue(m, "motionedit_active_requests"), 0);
  EXPECT_THAT(m, HasSubstr("motionedit_model_info{"));
  EXPECT_THAT(m, HasSubstr("motionedit_step_seconds_bucket"));
  EXPECT_THAT(m, HasSubstr("motionedit_batch_size_bucket"));
}

TEST_F(ServerTest, ShortRequestFinishesWhileLongOnesRun) {
  StartServer();
  InFlightEdit long0(server_, Request("long0", "ddpm", 300)), long1(server_, Request("long1", "ddpm", 300));
  EditOutcome quick = RunEdit(*stub_, Request("short", "ddim", 5));
  EXPECT_TRUE(quick.status.ok());
  const bool longs_finished_before_short = long0.done() || long1.done();
  EXPECT_TRUE(long0.Finish().status.ok());
  EXPECT_TRUE(long1.Finish().status.ok());
  EXPECT_FALSE(longs_finished_before_short) << "the short edit waited for the long ones";
}

TEST_F(ServerTest, SameSeedSameResultAloneAndUnderLoad) {
  StartServer();
  v1::EditRequest r = Request("seeded", "ddim", 8);
  r.mutable_sampling()->set_seed(1234);
  EditOutcome alone = RunEdit(*stub_, r);
  ASSERT_TRUE(alone.status.ok());
  std::vector<std::unique_ptr<InFlightEdit>> load;
  for (int i = 0; i < 3; ++i) {
    v1::EditRequest other = Request("load" + std::to_string(i), "ddpm", 100);
    other.mutable_source()->CopyFrom(SourceMotion(30 + 10 * i, i + 1));  // other lengths in the batch
    load.push_back(std::make_unique<InFlightEdit>(server_, other));
  }
  EditOutcome loaded = RunEdit(*stub_, r);
  for (auto& edit : load) EXPECT_TRUE(edit->Finish().status.ok());
  ASSERT_TRUE(loaded.status.ok());
  const auto &a = alone.events.back().result().features(), &b = loaded.events.back().result().features();
  ASSERT_EQ(a.size(), b.size());
  float worst = 0;
  for (int i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a.Get(i) - b.Get(i)));
  EXPECT_LT(worst, 1e-4);
}

TEST_F(ServerTest, SlowReaderDoesNotStallTheBatch) {
  StartServer();
  // A reader that stops reading after its first progress, on a 300-step edit
  // with a 33 kB preview every step (enough to fill gRPC's flow-control
  // window, so the server's writes really wait), beside a normal edit. It
  // reads on only once the engine has finished both edits.
  v1::EditRequest r = Request("slow-reader", "ddpm", 300);
  r.set_preview_every(1);
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  InFlightEdit slow(server_, r, [released, blocked = false](const v1::EditEvent& ev) mutable {
    if (!blocked && ev.has_progress()) blocked = true, released.wait();
  });
  const auto start = std::chrono::steady_clock::now();
  EditOutcome fast = RunEdit(*stub_, Request("fast-reader", "ddpm", 100));
  const double fast_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(WaitForMetric(server_.metrics_port(), "motionedit_active_requests", 0));  // the slow edit is done too
  release.set_value();
  const EditOutcome slow_outcome = slow.Finish();
  const grpc::Status slow_status = slow_outcome.status;
  const int slow_events = static_cast<int>(slow_outcome.events.size());
  EXPECT_TRUE(fast.status.ok());
  EXPECT_TRUE(slow_status.ok()) << slow_status.error_message();
  // 300 progress events and 300 previews were produced: most coalesced or
  // were dropped while the slow reader's writes waited.
  EXPECT_LT(slow_events, 400);
  EXPECT_LT(fast_s, 5.0);
}

TEST_F(ServerTest, EngineFailureIsInternalAndTheServerKeepsServing) {
  // A model whose output layer is NaN: every edit fails to decode in the engine.
  const std::string dir = testing::WriteTinyCheckpoint(testing::MakeTempDir("nan_model") + "/ck", 128);
  {
    std::fstream f(dir + "/model.safetensors", std::ios::in | std::ios::out | std::ios::binary);
    uint64_t n = 0;
    f.read(reinterpret_cast<char*>(&n), 8);
    std::string header(n, '\0');
    f.read(header.data(), static_cast<std::streamsize>(n));
    auto h = nlohmann::json::parse(header);
    const uint64_t begin = h["out.weight"]["data_offsets"][0], end = h["out.weight"]["data_offsets"][1];
    const float nan = NAN;
    f.seekp(static_cast<std::streamoff>(8 + n + begin));
    for (uint64_t i = begin; i < end; i += 4) f.write(reinterpret_cast<const char*>(&nan), 4);
  }
  ASSERT_TRUE(server_.Start({"--model=" + dir, "--max_frames=128"})) << server_.log();
  stub_ = Stub(server_);
  EditOutcome out = RunEdit(*stub_, Request("nan"));
  EXPECT_EQ(out.status.error_code(), grpc::StatusCode::INTERNAL);
  EXPECT_THAT(out.status.error_message(), HasSubstr("could not be decoded"));
  // Still serving: model info, health, and the next request gets its own answer.
  grpc::ClientContext ctx;
  v1::ModelInfo info;
  EXPECT_TRUE(stub_->GetModelInfo(&ctx, {}, &info).ok());
  EXPECT_EQ(RunEdit(*stub_, Request("again")).status.error_code(), grpc::StatusCode::INTERNAL);
  const std::string m = testing::ScrapeMetrics(server_.metrics_port());
  EXPECT_EQ(testing::MetricValue(m, "motionedit_requests_total{status=\"INTERNAL\"}"), 2) << m;
}

TEST_F(ServerTest, FullQueueIsResourceExhausted) {
  StartServer({"--max_active=1", "--max_queue=1"});
  // The first edit takes the one slot before the others arrive (else two
  // arrivals can both find it still queued, and only one fits).
  InFlightEdit first(server_, Request("q0", "ddpm", 300));
  std::vector<std::thread> threads;
  std::vector<grpc::StatusCode> codes(5);
  for (int i = 1; i < 5; ++i) {
    threads.emplace_back([&, i] {
      auto stub = Stub(server_);
      codes[i] = RunEdit(*stub, Request("q" + std::to_string(i), "ddpm", 300)).status.error_code();
    });
  }
  for (auto& t : threads) t.join();
  codes[0] = first.Finish().status.error_code();
  const int exhausted = std::count(codes.begin(), codes.end(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  const int ok = std::count(codes.begin(), codes.end(), grpc::StatusCode::OK);
  EXPECT_GE(exhausted, 1);
  EXPECT_GE(ok, 2);  // one active + one queued at least
  EXPECT_EQ(exhausted + ok, 5);
}

// --max_streams bounds the calls of one client connection (HTTP/2
// MAX_CONCURRENT_STREAMS): with 1, a second call on the connection of a
// running edit waits for a stream and never reaches the server, while a call
// on another connection runs at once.
TEST_F(ServerTest, MaxStreamsBoundsTheCallsOfOneConnection) {
  StartServer({"--max_streams=1", "--max_active=4"});
  auto shared = Stub(server_);
  v1::EditRequest r = Request("holder", "ddpm", 300);
  *r.mutable_source() = SourceMotion(128);
  // The waiting call's deadline is a quarter of what the long edit takes on
  // this machine, so the long edit outlives it on a fast machine too.
  const double whole_s = SecondsToFinish(*Stub(server_), r);
  ASSERT_GT(whole_s, 0);
  // The long edit holds the connection's one stream.
  std::promise<void> started;
  std::atomic<bool> long_done{false};
  std::thread long_edit([&] {
    bool told = false;
    EditOutcome o = RunEdit(*shared, r, 120, "", [&](const v1::EditEvent& ev) {
      if (ev.has_progress() && !told) started.set_value(), told = true;
    });
    long_done = true;
    if (!told) started.set_value();
    EXPECT_TRUE(o.status.ok()) << o.status.error_message();
  });
  started.get_future().wait();
  ASSERT_FALSE(long_done);
  const EditOutcome waiting = RunEdit(*shared, Request("same-connection"), whole_s / 4);
  const bool still_running = !long_done;
  const EditOutcome other = RunEdit(*Stub(server_), Request("other-connection"), 30);
  long_edit.join();
  // The long edit outlived the waiting call, so its stream was never free.
  ASSERT_TRUE(still_running) << "the long edit ended before the check";
  EXPECT_EQ(waiting.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_TRUE(waiting.events.empty());
  EXPECT_TRUE(other.status.ok()) << other.status.error_message();
  EXPECT_TRUE(server_.WaitForLog("\"request_id\":\"other-connection\"")) << server_.log();
  EXPECT_TRUE(server_.WaitForLog("\"request_id\":\"holder\"")) << server_.log();
  // The waiting call never reached the server: no request-log line.
  EXPECT_EQ(server_.log().find("same-connection"), std::string::npos) << server_.log();
}

// --grpc_memory sizes gRPC's ResourceQuota (its buffers across connections).
// A message far above the quota is not taken in: the call fails before the
// service sees it (no request-log line), while without the quota the same
// message reaches the validator (INVALID_ARGUMENT, logged). Small edits run
// before and after: the quota protects the replica, it does not wedge it.
TEST_F(ServerTest, GrpcMemoryQuotaRefusesAMessageBeyondIt) {
  // 60,000 frames of poses + trans (the source's layout): about 16 MB on the wire.
  constexpr int kFrames = 60000;
  v1::EditRequest big = Request("big");
  v1::Motion* m = big.mutable_source();
  m->set_num_frames(kFrames);
  m->mutable_poses()->Resize(kFrames * motion::kPoseDims, 0.1f);
  m->mutable_trans()->Resize(kFrames * 3, 0.1f);
  ASSERT_GT(big.ByteSizeLong(), size_t{14} << 20);
  {
    testing::ServerProcess open;
    ASSERT_TRUE(open.Start({"--model=" + Model(), "--max_frames=128"})) << open.log();
    const EditOutcome o = RunEdit(*Stub(open), big, 60);
    EXPECT_EQ(o.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << o.status.error_message();
    EXPECT_THAT(o.status.error_message(), HasSubstr("at most 128"));
  }
  StartServer({"--grpc_memory=1048576"});
  EXPECT_TRUE(RunEdit(*stub_, Request("before")).status.ok());
  const EditOutcome o = RunEdit(*Stub(server_), big, 60);
  // gRPC resets the stream (ENHANCE_YOUR_CALM): RESOURCE_EXHAUSTED at the client.
  EXPECT_EQ(o.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << o.status.error_message();
  EXPECT_TRUE(o.events.empty());
  const EditOutcome after = RunEdit(*Stub(server_), Request("after"));
  EXPECT_TRUE(after.status.ok()) << after.status.error_message();
  EXPECT_TRUE(server_.WaitForLog("\"request_id\":\"after\"")) << server_.log();
  EXPECT_EQ(server_.log().find("\"request_id\":\"big\""), std::string::npos) << server_.log();
}

TEST_F(ServerTest, CancelAndDeadlineFreeTheSlot) {
  StartServer({"--max_active=1"});
  // The deadline is a quarter of what the same edit takes on this machine
  // (a fixed 0.3 s once outlasted 300 steps on 40 frames on CI's machine).
  v1::EditRequest slow = Request("slow", "ddpm", 300);
  *slow.mutable_source() = SourceMotion(128);
  const double whole_s = SecondsToFinish(*stub_, slow);
  ASSERT_GT(whole_s, 0);
  EditOutcome late = RunEdit(*stub_, slow, whole_s / 4);
  EXPECT_EQ(late.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << "the whole edit took " << whole_s << " s";
  {
    grpc::ClientContext ctx;
    auto reader = stub_->Edit(&ctx, Request("cancelled", "ddpm", 300));
    v1::EditEvent ev;
    ASSERT_TRUE(reader->Read(&ev));  // queued
    ctx.TryCancel();
    while (reader->Read(&ev)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  // The single slot is free again: a new edit runs to the end.
  EXPECT_TRUE(RunEdit(*stub_, Request("after")).status.ok());
  EXPECT_TRUE(WaitForMetric(server_.metrics_port(), "motionedit_requests_total{status=\"CANCELLED\"}", 2));
  const std::string m = testing::ScrapeMetrics(server_.metrics_port());
  EXPECT_EQ(testing::MetricValue(m, "motionedit_active_requests"), 0);
}

TEST_F(ServerTest, RequestAndNoneBatchingPolicies) {
  for (const std::string policy : {"request", "none"}) {
    testing::ServerProcess s;
    ASSERT_TRUE(s.Start({"--model=" + Model(), "--max_frames=128", "--batching=" + policy, "--max_active=4",
                         "--max_queue_delay=50ms"}))
        << s.log();
    std::vector<std::thread> threads;
    std::atomic<int> ok{0};
    for (int i = 0; i < 4; ++i)
      threads.emplace_back([&, i] {
        auto stub = Stub(s);
        if (RunEdit(*stub, Request(policy + std::to_string(i), "ddim", 10)).status.ok()) ++ok;
      });
    for (auto& t : threads) t.join();
    EXPECT_EQ(ok.load(), 4) << policy;
    const std::string m = testing::ScrapeMetrics(s.metrics_port());
    const double steps = testing::MetricValue(m, "motionedit_denoising_steps_total");
    if (policy == "none") {
      EXPECT_EQ(steps, 40) << "one edit at a time";
    }
    if (policy == "request") {
      EXPECT_LT(steps, 40) << "whole requests batched";
    }
    EXPECT_EQ(s.Signal(SIGTERM), 0) << policy;
  }
}

TEST_F(ServerTest, TokensOverTlsAndOpenHealth) {
  const std::string dir = testing::MakeTempDir("server_tls");
  std::string out;
  ASSERT_EQ(testing::RunCommand("openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost "
                                "-addext subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout " + dir + "/key.pem -out " +
                                    dir + "/cert.pem",
                                &out),
            0)
      << out;
  std::ofstream(dir + "/tokens") << "# accepted tokens\nsecret-one\nsecret-two\n";
  StartServer({"--tls_cert=" + dir + "/cert.pem", "--tls_key=" + dir + "/key.pem", "--token_file=" + dir + "/tokens"});
  std::ifstream cert_file(dir + "/cert.pem");
  std::string cert((std::istreambuf_iterator<char>(cert_file)), {});
  grpc::SslCredentialsOptions o;
  o.pem_root_certs = cert;
  auto channel = grpc::CreateChannel(server_.address(), grpc::SslCredentials(o));
  auto stub = v1::MotionEditor::NewStub(channel);
  EXPECT_EQ(RunEdit(*stub, Request("none")).status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(RunEdit(*stub, Request("wrong"), 60, "nope").status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EditOutcome good = RunEdit(*stub, Request("right"), 60, "secret-two");
  EXPECT_TRUE(good.status.ok()) << good.status.error_message();
  {
    grpc::ClientContext ctx;
    v1::ModelInfo info;
    EXPECT_EQ(stub->GetModelInfo(&ctx, {}, &info).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  // Health needs no token.
  auto health = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext ctx;
  grpc::health::v1::HealthCheckResponse resp;
  EXPECT_TRUE(health->Check(&ctx, {}, &resp).ok());
  // Reflection does, checked in the transport before any handler runs (with
  // --reflection=on; auto turns it off with tokens).
  testing::ServerProcess reflecting;
  ASSERT_TRUE(reflecting.Start({"--model=" + Model(), "--max_frames=128", "--tls_cert=" + dir + "/cert.pem",
                                "--tls_key=" + dir + "/key.pem", "--token_file=" + dir + "/tokens", "--reflection=on"}))
      << reflecting.log();
  auto rchannel = grpc::CreateChannel(reflecting.address(), grpc::SslCredentials(o));
  auto reflection = grpc::reflection::v1alpha::ServerReflection::NewStub(rchannel);
  auto list_services = [&](const std::string& token) {
    grpc::ClientContext rctx;
    if (!token.empty()) rctx.AddMetadata("authorization", "Bearer " + token);
    auto stream = reflection->ServerReflectionInfo(&rctx);
    grpc::reflection::v1alpha::ServerReflectionRequest req;
    req.set_list_services("");
    stream->Write(req);
    stream->WritesDone();
    grpc::reflection::v1alpha::ServerReflectionResponse reply;
    const bool got = stream->Read(&reply);
    const grpc::Status status = stream->Finish();
    return std::make_pair(got && reply.has_list_services_response(), status);
  };
  auto [listed_without, status_without] = list_services("");
  EXPECT_FALSE(listed_without);
  EXPECT_EQ(status_without.error_code(), grpc::StatusCode::UNAUTHENTICATED) << status_without.error_message();
  auto [listed_with, status_with] = list_services("secret-one");
  EXPECT_TRUE(listed_with) << status_with.error_message();
  // Plain text to a TLS port fails.
  EXPECT_FALSE(RunEdit(*Stub(server_), Request("plain"), 5, "secret-one").status.ok());
  EXPECT_THAT(server_.log(), Not(HasSubstr("clear text")));  // with TLS: no warning
  // Tokens without TLS work, with a warning at start.
  testing::ServerProcess plain;
  ASSERT_TRUE(plain.Start({"--model=" + Model(), "--max_frames=128", "--token_file=" + dir + "/tokens"})) << plain.log();
  EXPECT_THAT(plain.log(), HasSubstr("warning: bearer tokens without TLS travel in clear text"));
  EXPECT_TRUE(RunEdit(*Stub(plain), Request("plain-ok"), 60, "secret-one").status.ok());
}

TEST_F(ServerTest, EnvironmentConfiguresFlagsButTheCommandLineWins) {
  StartServer({"--max_active=3", "--chunk_rows=2"},
              {"MOTIONEDIT_MAX_QUEUE=7", "MOTIONEDIT_MAX_ACTIVE=9", "MOTIONEDIT_DEFAULT_SAMPLER=dpmpp2m",
               "MOTIONEDIT_ANCHOR_TO_FLOOR=false", "MOTIONEDIT_CPU_WORKERS=1"});
  grpc::ClientContext ctx;
  v1::ModelInfo info;
  ASSERT_TRUE(stub_->GetModelInfo(&ctx, {}, &info).ok());
  EXPECT_EQ(info.limits().max_queue(), 7);
  EXPECT_EQ(info.limits().max_active(), 3);
  EXPECT_EQ(info.default_sampler(), "dpmpp2m");
  EXPECT_THAT(server_.log(), HasSubstr("max_queue=7"));
  EXPECT_THAT(server_.log(), HasSubstr("anchor_to_floor=false"));
  EXPECT_THAT(server_.log(), HasSubstr("cpu_workers=1 chunk_rows=2"));
  EXPECT_TRUE(RunEdit(*stub_, Request("chunked")).status.ok());  // the engine runs with them
  testing::ServerProcess workers;
  EXPECT_FALSE(workers.Start({"--model=" + Model(), "--cpu_workers=-1"}));
  EXPECT_THAT(workers.log(), HasSubstr("--cpu_workers must be in [0, 256]"));
  // A bad value is refused at start with the variable named.
  testing::ServerProcess bad;
  EXPECT_FALSE(bad.Start({"--model=" + Model()}, {"MOTIONEDIT_MAX_QUEUE=lots"}));
  EXPECT_THAT(bad.log(), HasSubstr("MOTIONEDIT_MAX_QUEUE"));
  // Plaintext on every interface needs TLS or an explicit --allow_insecure.
  testing::ServerProcess open;
  EXPECT_FALSE(open.Start({"--model=" + Model(), "--listen=0.0.0.0:0"}));
  EXPECT_THAT(open.log(), HasSubstr("--allow_insecure"));
  testing::ServerProcess allowed;
  EXPECT_TRUE(allowed.Start({"--model=" + Model(), "--listen=0.0.0.0:0", "--allow_insecure"})) << allowed.log();
}

TEST_F(ServerTest, SigtermDrainsInFlightEditsAndRefusesNewOnes) {
  StartServer({"--drain_timeout=60s"});
  // A client connection that is up before the drain (as a load balancer's is).
  auto channel = grpc::CreateChannel(server_.address(), grpc::InsecureChannelCredentials());
  ASSERT_TRUE(channel->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(20)));
  InFlightEdit edit(server_, 40);
  kill(server_.pid(), SIGTERM);
  // GOAWAY comes at the drain's start, not its end: the connection leaves
  // READY while the edit in flight still runs, so clients go elsewhere.
  ASSERT_TRUE(channel->WaitForStateChange(GRPC_CHANNEL_READY, std::chrono::system_clock::now() + std::chrono::seconds(20)));
  EXPECT_FALSE(edit.done()) << "GOAWAY only after the drain";
  auto stub = v1::MotionEditor::NewStub(channel);
  EditOutcome refused = RunEdit(*stub, Request("refused"));
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::UNAVAILABLE) << refused.status.error_message();
  EditOutcome inflight = edit.Finish();
  EXPECT_TRUE(inflight.status.ok()) << inflight.status.error_message() << "\n" << server_.log();
  EXPECT_TRUE(!inflight.events.empty() && inflight.events.back().has_result());
  EXPECT_EQ(server_.Signal(0), 0) << server_.log();  // it exits on its own, status 0
}

TEST_F(ServerTest, SigtermWhileTheModelLoadsStopsAtOnce) {
  // A model whose config.json is a FIFO nobody writes: the load blocks.
  const std::string dir = testing::MakeTempDir("server_fifo_model");
  ASSERT_EQ(mkfifo((dir + "/config.json").c_str(), 0600), 0);
  testing::ServerProcess loading;
  ASSERT_TRUE(loading.Start({"--model=" + dir}, {}, "loading the model")) << loading.log();
  EXPECT_EQ(loading.Signal(SIGTERM), 0) << loading.log();
  EXPECT_THAT(loading.log(), HasSubstr("SIGTERM while loading the model"));
}

TEST_F(ServerTest, DrainDeadlineCancelsWithAClearStatus) {
  StartServer({"--drain_timeout=100ms"});
  InFlightEdit edit(server_, 128);  // ~1 s of steps left after its first
  EXPECT_EQ(server_.Signal(SIGTERM), 0) << server_.log();
  EditOutcome inflight = edit.Finish();
  EXPECT_EQ(inflight.status.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_THAT(inflight.status.error_message(), HasSubstr("drain deadline"));
}

}  // namespace
}  // namespace motionedit
