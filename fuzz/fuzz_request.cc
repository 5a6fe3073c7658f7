// libFuzzer target: the server's edge for an edit request — FromProto
// (server/convert.h: the wire's shape, resampling, encoding to features) and
// the one validator engine::ValidateRequest (model/engine/limits.h), in the
// order the service calls them. The input is parsed as a v1::EditRequest.
// Both must answer OK or INVALID_ARGUMENT (never crash, hang or throw); a
// request FromProto accepts carries an id and finite features of
// num_frames x 207; one ValidateRequest also accepts has a known sampler and
// stays within the limits.
#include <cmath>

#include "fuzz/fuzz_util.h"
#include "google/protobuf/stubs/logging.h"
#include "model/diffusion/sampler_names.h"
#include "model/engine/limits.h"
#include "model/motion/features.h"
#include "server/convert.h"

namespace {

namespace v1 = motionedit::v1;
namespace engine = motionedit::engine;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool quiet = [] {
    google::protobuf::SetLogHandler(nullptr);
    return true;
  }();
  (void)quiet;
  v1::EditRequest message;
  if (!message.ParseFromArray(data, static_cast<int>(size))) return 0;
  const engine::Limits limits{/*max_frames=*/300, /*max_steps=*/1000, /*max_instruction_bytes=*/512};
  const absl::StatusOr<engine::EditRequest> r = motionedit::server::FromProto(message, limits, "ddpm");
  if (!r.ok()) {
    FUZZ_CHECK(r.status().code() == absl::StatusCode::kInvalidArgument);
    return 0;
  }
  FUZZ_CHECK(!r->id.empty());
  FUZZ_CHECK(r->source.num_frames > 0);
  FUZZ_CHECK(r->source.data.size() == static_cast<size_t>(r->source.num_frames) * motionedit::motion::kFeatureDims);
  for (float v : r->source.data) FUZZ_CHECK(std::isfinite(v));
  const absl::Status valid = engine::ValidateRequest(*r, limits);
  if (!valid.ok()) {
    FUZZ_CHECK(valid.code() == absl::StatusCode::kInvalidArgument);
    return 0;
  }
  FUZZ_CHECK(motionedit::diffusion::CanonicalSamplerName(r->sampler).ok());
  FUZZ_CHECK(r->source.num_frames <= limits.max_frames);
  FUZZ_CHECK(r->target_frames >= 0 && r->target_frames <= limits.max_frames);
  FUZZ_CHECK(r->steps >= 0 && r->steps <= limits.max_steps);
  FUZZ_CHECK(r->instruction.size() <= static_cast<size_t>(limits.max_instruction_bytes) && !r->instruction.empty());
  FUZZ_CHECK(r->strength > 0 && r->strength <= 1);
  return 0;
}
