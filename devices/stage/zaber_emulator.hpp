#pragma once
// An emulator of Zaber devices speaking the ASCII protocol on a pseudo-terminal, for tests and demos
// without hardware: one single-axis device, or a daisy chain of several on one port (e.g. device 1 =
// Z, 2 = X, 3 = Y), as Zaber's controllers are chained. It runs on its own thread; the driver opens
// `portPath()` (a symlink to the pty's slave side, so the path survives unplug()/replug()).
//
// Addressing: "/<n> ..." goes to device n (a number no device has is never answered, like a chain
// without it); "/0 ..." or "/ ..." is a broadcast every device answers, one reply each in chain order.
// Motion: trapezoid-free constant speed (speed_um_s) plus a settle time, position interpolated in
// time, so a 1 mm move at 2 mm/s takes ~0.5 s and "get pos" reads intermediate positions.
// State kept like the real device, per device: no reference position (warning WR, moves rejected)
// until "home"; limits limit.min/limit.max in microsteps; "stop" interrupts (warning NI).
// Faults for tests: setSilent() (the whole chain, or one device, never answers), garbage(n) (next n
// replies are line noise), unplug() (closes the pty: the driver's port dies) and replug() (a new pty
// behind the same path).
#include <atomic>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace md::dev {

// One device of a chain.
struct ZaberDeviceOptions {
  int number = 1;                  // the device's address (1..99)
  double microstep_um = 0.047625;  // Zaber's X-LSM/X-LRM: 1 microstep = 0.047625 µm
  double travel_um = 25000.0;      // limit.max = travel / microstep; limit.min = 0
  double speed_um_s = 5000.0;
  double settle_ms = 5.0;
  bool start_homed = false;
};

struct ZaberEmulatorOptions {
  // The single device when `chain` is empty.
  int device = 1;
  double microstep_um = 0.047625;
  double travel_um = 25000.0;
  double speed_um_s = 5000.0;
  double settle_ms = 5.0;
  bool start_homed = false;
  // A daisy chain: these devices on the one port, in chain order (the fields above are then unused).
  std::vector<ZaberDeviceOptions> chain;
  double reply_delay_ms = 1.0;     // serial latency before each reply
  std::string link_dir;            // where the port symlink goes; "" = a fresh folder in /tmp
};

class ZaberEmulator {
public:
  explicit ZaberEmulator(ZaberEmulatorOptions options = {});
  ~ZaberEmulator();
  ZaberEmulator(const ZaberEmulator&) = delete;
  ZaberEmulator& operator=(const ZaberEmulator&) = delete;

  const std::string& portPath() const { return link_path_; }
  const ZaberEmulatorOptions& options() const { return o_; }
  // The devices in chain order (one when options().chain is empty).
  const std::vector<ZaberDeviceOptions>& devices() const { return devices_; }

  // Faults. device 0: the whole chain.
  void setSilent(bool silent) { silent_ = silent; }
  void setSilent(int device, bool silent);
  void garbage(int replies) { garbage_ = replies; }
  void unplug();
  void replug();

  // Truth, for tests. device 0: the first device of the chain. An unknown device number throws.
  long long positionMicrosteps(int device = 0) const;
  double position_um(int device = 0) const;
  bool homed(int device = 0) const;
  int commandsReceived() const { return commands_.load(); }  // every line with '/', any address
  int commandsTo(int device) const;                          // lines this device acted on

private:
  struct Unit {
    ZaberDeviceOptions o;
    long long limit_max = 0;
    long long start_pos = 0, target = 0;
    double move_start_s = 0.0, move_end_s = 0.0;
    bool homed = false;
    bool silent = false;
    int commands = 0;
    std::string warning = "--";
  };
  void openPty();
  void closePty();
  void loop();
  void handleLine(const std::string& line);
  std::string answer(Unit& u, int axis, const std::optional<int>& id, const std::string& cmd);  // with m_ held
  void send(const std::string& text);
  static long long posNow(const Unit& u);  // with mutex held
  size_t unitIndex(int device) const;      // throws for an unknown device

  ZaberEmulatorOptions o_;
  std::vector<ZaberDeviceOptions> devices_;
  std::string dir_, link_path_;
  int master_ = -1, slave_ = -1;
  std::thread thread_;
  std::atomic<bool> quit_{false}, silent_{false};
  std::atomic<int> garbage_{0}, commands_{0};
  mutable std::mutex m_;
  std::vector<Unit> units_;  // motion state (m_)
  std::string inbuf_;
};

}  // namespace md::dev
