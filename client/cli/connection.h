// The connection flags shared by the remote subcommands (edit, info, health,
// bench): --server, --tls, --ca, --cert, --key, --token, --token-file,
// --timeout; and the Client they make. CLI thread only; not thread-safe.
#ifndef MOTIONEDIT_CLIENT_CLI_CONNECTION_H_
#define MOTIONEDIT_CLIENT_CLI_CONNECTION_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "client/cli/cli_flags.h"
#include "client/client.h"

namespace motionedit::cli {

struct ConnectionFlags {
  std::string server = "127.0.0.1:50051";
  bool tls = false;
  std::string ca, cert, key, token, token_file, lb;
  double timeout_s = 0;
};

inline constexpr char kConnectionUsage[] =
    "Connection:\n"
    "  --server HOST:PORT  the motionedit server (default 127.0.0.1:50051; $MOTIONEDIT_SERVER)\n"
    "  --tls               use TLS (--ca FILE: the CA bundle, default the system roots)\n"
    "  --cert FILE --key FILE  a client certificate for servers that verify clients\n"
    "  --token T | --token-file FILE  bearer token ($MOTIONEDIT_TOKEN)\n"
    "  --timeout SECONDS   deadline of the call (default none)\n"
    "  --lb round_robin    spread calls over every replica the target resolves to\n"
    "                      (e.g. --server dns:///motionedit-headless:50051)\n";

// The connection flags' names, for ParseFlags.
inline constexpr absl::string_view kConnectionFlagNames[] = {"server", "tls",   "ca",      "cert", "key",
                                                           "token",  "token_file", "timeout", "lb"};
// The connection flags' values: --server, else $MOTIONEDIT_SERVER, else the
// default; --token, else $MOTIONEDIT_TOKEN.
ConnectionFlags ReadConnectionFlags(const ParsedArgs& parsed);
// Reads the files the flags name and makes the client; errors name the file.
absl::StatusOr<std::unique_ptr<client::Client>> Connect(const ConnectionFlags& flags);

}  // namespace motionedit::cli

#endif  // MOTIONEDIT_CLIENT_CLI_CONNECTION_H_
