#include "client/cli/cli_common.h"

#include <cmath>
#include <cstdio>

#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"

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

void FlagParser::AddDouble(const std::string& name, double* value, bool* set) {
  flags_.push_back({name, Kind::kDouble, value, set});
}
void FlagParser::AddInt(const std::string& name, int64_t* value, bool* set) {
  flags_.push_back({name, Kind::kInt, value, set});
}
void FlagParser::AddUint(const std::string& name, uint64_t* value, bool* set) {
  flags_.push_back({name, Kind::kUint, value, set});
}
void FlagParser::AddString(const std::string& name, std::string* value, bool* set) {
  flags_.push_back({name, Kind::kString, value, set});
}
void FlagParser::AddBool(const std::string& name, bool* value) {
  flags_.push_back({name, Kind::kBool, value, nullptr});
}

absl::Status FlagParser::Parse(const std::vector<std::string>& args,
                               std::vector<std::string>* positional, bool* help_requested) const {
  *help_requested = false;
  bool flags_done = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (flags_done || arg.size() < 2 || arg[0] != '-') {
      positional->push_back(arg);
      continue;
    }
    if (arg == "--") {
      flags_done = true;
      continue;
    }
    if (arg == "-h" || arg == "--help") {
      *help_requested = true;
      continue;
    }
    if (arg.rfind("--", 0) != 0)
      return absl::InvalidArgumentError(absl::StrFormat(
          "unknown option '%s' for '%s' (see 'motionedit help %s')", arg, command_, command_));
    const size_t eq = arg.find('=');
    const std::string name = arg.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
    const Flag* flag = nullptr;
    for (const Flag& f : flags_)
      if (f.name == name) flag = &f;
    if (flag == nullptr)
      return absl::InvalidArgumentError(absl::StrFormat(
          "unknown flag '--%s' for '%s' (see 'motionedit help %s')", name, command_, command_));
    if (flag->kind == Kind::kBool) {
      if (eq != std::string::npos)
        return absl::InvalidArgumentError(absl::StrFormat("flag '--%s' takes no value", name));
      *static_cast<bool*>(flag->value) = true;
      continue;
    }
    std::string value;
    if (eq != std::string::npos) {
      value = arg.substr(eq + 1);
    } else if (i + 1 < args.size()) {
      value = args[++i];
    } else {
      return absl::InvalidArgumentError(absl::StrFormat("flag '--%s' needs a value", name));
    }
    if (flag->kind == Kind::kDouble) {
      double v = 0;
      if (!absl::SimpleAtod(value, &v) || !std::isfinite(v))
        return absl::InvalidArgumentError(
            absl::StrFormat("flag '--%s' expects a number, got '%s'", name, value));
      *static_cast<double*>(flag->value) = v;
    } else if (flag->kind == Kind::kInt) {
      if (!absl::SimpleAtoi(value, static_cast<int64_t*>(flag->value)))
        return absl::InvalidArgumentError(
            absl::StrFormat("flag '--%s' expects a whole number, got '%s'", name, value));
    } else if (flag->kind == Kind::kUint) {
      if (!absl::SimpleAtoi(value, static_cast<uint64_t*>(flag->value)))
        return absl::InvalidArgumentError(
            absl::StrFormat("flag '--%s' expects a whole number >= 0, got '%s'", name, value));
    } else {
      *static_cast<std::string*>(flag->value) = value;
    }
    if (flag->set != nullptr) *flag->set = true;
  }
  return absl::OkStatus();
}

}  // namespace motionedit::cli
