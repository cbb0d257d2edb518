#include "devices/stage/zaber_emulator.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>
#include <vector>

#include "core/util/error.hpp"
#include "devices/stage/zaber_protocol.hpp"

namespace md::dev {

namespace {
double nowS() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}
}  // namespace

ZaberEmulator::ZaberEmulator(ZaberEmulatorOptions options) : o_(std::move(options)) {
  devices_ = o_.chain;
  if (devices_.empty())
    devices_.push_back({o_.device, o_.microstep_um, o_.travel_um, o_.speed_um_s, o_.settle_ms, o_.start_homed});
  for (size_t i = 0; i < devices_.size(); ++i) {
    const ZaberDeviceOptions& d = devices_[i];
    if (!(d.microstep_um > 0) || !(d.travel_um > 0) || !(d.speed_um_s > 0))
      throw md::InputError("ZaberEmulator", "chain/" + std::to_string(i), "microstep, travel and speed must be positive");
    if (d.number < 1 || d.number > 99) throw md::InputError("ZaberEmulator", "chain/" + std::to_string(i), "device numbers are 1..99");
    for (size_t j = 0; j < i; ++j)
      if (devices_[j].number == d.number)
        throw md::InputError("ZaberEmulator", "chain/" + std::to_string(i), "device " + std::to_string(d.number) + " is in the chain twice");
    Unit u;
    u.o = d;
    u.limit_max = std::llround(d.travel_um / d.microstep_um);
    u.homed = d.start_homed;
    u.warning = u.homed ? "--" : "WR";
    units_.push_back(u);
  }
  if (o_.link_dir.empty()) {
    char tmpl[] = "/tmp/md-zaber-XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    if (!d) throw md::IoError("/tmp", "ZaberEmulator", "cannot create a folder for the port link");
    dir_ = d;
  } else {
    dir_ = o_.link_dir;
  }
  link_path_ = dir_ + "/ttyZaber";
  openPty();
  thread_ = std::thread([this] { loop(); });
}

ZaberEmulator::~ZaberEmulator() {
  quit_ = true;
  if (thread_.joinable()) thread_.join();
  closePty();
  std::error_code ec;
  std::filesystem::remove(link_path_, ec);
  if (o_.link_dir.empty()) std::filesystem::remove(dir_, ec);
}

void ZaberEmulator::openPty() {
  std::lock_guard lock(m_);
  int master = -1, slave = -1;
  if (::openpty(&master, &slave, nullptr, nullptr, nullptr) != 0)
    throw md::IoError("openpty", "ZaberEmulator", "cannot open a pseudo-terminal");
  termios t{};
  ::tcgetattr(slave, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(slave, TCSANOW, &t);
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  char name[256] = {0};
  ::ttyname_r(slave, name, sizeof name);
  std::error_code ec;
  std::filesystem::remove(link_path_, ec);
  std::filesystem::create_symlink(name, link_path_, ec);
  if (ec) {
    ::close(master);
    ::close(slave);
    throw md::IoError(link_path_, "ZaberEmulator", "cannot link the pty: " + ec.message());
  }
  master_ = master;
  // Keep the slave open too: a pty whose slave is not open reads EIO at the master before the
  // driver connects. Closing it on unplug makes the driver's port fail.
  slave_ = slave;
  inbuf_.clear();
}

void ZaberEmulator::closePty() {
  std::lock_guard lock(m_);
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
  master_ = slave_ = -1;
}

void ZaberEmulator::unplug() {
  closePty();
  std::error_code ec;
  std::filesystem::remove(link_path_, ec);
}

void ZaberEmulator::replug() {
  if (master_ < 0) openPty();
}

long long ZaberEmulator::posNow(const Unit& u) {
  const double t = nowS();
  if (t >= u.move_end_s || u.move_end_s <= u.move_start_s) return u.target;
  const double f = std::clamp((t - u.move_start_s) / (u.move_end_s - u.move_start_s), 0.0, 1.0);
  return u.start_pos + std::llround(f * static_cast<double>(u.target - u.start_pos));
}

size_t ZaberEmulator::unitIndex(int device) const {
  if (device == 0) return 0;
  for (size_t i = 0; i < devices_.size(); ++i)
    if (devices_[i].number == device) return i;
  throw md::InputError("ZaberEmulator", "device", "no device " + std::to_string(device) + " in the chain");
}

void ZaberEmulator::setSilent(int device, bool silent) {
  const size_t i = unitIndex(device);
  std::lock_guard lock(m_);
  if (device == 0) silent_ = silent;
  else units_[i].silent = silent;
}

long long ZaberEmulator::positionMicrosteps(int device) const {
  const size_t i = unitIndex(device);
  std::lock_guard lock(m_);
  return posNow(units_[i]);
}
double ZaberEmulator::position_um(int device) const {
  return static_cast<double>(positionMicrosteps(device)) * devices_[unitIndex(device)].microstep_um;
}
bool ZaberEmulator::homed(int device) const {
  const size_t i = unitIndex(device);
  std::lock_guard lock(m_);
  return units_[i].homed;
}
int ZaberEmulator::commandsTo(int device) const {
  const size_t i = unitIndex(device);
  std::lock_guard lock(m_);
  return units_[i].commands;
}

void ZaberEmulator::loop() {
  char buf[512];
  while (!quit_) {
    int fd;
    {
      std::lock_guard lock(m_);
      fd = master_;
    }
    if (fd < 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, 10);
    if (r <= 0 || !(p.revents & POLLIN)) continue;
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) continue;
    std::vector<std::string> lines;
    {
      std::lock_guard lock(m_);
      inbuf_.append(buf, static_cast<size_t>(n));
      size_t pos;
      while ((pos = inbuf_.find('\n')) != std::string::npos) {
        lines.push_back(inbuf_.substr(0, pos));
        inbuf_.erase(0, pos + 1);
      }
    }
    for (auto& l : lines) {
      if (!l.empty() && l.back() == '\r') l.pop_back();
      handleLine(l);
    }
  }
}

void ZaberEmulator::send(const std::string& text) {
  if (o_.reply_delay_ms > 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(o_.reply_delay_ms));
  std::lock_guard lock(m_);
  if (master_ < 0) return;
  size_t off = 0;
  while (off < text.size()) {
    const ssize_t w = ::write(master_, text.data() + off, text.size() - off);
    if (w <= 0) break;
    off += static_cast<size_t>(w);
  }
}

void ZaberEmulator::handleLine(const std::string& line) {
  if (line.empty() || line[0] != '/') return;  // the real device ignores lines without '/'
  commands_++;
  if (silent_) return;
  // "/<device> <axis> [<id>] <command...>"; a missing device number is a broadcast.
  std::istringstream in(line.substr(1));
  std::vector<std::string> tok;
  for (std::string t; in >> t;) tok.push_back(t);
  int device = 0, axis = 0;
  size_t k = 0;
  auto isNum = [](const std::string& s) { return !s.empty() && s.size() < 9 && s.find_first_not_of("0123456789") == std::string::npos; };
  if (k < tok.size() && isNum(tok[k])) device = std::stoi(tok[k++]);
  if (k < tok.size() && isNum(tok[k])) axis = std::stoi(tok[k++]);
  std::optional<int> id;
  if (k < tok.size() && isNum(tok[k])) id = std::stoi(tok[k++]);
  std::string cmd;
  for (; k < tok.size(); ++k) cmd += (cmd.empty() ? "" : " ") + tok[k];

  // Every addressed device acts; the replies travel back along the chain in its order.
  std::vector<std::string> replies;
  {
    std::lock_guard lock(m_);
    for (Unit& u : units_) {
      if (device != 0 && device != u.o.number) continue;
      u.commands++;
      if (u.silent) continue;
      replies.push_back(answer(u, axis, id, cmd));
    }
  }
  for (std::string& text : replies) {
    if (garbage_ > 0) {
      garbage_--;
      static std::mt19937 rng(7);
      std::string junk;
      for (size_t i = 0; i < text.size(); ++i) junk.push_back(static_cast<char>(0x80 + rng() % 0x70));
      junk += "\r\n";
      text = junk;
    }
    send(text);
  }
}

std::string ZaberEmulator::answer(Unit& u, int axis, const std::optional<int>& id, const std::string& cmd) {
  zaber::Reply r;
  r.device = u.o.number;
  r.axis = axis;
  r.id = id;
  r.ok = true;
  r.data = "0";
  const long long pos = posNow(u);
  const bool moving = nowS() < u.move_end_s;
  auto startMove = [&](long long target) {
    u.start_pos = pos;
    u.target = target;
    u.move_start_s = nowS();
    const double dist_um = std::abs(static_cast<double>(target - pos)) * u.o.microstep_um;
    u.move_end_s = u.move_start_s + dist_um / u.o.speed_um_s + u.o.settle_ms / 1000.0;
    if (moving) u.warning = "NI";
  };
  auto reject = [&](const char* why) {
    r.ok = false;
    r.data = why;
  };
  auto parseSteps = [&](const std::string& s, long long* out) {
    try {
      size_t used = 0;
      const long long v = std::stoll(s, &used);
      if (used != s.size()) return false;
      *out = v;
      return true;
    } catch (...) {
      return false;
    }
  };
  if (axis > 1) {
    reject("BADAXIS");
  } else if (cmd.empty()) {
    // status only
  } else if (cmd == "get pos") {
    r.data = std::to_string(pos);
  } else if (cmd == "get limit.max") {
    r.data = std::to_string(u.limit_max);
  } else if (cmd == "get limit.min") {
    r.data = "0";
  } else if (cmd == "get maxspeed") {
    r.data = std::to_string(std::llround(u.o.speed_um_s / u.o.microstep_um * 1.6384));  // Zaber data units
  } else if (cmd == "get deviceid") {
    r.data = "50081";  // an X-LSM-class id; only informative
  } else if (cmd == "get system.serial") {
    r.data = std::to_string(1234560 + u.o.number);
  } else if (cmd == "home") {
    startMove(0);
    u.homed = true;
    u.warning = "--";
  } else if (cmd == "stop" || cmd == "estop") {
    if (moving) {
      u.target = pos;
      u.move_end_s = nowS();
      u.warning = "NI";
    }
  } else if (cmd == "warnings clear") {
    r.data = u.warning == "--" ? "00" : "01 " + u.warning;
    if (u.warning != "WR") u.warning = "--";
  } else if (cmd == "warnings") {
    r.data = u.warning == "--" ? "00" : "01 " + u.warning;
  } else if (cmd.rfind("move ", 0) == 0) {
    std::istringstream mi(cmd.substr(5));
    std::string kind, val;
    mi >> kind >> val;
    long long v = 0, target = 0;
    bool ok = true;
    if (kind == "abs" && parseSteps(val, &v)) target = v;
    else if (kind == "rel" && parseSteps(val, &v)) target = pos + v;
    else if (kind == "min") target = 0;
    else if (kind == "max") target = u.limit_max;
    else ok = false;
    if (!ok) reject("BADDATA");
    else if (!u.homed) reject("BADCOMMAND");  // no reference position: home first
    else if (target < 0 || target > u.limit_max) reject("BADDATA");
    else startMove(target);
  } else {
    reject("BADCOMMAND");
  }
  r.busy = nowS() < u.move_end_s;
  r.warning = u.warning;
  return zaber::formatReply(r);
}

}  // namespace md::dev
