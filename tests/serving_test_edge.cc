// The edge: the wire codec (proto/codec), FromProto's wire-shape checks and
// defaults, the one validator (engine::ValidateRequest) and the events'
// conversion to the wire. Torch-free.
#include <cmath>
#include <new>
#include <stdexcept>
#include <set>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "model/engine/errors.h"
#include "model/engine/limits.h"
#include "proto/codec/motion_codec.h"
#include "server/config.h"
#include "server/convert.h"
#include "server/service.h"
#include "tests/serving_test_util.h"

namespace motionedit::testing {
namespace {

using ::testing::HasSubstr;

v1::EditRequest WireRequest() {
  v1::EditRequest r;
  r.set_request_id("w");
  r.set_instruction("turn left");
  *r.mutable_source() = codec::FeaturesToProto(StillSource(10), engine::kModelFps);
  return r;
}

TEST(CodecTest, MotionRoundTripsAndBadSizesNameTheField) {
  motion::Motion m;
  m.fps = 60;
  m.num_frames = 2;
  m.poses.assign(2 * 66, 0.25f);
  m.trans = {0, 0, 1, 0.1f, 0, 1};
  const v1::Motion wire = codec::MotionToProto(m);
  EXPECT_EQ(wire.num_frames(), 2);
  EXPECT_FLOAT_EQ(wire.fps(), 60);
  auto back = codec::MotionFromProto(wire);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->poses, m.poses);
  EXPECT_EQ(back->trans, m.trans);
  v1::Motion broken = wire;
  broken.mutable_poses()->RemoveLast();
  EXPECT_THAT(std::string(codec::MotionFromProto(broken).status().message()), HasSubstr("131 poses"));
  broken.set_num_frames(0);
  EXPECT_THAT(std::string(codec::MotionFromProto(broken).status().message()), HasSubstr("num_frames"));
  const v1::Motion f = codec::FeaturesToProto(StillSource(3), 30);
  EXPECT_EQ(f.features_size(), 3 * motion::kFeatureDims);
  EXPECT_EQ(f.poses_size(), 0);
}

TEST(EdgeTest, FromProtoAppliesTheWireDefaults) {
  v1::EditRequest w = WireRequest();
  w.mutable_sampling()->set_sampler("DPM++2M");  // an alias
  auto r = server::FromProto(w, {}, "ddim");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->sampler, "dpmpp2m");
  EXPECT_EQ(r->strength, 1.0);         // wire 0
  EXPECT_LT(r->guidance_text, 0);      // wire 0: the model's default
  EXPECT_NE(r->seed, 0u);              // derived from the request id
  EXPECT_EQ(r->source.num_frames, 10);
  EXPECT_TRUE(engine::ValidateRequest(*r, {}).ok());
  w.mutable_sampling()->clear_sampler();
  EXPECT_EQ(server::FromProto(w, {}, "ddim")->sampler, "ddim");  // the server's default sampler
  w.mutable_sampling()->set_guidance_text(-1);
  EXPECT_THAT(std::string(server::FromProto(w, {}, "ddpm").status().message()), HasSubstr("sampling.guidance_text"));
  // A source that would resample past the limit is refused before it is decoded.
  w = WireRequest();
  w.mutable_source()->set_fps(1);
  auto big = server::FromProto(w, {.max_frames = 200}, "ddpm");
  EXPECT_THAT(std::string(big.status().message()), HasSubstr("at most 200"));
}

TEST(EdgeTest, RequestIdsAreAssignedAndSeedsArePortable) {
  v1::EditRequest w = WireRequest();
  w.clear_request_id();
  auto a = server::FromProto(w, {}, "ddpm"), b = server::FromProto(w, {}, "ddpm");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_THAT(a->id, ::testing::StartsWith("req-"));
  EXPECT_NE(a->id, b->id);      // server-assigned, fresh each time
  EXPECT_NE(a->seed, b->seed);  // seed 0 without an id: random
  w.set_request_id("abc");
  EXPECT_EQ(server::FromProto(w, {}, "ddpm")->seed, 0xe71fa2190541574bull);  // FNV-1a("abc") on every build
  w.mutable_sampling()->set_seed(42);
  EXPECT_EQ(server::FromProto(w, {}, "ddpm")->seed, 42u);
}

TEST(EdgeTest, TheValidatorNamesTheField) {
  const engine::Limits limits{.max_frames = 64, .max_steps = 50, .max_instruction_bytes = 24};
  struct Case {
    std::string expect;
    std::function<void(engine::EditRequest&)> mutate;
  };
  const std::vector<Case> cases = {
      {"at most 64", [](engine::EditRequest& r) { r.source = StillSource(65); }},
      {"target_frames 70", [](engine::EditRequest& r) { r.target_frames = 70; }},
      {"instruction is empty", [](engine::EditRequest& r) { r.instruction = "  \t"; }},
      {"instruction has 25 bytes; at most 24", [](engine::EditRequest& r) { r.instruction = std::string(25, 'a'); }},
      {"sampling.sampler 'euler'", [](engine::EditRequest& r) { r.sampler = "euler"; }},
      {"sampling.steps 51", [](engine::EditRequest& r) { r.steps = 51; }},
      {"sampling.eta", [](engine::EditRequest& r) { r.eta = NAN; }},
      {"guidance scale 200", [](engine::EditRequest& r) { r.guidance_text = 200; }},
      {"controls.strength 1.5", [](engine::EditRequest& r) { r.strength = 1.5; }},
      {"controls.strength nan", [](engine::EditRequest& r) { r.strength = NAN; }},
      {"preview_every", [](engine::EditRequest& r) { r.preview_every = -1; }},
      {"controls.locked_joints: joint 22", [](engine::EditRequest& r) { r.locked_joints = {22}; }},
      {"controls.locked_frames: frame 20", [](engine::EditRequest& r) { r.locked_frames = {20}; }},
      {"target_frames equal", [](engine::EditRequest& r) { r.strength = 0.5, r.target_frames = 30; }},
      {"resample first", [](engine::EditRequest& r) { r.source.fps = 60; }},
      {"non-finite", [](engine::EditRequest& r) { r.source.data[5] = INFINITY; }},
  };
  for (const Case& c : cases) {
    engine::EditRequest r = FakeRequest("v", 3, 20);
    ASSERT_TRUE(engine::ValidateRequest(r, limits).ok());
    c.mutate(r);
    absl::Status s = engine::ValidateRequest(r, limits);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.expect;
    EXPECT_THAT(std::string(s.message()), HasSubstr(c.expect));
  }
}

TEST(EdgeTest, TokensCompareInConstantTime) {
  EXPECT_TRUE(server::ConstantTimeEqual("secret", "secret"));
  EXPECT_FALSE(server::ConstantTimeEqual("secret", "secreT"));
  EXPECT_FALSE(server::ConstantTimeEqual("secret", "secret2"));  // a prefix is not a match
  EXPECT_FALSE(server::ConstantTimeEqual("", "x"));
  EXPECT_TRUE(server::ConstantTimeEqual("", ""));
  const std::set<std::string> tokens = {"alpha", "beta"};
  EXPECT_TRUE(server::TokenAccepted(tokens, "beta"));
  EXPECT_FALSE(server::TokenAccepted(tokens, "gamma"));
  EXPECT_FALSE(server::TokenAccepted({}, "alpha"));
  // Which token matched names the caller (fair admission), by its place.
  EXPECT_EQ(server::MatchToken(tokens, "alpha"), 0);
  EXPECT_EQ(server::MatchToken(tokens, "beta"), 1);
  EXPECT_EQ(server::MatchToken(tokens, "gamma"), -1);
}

TEST(EdgeTest, OutOfMemoryIsMarkedAndRecognised) {
  const absl::Status oom = engine::OutOfMemoryError("out of memory in a batch of 4");
  EXPECT_EQ(oom.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_TRUE(engine::IsOutOfMemory(oom));
  EXPECT_FALSE(engine::IsOutOfMemory(absl::ResourceExhaustedError("the queue is full")));  // same code, not OOM
  EXPECT_FALSE(engine::IsOutOfMemory(absl::OkStatus()));
  EXPECT_TRUE(engine::IsOutOfMemoryException(std::bad_alloc()));
  EXPECT_TRUE(engine::IsOutOfMemoryException(std::runtime_error("CUDA out of memory. Tried to allocate 2.00 GiB")));
  EXPECT_TRUE(engine::IsOutOfMemoryException(
      std::runtime_error("[enforce fail at alloc_cpu.cpp:83] DefaultCPUAllocator: can't allocate memory")));
  EXPECT_FALSE(engine::IsOutOfMemoryException(std::runtime_error("shape mismatch")));
}

TEST(EdgeTest, OnlyLoopbackAddressesAreLocal) {
  for (const char* local : {"127.0.0.1:50051", "127.1.2.3:0", "localhost:50051", "LOCALHOST:1", "[::1]:50051",
                            "unix:/run/motionedit.sock"})
    EXPECT_TRUE(server::IsLoopback(local)) << local;
  for (const char* remote : {"0.0.0.0:50051", "[::]:50051", ":50051", "10.0.0.7:50051", "motionedit:50051",
                             "[2001:db8::1]:50051"})
    EXPECT_FALSE(server::IsLoopback(remote)) << remote;
}

TEST(EdgeTest, CallersAreHostsWithoutTheirPorts) {
  EXPECT_EQ(server::PeerHost("ipv4:10.0.0.7:5000"), "ipv4:10.0.0.7");
  EXPECT_EQ(server::PeerHost("ipv4:10.0.0.7:6000"), "ipv4:10.0.0.7");  // another connection, the same caller
  EXPECT_EQ(server::PeerHost("ipv6:[::1]:5000"), "ipv6:[::1]");
  EXPECT_EQ(server::PeerHost("unix:/run/motionedit.sock"), "unix:/run/motionedit.sock");
  EXPECT_EQ(server::PeerHost("ipv4:10.0.0.7"), "ipv4:10.0.0.7");  // no port: as given
  EXPECT_EQ(server::PeerHost("ipv6:[::1]"), "ipv6:[::1]");
}

TEST(EdgeTest, EventsConvertToTheWire) {
  server::JobEvent q;
  q.kind = server::JobEvent::Kind::kQueued;
  q.position = 3;
  v1::EditEvent e = server::ToProto(q, FakeRequest("id-1"));
  EXPECT_EQ(e.queued().request_id(), "id-1");
  EXPECT_EQ(e.queued().position(), 3);
  server::JobEvent p;
  p.kind = server::JobEvent::Kind::kPreview;
  p.step = 4;
  p.preview = StillSource(5);
  e = server::ToProto(p, FakeRequest("id-1"));
  EXPECT_EQ(e.preview().step(), 4);
  EXPECT_EQ(e.preview().motion().features_size(), 5 * motion::kFeatureDims);
  EXPECT_FLOAT_EQ(e.preview().motion().fps(), engine::kModelFps);
  server::JobEvent r;
  r.kind = server::JobEvent::Kind::kResult;
  r.result.id = "id-1";
  r.result.steps = 7;
  r.result.source_distance.group = {1, 2, 9, 1, 1, 1};
  r.total_seconds = 2.5;
  e = server::ToProto(r, FakeRequest("id-1"));
  EXPECT_EQ(e.result().request_id(), "id-1");
  EXPECT_EQ(e.result().steps(), 7);
  EXPECT_FLOAT_EQ(e.result().total_seconds(), 2.5);
  EXPECT_FLOAT_EQ(e.result().source_distance().worst(), 9);
}

// A result goes back at the source's rate: in the source's frame count as
// sent when the edit kept the source's length (output_frames, set by
// FromProto when target_frames is 0), over its own time span when the model
// chose another length (engine/length_policy.h).
TEST(EdgeTest, AResultOfAnotherLengthGoesBackOverItsOwnSpan) {
  engine::EditRequest req = FakeRequest("id-2", 3, 40);
  req.output_fps = 60;
  req.output_frames = 80;  // a 60 fps source of 80 frames, 40 at the model's rate
  server::JobEvent r;
  r.kind = server::JobEvent::Kind::kResult;
  r.result.id = "id-2";
  r.result.motion = motion::Motion::Zeros(40, engine::kModelFps);
  EXPECT_EQ(server::ToProto(r, req).result().motion().num_frames(), 80) << "the source's frames as sent";
  r.result.motion = motion::Motion::Zeros(24, engine::kModelFps);  // a faster edit, 0.6 of the time
  const v1::EditEvent e = server::ToProto(r, req);
  EXPECT_EQ(e.result().motion().num_frames(), 47) << "24 frames at 30 fps span 23/30 s: 47 frames at 60 fps";
  EXPECT_FLOAT_EQ(e.result().motion().fps(), 60);
}

}  // namespace
}  // namespace motionedit::testing
