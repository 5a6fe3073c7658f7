#include "server/token_auth.h"

#include "absl/strings/match.h"
#include "absl/strings/string_view.h"
#include "server/service.h"

namespace motionedit::server {

grpc::Status TokenAuthProcessor::Process(const InputMetadata& auth_metadata, grpc::AuthContext* context,
                                         OutputMetadata* consumed_auth_metadata, OutputMetadata* response_metadata) {
  // Probes carry no token: the health service stays open (it tells only
  // SERVING or NOT_SERVING). Everything else, reflection included, needs one.
  auto path = auth_metadata.find(":path");
  if (path != auth_metadata.end() &&
      absl::StartsWith(absl::string_view(path->second.data(), path->second.size()), "/grpc.health.v1.Health/"))
    return grpc::Status::OK;
  auto it = auth_metadata.find("authorization");
  const absl::string_view value =
      it == auth_metadata.end() ? absl::string_view() : absl::string_view(it->second.data(), it->second.size());
  return CheckBearer(tokens_, it == auth_metadata.end() ? nullptr : &value, nullptr);
}

}  // namespace motionedit::server
