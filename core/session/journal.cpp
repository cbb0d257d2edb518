#include "core/session/journal.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <sstream>

#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md {

std::string utcNowIso() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Journal::Journal(std::filesystem::path file) : file_(std::move(file)) {}

void Journal::append(const std::string& event, Json fields) {
  if (!fields.is_object()) fields = Json::object();
  fields["t"] = utcNowIso();
  fields["event"] = event;
  appendLineDurable(file_, fields.dump());
}

std::vector<Json> Journal::entries(bool* tornTail) const {
  if (tornTail) *tornTail = false;
  std::vector<Json> out;
  if (!std::filesystem::exists(file_)) return out;
  const std::string text = readFile(file_);
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  const bool endsWithNewline = !text.empty() && text.back() == '\n';
  size_t consumed = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    consumed += line.size() + 1;
    if (line.empty()) continue;
    const bool last = consumed >= text.size();
    try {
      out.push_back(Json::parse(line));
    } catch (const Json::parse_error&) {
      if (last && !endsWithNewline) {
        // The process died while appending: the entry never completed, so it never happened.
        if (tornTail) *tornTail = true;
        log::warning("session", file_.string() + ":" + std::to_string(lineNo) +
                                    ": ignoring an incomplete last journal entry (interrupted write)");
        break;
      }
      throw InputError(file_.string() + ":" + std::to_string(lineNo), {}, "journal line is not valid JSON");
    }
  }
  return out;
}

std::string Journal::frameKey(const std::string& condition, double exposure_us) {
  std::ostringstream s;
  s << condition << "@" << std::llround(exposure_us * 1000.0);
  return s.str();
}

namespace {
// A field of journal entry `index` that must have the type `ok` tests; InputError naming the file,
// the entry and the field otherwise.
template <class Ok>
const Json& field(const std::filesystem::path& file, size_t index, const Json& e, const char* key, Ok ok, const char* what) {
  const Json& v = e[key];
  if (!ok(v))
    throw InputError(file.string() + " (entry " + std::to_string(index + 1) + ")", key,
                     std::string("expected ") + what + ", found " + v.type_name());
  return v;
}
bool isString(const Json& v) { return v.is_string(); }
bool isNumber(const Json& v) { return v.is_number(); }
bool isEvent(const Json& e, const char* name) {
  return e.is_object() && e.contains("event") && e["event"].is_string() && e["event"].get<std::string>() == name;
}
}  // namespace

std::set<std::string> Journal::framesDone() const {
  std::set<std::string> done;
  const auto all = entries();
  for (size_t i = 0; i < all.size(); ++i) {
    const Json& e = all[i];
    if (isEvent(e, "frame") && e.contains("condition") && e.contains("exposure_us"))
      done.insert(frameKey(field(file_, i, e, "condition", isString, "a string").get<std::string>(),
                           field(file_, i, e, "exposure_us", isNumber, "a number").get<double>()));
  }
  return done;
}

std::set<std::string> Journal::hdrDone() const {
  std::set<std::string> done;
  const auto all = entries();
  for (size_t i = 0; i < all.size(); ++i)
    if (isEvent(all[i], "hdr") && all[i].contains("condition"))
      done.insert(field(file_, i, all[i], "condition", isString, "a string").get<std::string>());
  return done;
}

}  // namespace md
