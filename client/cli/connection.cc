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

void AddConnectionFlags(FlagParser* p, ConnectionFlags* f) {
  if (const char* env = std::getenv("MOTIONEDIT_SERVER"); env && *env) f->server = env;
  if (const char* env = std::getenv("MOTIONEDIT_TOKEN"); env && *env) f->token = env;
  p->AddString("server", &f->server);
  p->AddBool("tls", &f->tls);
  p->AddString("ca", &f->ca);
  p->AddString("cert", &f->cert);
  p->AddString("key", &f->key);
  p->AddString("token", &f->token);
  p->AddString("token-file", &f->token_file);
  p->AddDouble("timeout", &f->timeout_s);
  p->AddString("lb", &f->lb);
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
