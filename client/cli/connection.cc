#include "client/cli/connection.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"

namespace motionedit::cli {
namespace {

absl::StatusOr<std::string> ReadText(const std::string& path, const char* what) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return absl::NotFoundError(absl::StrFormat("cannot read %s %s", what, path));
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

ConnectionFlags ReadConnectionFlags(const ParsedArgs& parsed) {
  ConnectionFlags f;
  f.server = absl::GetFlag(FLAGS_server);
  if (const char* env = std::getenv("MOTIONEDIT_SERVER"); env && *env && !parsed.Given("server")) f.server = env;
  f.token = absl::GetFlag(FLAGS_token);
  if (const char* env = std::getenv("MOTIONEDIT_TOKEN"); env && *env && !parsed.Given("token")) f.token = env;
  f.tls = absl::GetFlag(FLAGS_tls);
  f.ca = absl::GetFlag(FLAGS_ca);
  f.cert = absl::GetFlag(FLAGS_cert);
  f.key = absl::GetFlag(FLAGS_key);
  f.token_file = absl::GetFlag(FLAGS_token_file);
  f.timeout_s = absl::GetFlag(FLAGS_timeout);
  f.lb = absl::GetFlag(FLAGS_lb);
  return f;
}

absl::StatusOr<std::unique_ptr<client::Client>> Connect(const ConnectionFlags& f) {
  client::ClientOptions o;
  o.target = f.server;
  o.tls = f.tls || !f.ca.empty() || !f.cert.empty();
  if (!f.ca.empty()) {
    auto ca = ReadText(f.ca, "the CA bundle");
    if (!ca.ok()) return ca.status();
    o.root_certs_pem = *ca;
  }
  if (!f.cert.empty() || !f.key.empty()) {
    if (f.cert.empty() || f.key.empty()) return absl::InvalidArgumentError("--cert and --key go together");
    auto cert = ReadText(f.cert, "the client certificate");
    auto key = ReadText(f.key, "the client key");
    if (!cert.ok()) return cert.status();
    if (!key.ok()) return key.status();
    o.client_cert_pem = *cert;
    o.client_key_pem = *key;
  }
  o.token = f.token;
  o.load_balancing = f.lb;
  if (!f.token_file.empty()) {
    auto t = ReadText(f.token_file, "the token file");
    if (!t.ok()) return t.status();
    o.token = std::string(absl::StripAsciiWhitespace(*t));
  }
  if (f.timeout_s < 0) return absl::InvalidArgumentError("--timeout must be >= 0");
  return client::Client::Create(o);
}

}  // namespace motionedit::cli
