#include "command.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace md::cli {

namespace {
constexpr const char* kNoValue = "\x01(no value)";

// Throws UsageError when --key was given last without its value.
void requireValue(const std::string& key, const std::string& value) {
  if (value == kNoValue) throw UsageError("option --" + key + " needs a value");
}

std::map<std::string, Command>& registry() {
  static std::map<std::string, Command> r;
  return r;
}
}  // namespace

void registerCommand(Command c) { registry()[c.name] = std::move(c); }
const std::map<std::string, Command>& commands() { return registry(); }

md::CancelToken& interruptToken() {
  static md::CancelToken t;
  return t;
}

Args::Args(const std::vector<std::string>& args, const std::vector<std::string>& flags) {
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) == 0 && a.size() > 2) {
      const auto eq = a.find('=');
      if (eq != std::string::npos) {
        opts_[a.substr(2, eq - 2)] = a.substr(eq + 1);
        continue;
      }
      const std::string key = a.substr(2);
      if (std::find(flags.begin(), flags.end(), key) != flags.end()) {
        opts_[key] = "1";
        continue;
      }
      // The last option without its value: marked, so that allowOnly can call an unknown one
      // unknown, and reading a known one says it needs a value.
      opts_[key] = i + 1 >= args.size() ? std::string(kNoValue) : args[++i];
    } else {
      positional_.push_back(a);
    }
  }
}

bool Args::has(const std::string& key) const { return opts_.count(key) > 0; }

std::string Args::get(const std::string& key, const std::string& fallback) const {
  auto it = opts_.find(key);
  if (it == opts_.end()) return fallback;
  requireValue(key, it->second);
  return it->second;
}

std::string Args::require(const std::string& key) const {
  auto it = opts_.find(key);
  if (it == opts_.end()) throw UsageError("missing required option --" + key);
  requireValue(key, it->second);
  return it->second;
}

double Args::number(const std::string& key, double fallback) const {
  auto it = opts_.find(key);
  if (it == opts_.end()) return fallback;
  requireValue(key, it->second);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end != '\0') throw UsageError("--" + key + " expects a number, got '" + it->second + "'");
  if (errno == ERANGE && std::abs(v) > 1.0) throw UsageError("--" + key + " is out of range: '" + it->second + "'");
  return v;
}

long long Args::integer(const std::string& key, long long fallback) const {
  auto it = opts_.find(key);
  if (it == opts_.end()) return fallback;
  requireValue(key, it->second);
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(it->second.c_str(), &end, 10);
  if (end == it->second.c_str() || *end != '\0') throw UsageError("--" + key + " expects an integer, got '" + it->second + "'");
  if (errno == ERANGE) throw UsageError("--" + key + " is out of range: '" + it->second + "'");
  return v;
}

std::string Args::oneOf(const std::string& key, const std::vector<std::string>& choices,
                        const std::string& fallback) const {
  const std::string v = get(key, fallback);
  if (std::find(choices.begin(), choices.end(), v) != choices.end()) return v;
  std::string list;
  for (size_t i = 0; i < choices.size(); ++i)
    list += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
  throw UsageError("--" + key + " expects " + list);
}

void Args::allowOnly(const std::vector<std::string>& known) const {
  for (const auto& [k, v] : opts_)
    if (std::find(known.begin(), known.end(), k) == known.end()) throw UsageError("unknown option --" + k);
  for (const auto& [k, v] : opts_) requireValue(k, v);
}

cv::Rect Args::rect(const std::string& key, const cv::Rect& fallback, int min_size) const {
  if (!has(key)) return fallback;
  const std::string s = get(key);
  int v[4];
  char c1 = 0, c2 = 0, c3 = 0;
  std::istringstream in(s);
  if (!(in >> v[0] >> c1 >> v[1] >> c2 >> v[2] >> c3 >> v[3]) || c1 != ',' || c2 != ',' || c3 != ',' || v[2] < min_size ||
      v[3] < min_size || v[0] < 0 || v[1] < 0 || !(in >> std::ws).eof())
    throw UsageError("--" + key + " expects X,Y,W,H (pixels; W and H at least " + std::to_string(min_size) + "), got '" + s + "'");
  return {v[0], v[1], v[2], v[3]};
}

}  // namespace md::cli
