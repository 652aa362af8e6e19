#include "tools/flags.h"

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace headtrack::tools {

FlagParser& FlagParser::Value(const std::string& name, bool repeatable) {
  value_flags_.insert(name);
  if (repeatable) repeatable_.insert(name);
  return *this;
}

FlagParser& FlagParser::Bool(const std::string& name) {
  bool_flags_.insert(name);
  return *this;
}

absl::Status FlagParser::Parse(const std::vector<std::string>& args) {
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.size() < 3 || a[0] != '-' || a[1] != '-') {
      positionals_.push_back(a);
      continue;
    }
    std::string name = a.substr(2), value;
    bool has_value = false;
    if (auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    if (bool_flags_.count(name)) {
      if (has_value && value != "true" && value != "false") {
        return absl::InvalidArgumentError(absl::StrCat("--", name, " takes true or false, got '", value, "'"));
      }
      values_[name] = {has_value ? value : "true"};
      continue;
    }
    if (!value_flags_.count(name)) {
      return absl::InvalidArgumentError(absl::StrCat("unknown flag --", name));
    }
    if (!has_value) {
      if (i + 1 >= args.size()) return absl::InvalidArgumentError(absl::StrCat("--", name, " needs a value"));
      value = args[++i];
    }
    if (values_.count(name) && !repeatable_.count(name)) {
      return absl::InvalidArgumentError(absl::StrCat("--", name, " given twice"));
    }
    values_[name].push_back(value);
  }
  return absl::OkStatus();
}

std::string FlagParser::Get(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second.back();
}

std::vector<std::string> FlagParser::GetAll(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

bool FlagParser::GetBool(const std::string& name) const { return Get(name, "false") == "true"; }

absl::StatusOr<int> FlagParser::GetInt(const std::string& name, int fallback) const {
  if (!Has(name)) return fallback;
  int v;
  if (!absl::SimpleAtoi(Get(name), &v)) {
    return absl::InvalidArgumentError(absl::StrCat("--", name, " wants an integer, got '", Get(name), "'"));
  }
  return v;
}

absl::StatusOr<double> FlagParser::GetDouble(const std::string& name, double fallback) const {
  if (!Has(name)) return fallback;
  double v;
  if (!absl::SimpleAtod(Get(name), &v)) {
    return absl::InvalidArgumentError(absl::StrCat("--", name, " wants a number, got '", Get(name), "'"));
  }
  return v;
}

absl::StatusOr<std::pair<int, int>> FlagParser::GetSize(const std::string& name,
                                                        std::pair<int, int> fallback) const {
  if (!Has(name)) return fallback;
  std::vector<std::string> parts = absl::StrSplit(Get(name), 'x');
  int w, h;
  if (parts.size() != 2 || !absl::SimpleAtoi(parts[0], &w) || !absl::SimpleAtoi(parts[1], &h) || w <= 0 ||
      h <= 0 || w > 8192 || h > 8192) {
    return absl::InvalidArgumentError(
        absl::StrCat("--", name, " wants WxH with sides in 1..8192, e.g. 64x64; got '", Get(name), "'"));
  }
  return std::make_pair(w, h);
}

}  // namespace headtrack::tools
