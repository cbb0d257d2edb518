#include "devices/stage/zaber_protocol.hpp"

#include <cctype>
#include <cstdio>
#include <sstream>
#include <vector>

namespace md::dev::zaber {

namespace {
bool allDigits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}
std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && s[i] == ' ') ++i;
    size_t j = i;
    while (j < s.size() && s[j] != ' ') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}
}  // namespace

int lrc(std::string_view body) {
  unsigned sum = 0;
  for (char c : body) sum += static_cast<unsigned char>(c);
  return static_cast<int>((256u - (sum & 0xFFu)) & 0xFFu);
}

std::optional<Reply> parseReply(std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.remove_suffix(1);
  if (line.size() < 4) return std::nullopt;
  for (char c : line)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) return std::nullopt;
  Reply r;
  r.type = line[0];
  if (r.type != '@' && r.type != '!' && r.type != '#') return std::nullopt;
  // Optional checksum ":XX" at the end.
  if (const auto colon = line.rfind(':'); colon != std::string_view::npos && colon + 3 == line.size()) {
    const std::string hex(line.substr(colon + 1));
    if (!std::isxdigit(static_cast<unsigned char>(hex[0])) || !std::isxdigit(static_cast<unsigned char>(hex[1])))
      return std::nullopt;
    if (std::stoi(hex, nullptr, 16) != lrc(line.substr(1, colon - 1))) return std::nullopt;
    line = line.substr(0, colon);
  }
  const auto t = split(line.substr(1));
  // Device 1..99, axis 0..9 (at most two digits each), message id 0..99: longer numbers are not replies.
  if (t.size() < 2 || !allDigits(t[0]) || t[0].size() > 2 || !allDigits(t[1]) || t[1].size() > 2) return std::nullopt;
  r.device = std::stoi(std::string(t[0]));
  r.axis = std::stoi(std::string(t[1]));
  size_t k = 2;
  if (r.type == '#') {
    if (k < t.size() && allDigits(t[k]) && t[k].size() <= 2 && t.size() > k + 1) r.id = std::stoi(std::string(t[k++]));
    r.ok = true;
    std::string rest;
    for (; k < t.size(); ++k) rest += (rest.empty() ? "" : " ") + std::string(t[k]);
    r.data = rest;
    return r;
  }
  if (r.type == '@') {
    if (k < t.size() && allDigits(t[k])) {
      if (t[k].size() > 2) return std::nullopt;
      r.id = std::stoi(std::string(t[k++]));
    }
    if (k >= t.size()) return std::nullopt;
    if (t[k] == "OK") r.ok = true;
    else if (t[k] == "RJ") r.ok = false;
    else return std::nullopt;
    ++k;
  } else {
    r.ok = true;
  }
  if (k >= t.size()) return std::nullopt;
  if (t[k] == "BUSY") r.busy = true;
  else if (t[k] == "IDLE") r.busy = false;
  else return std::nullopt;
  ++k;
  if (k >= t.size() || t[k].size() != 2) return std::nullopt;
  r.warning = std::string(t[k++]);
  std::string rest;
  for (; k < t.size(); ++k) rest += (rest.empty() ? "" : " ") + std::string(t[k]);
  r.data = rest;
  if (r.type == '@' && r.data.empty()) return std::nullopt;  // replies always carry data ("0" if none)
  return r;
}

std::string formatCommand(int device, int axis, int id, std::string_view command) {
  std::ostringstream o;
  o << '/' << device << ' ' << axis;
  if (id >= 0) o << ' ' << id;
  if (!command.empty()) o << ' ' << command;
  o << '\n';
  return o.str();
}

std::string formatReply(const Reply& r) {
  char dev[4];
  std::snprintf(dev, sizeof dev, "%02d", r.device % 100);
  std::ostringstream o;
  o << r.type << dev << ' ' << r.axis;
  if (r.id) o << ' ' << *r.id;
  if (r.type == '@') o << ' ' << (r.ok ? "OK" : "RJ");
  if (r.type != '#') o << ' ' << (r.busy ? "BUSY" : "IDLE") << ' ' << r.warning;
  if (!r.data.empty()) o << ' ' << r.data;
  o << "\r\n";
  return o.str();
}

bool isFault(const std::string& flag) { return !flag.empty() && flag[0] == 'F'; }

std::string warningText(const std::string& flag) {
  if (flag == "--") return "no warning";
  if (flag == "WR") return "no reference position (the stage has not been homed)";
  if (flag == "NI") return "motion interrupted";
  if (flag == "WL") return "unexpected limit switch";
  if (flag == "WH") return "device not homed";
  if (flag == "FS") return "stalled and stopped";
  if (flag == "FQ") return "encoder error";
  if (flag == "FZ") return "controller fault";
  if (flag == "NC") return "manual control";
  if (flag == "WM") return "displaced while stationary";
  return "warning " + flag;
}

}  // namespace md::dev::zaber
