#include "core/util/json_util.hpp"

#include <cmath>

#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"

namespace md {

namespace {
// The deepest nesting of arrays and objects readJsonFile accepts.
constexpr int kMaxJsonDepth = 256;

const char* typeName(const Json& j) { return j.type_name(); }

// Converts a byte offset in `text` to "line L, column C".
std::string lineCol(const std::string& text, size_t offset) {
  size_t line = 1, col = 1;
  for (size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

// Refuses a document nested deeper than kMaxJsonDepth before it is parsed: nlohmann's serializer
// and our readers recurse, so a very deep document would overflow the stack later (a dump while
// saving). Names the top-level key the deep value sits under, and where the limit is passed.
void checkNestingDepth(const std::string& text, const std::filesystem::path& path) {
  int depth = 0;
  bool inString = false, escaped = false;
  size_t stringStart = 0;
  std::string lastString, topKey;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (inString) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') {
        inString = false;
        if (depth == 1) lastString = text.substr(stringStart, i - stringStart);
      }
      continue;
    }
    if (c == '"') {
      inString = true;
      stringStart = i + 1;
    } else if (c == ':' && depth == 1) {
      topKey = lastString;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        throw InputError(path.string() + " (" + lineCol(text, i) + ")", topKey.empty() ? "/" : "/" + topKey,
                         "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    } else if (c == ']' || c == '}') {
      if (depth > 0) --depth;
    }
  }
}
}  // namespace

Json readJsonFile(const std::filesystem::path& path) {
  const std::string text = readFile(path);
  checkNestingDepth(text, path);
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    const std::string where = path.string() + " (" + lineCol(text, e.byte > 0 ? e.byte - 1 : 0) + ")";
    std::string what = e.what();
    // nlohmann's message starts with "[json.exception.parse_error.101] parse error at line ...: ";
    // keep only the reason.
    const auto pos = what.find(": syntax error");
    throw InputError(where, {}, "invalid JSON" + (pos != std::string::npos ? what.substr(pos) : ": " + what));
  } catch (const Json::exception& e) {
    // A number beyond a double's range ("1e5000") is refused by the parser as out_of_range.406.
    std::string what = e.what();
    const auto tag = what.find("] ");
    throw InputError(path.string(), {}, "invalid JSON: " + (tag != std::string::npos ? what.substr(tag + 2) : what));
  }
}

void writeJsonFile(const std::filesystem::path& path, const Json& doc) {
  writeFileAtomic(path, doc.dump(2) + "\n");
}

void JsonRef::fail(const std::string& reason) const {
  throw InputError(file_, ptr_.empty() ? "/" : ptr_, reason);
}

bool JsonRef::has(const std::string& key) const { return j_->is_object() && j_->contains(key); }

JsonRef JsonRef::operator[](const std::string& key) const {
  if (!j_->is_object()) fail(std::string("expected an object, found ") + typeName(*j_));
  auto it = j_->find(key);
  if (it == j_->end()) JsonRef(*j_, file_, ptr_ + "/" + key).fail("missing key");
  return JsonRef(*it, file_, ptr_ + "/" + key);
}

JsonRef JsonRef::operator[](size_t index) const {
  if (!j_->is_array()) fail(std::string("expected an array, found ") + typeName(*j_));
  if (index >= j_->size())
    fail("index " + std::to_string(index) + " out of range (size " + std::to_string(j_->size()) + ")");
  return JsonRef((*j_)[index], file_, ptr_ + "/" + std::to_string(index));
}

size_t JsonRef::size() const {
  if (!j_->is_array() && !j_->is_object())
    fail(std::string("expected an array or object, found ") + typeName(*j_));
  return j_->size();
}

std::string JsonRef::str() const {
  if (!j_->is_string()) fail(std::string("expected a string, found ") + typeName(*j_));
  return j_->get<std::string>();
}

double JsonRef::num() const {
  if (!j_->is_number()) fail(std::string("expected a number, found ") + typeName(*j_));
  const double v = j_->get<double>();
  if (!std::isfinite(v)) fail("number is not finite");
  return v;
}

long long JsonRef::integer() const {
  if (!j_->is_number_integer()) fail(std::string("expected an integer, found ") + typeName(*j_));
  return j_->get<long long>();
}

bool JsonRef::boolean() const {
  if (!j_->is_boolean()) fail(std::string("expected true or false, found ") + typeName(*j_));
  return j_->get<bool>();
}

std::array<double, 3> JsonRef::vec3() const {
  requireArray();
  if (j_->size() != 3) fail("expected 3 numbers, found " + std::to_string(j_->size()));
  return {(*this)[0].num(), (*this)[1].num(), (*this)[2].num()};
}

std::vector<double> JsonRef::numbers() const {
  requireArray();
  std::vector<double> out;
  out.reserve(j_->size());
  for (size_t i = 0; i < j_->size(); ++i) out.push_back((*this)[i].num());
  return out;
}

void JsonRef::requireArray() const {
  if (!j_->is_array()) fail(std::string("expected an array, found ") + typeName(*j_));
}

void JsonRef::requireObject() const {
  if (!j_->is_object()) fail(std::string("expected an object, found ") + typeName(*j_));
}

double JsonRef::numOr(const std::string& key, double fallback) const {
  return has(key) ? (*this)[key].num() : fallback;
}

std::string JsonRef::strOr(const std::string& key, const std::string& fallback) const {
  return has(key) ? (*this)[key].str() : fallback;
}

}  // namespace md
