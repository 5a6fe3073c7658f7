// libFuzzer target: the wire codec (proto/codec/motion_codec.h). The input is
// parsed as a v1::Motion, a v1::EditRequest (its source) and a v1::EditResult
// (its motion, as the client decodes results); each motion that parses goes
// through MotionFromProto and, when it carries num_frames x 207 features,
// through DecodeFeatures. Decoded motions convert back to the same message.
#include "fuzz/fuzz_util.h"
#include "google/protobuf/stubs/logging.h"
#include "model/motion/features.h"
#include "proto/codec/motion_codec.h"

namespace {

namespace v1 = motionedit::v1;
namespace motion = motionedit::motion;
using motionedit::fuzz::SameValue;

template <typename Repeated, typename Vector>
bool SameValues(const Repeated& a, const Vector& b) {
  if (static_cast<size_t>(a.size()) != b.size()) return false;
  for (int i = 0; i < a.size(); ++i)
    if (!SameValue(a.Get(i), b[static_cast<size_t>(i)])) return false;
  return true;
}

void CheckMotion(const v1::Motion& message) {
  const absl::StatusOr<motion::Motion> m = motionedit::codec::MotionFromProto(message);
  if (m.ok()) {
    FUZZ_CHECK(m->num_frames == message.num_frames() && m->num_frames > 0);
    FUZZ_CHECK(SameValues(message.poses(), m->poses) && SameValues(message.trans(), m->trans));
    const v1::Motion back = motionedit::codec::MotionToProto(*m);
    FUZZ_CHECK(back.num_frames() == message.num_frames() && SameValue(back.fps(), message.fps()));
    FUZZ_CHECK(SameValues(back.poses(), m->poses) && SameValues(back.trans(), m->trans));
  }
  if (message.num_frames() > 0 && message.features_size() > 0 &&
      static_cast<size_t>(message.features_size()) ==
          static_cast<size_t>(message.num_frames()) * motion::kFeatureDims) {
    motion::Features f;
    f.fps = message.fps();
    f.num_frames = message.num_frames();
    f.data.assign(message.features().begin(), message.features().end());
    const absl::StatusOr<motion::Motion> decoded = motion::DecodeFeatures(f);
    if (decoded.ok()) FUZZ_CHECK(decoded->num_frames == f.num_frames);
    const v1::Motion back = motionedit::codec::FeaturesToProto(f, f.fps);
    FUZZ_CHECK(back.num_frames() == message.num_frames() && SameValues(back.features(), f.data));
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Proto3 strings with invalid UTF-8 fail to parse, each with an error log line.
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > static_cast<size_t>(INT32_MAX)) return 0;
  const int n = static_cast<int>(size);
  v1::Motion m;
  if (m.ParseFromArray(data, n)) CheckMotion(m);
  v1::EditRequest request;
  if (request.ParseFromArray(data, n) && request.has_source()) CheckMotion(request.source());
  v1::EditResult result;
  if (result.ParseFromArray(data, n) && result.has_motion()) CheckMotion(result.motion());
  return 0;
}
