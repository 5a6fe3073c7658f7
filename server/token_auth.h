// Bearer-token authentication in the transport (TLS only: gRPC runs an
// AuthMetadataProcessor on secure connections alone). It checks every call's
// "authorization: Bearer <token>" metadata before the call reaches a handler
// — before its request message is read — for every service but the health
// service (probes carry no token), reflection included. Tokens compare in
// constant time (service.h TokenAccepted). Without TLS the service checks
// tokens itself, once the message is in (docs/api.md).
//
// Ownership: shared with the server credentials. Thread-safety: Process may
// run on any gRPC thread; the token set is immutable.
#ifndef MOTIONEDIT_SERVER_TOKEN_AUTH_H_
#define MOTIONEDIT_SERVER_TOKEN_AUTH_H_

#include <set>
#include <string>

#include <grpcpp/security/auth_metadata_processor.h>

namespace motionedit::server {

class TokenAuthProcessor final : public grpc::AuthMetadataProcessor {
 public:
  explicit TokenAuthProcessor(std::set<std::string> tokens) : tokens_(std::move(tokens)) {}
  bool IsBlocking() const override { return false; }  // a few comparisons: inline
  grpc::Status Process(const InputMetadata& auth_metadata, grpc::AuthContext* context,
                       OutputMetadata* consumed_auth_metadata, OutputMetadata* response_metadata) override;

 private:
  const std::set<std::string> tokens_;
};

}  // namespace motionedit::server

#endif  // MOTIONEDIT_SERVER_TOKEN_AUTH_H_
