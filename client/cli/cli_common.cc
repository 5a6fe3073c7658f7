#include "client/cli/cli_common.h"

#include <cstdio>

namespace motionedit::cli {
namespace {

void PrintError(std::string message) {
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';
  std::fprintf(stderr, "motionedit: error: %s\n", message.c_str());
}

}  // namespace

int UsageError(const std::string& message) {
  PrintError(message);
  return kExitUsage;
}

int Failure(const std::string& message) {
  PrintError(message);
  return kExitFailure;
}

int Failure(const absl::Status& status) { return Failure(std::string(status.message())); }

}  // namespace motionedit::cli
