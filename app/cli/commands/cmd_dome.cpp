// `microdome dome set` and `microdome dome status`: drive the dome controller (devices/dome/, the
// "serial" LightDome driver) from the command line. See docs/dome-protocol.md.
#include <QCoreApplication>
#include <QElapsedTimer>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "qt_app.hpp"
#include "core/util/error.hpp"
#include "devices/api/driver_registry.hpp"
#include "devices/api/sync.hpp"
#include "devices/dome/serial_dome.hpp"
#include "devices/rig/rig_file.hpp"

namespace md::cli {
namespace {

const char* kConnectionHelp =
    "  --port PATH        the dome controller's serial port (/dev/ttyACM0, or a pty)\n"
    "  --baud N           115200 unless the firmware was built for another rate\n"
    "  --rig FILE         use the rig file's dome (any driver: \"serial\", \"sim\")\n"
    "                     (neither: the default rig, $MICRODOME_RIG or the shipped simulated rig)\n";

// The dome device from --port, --rig, or else the default rig ($MICRODOME_RIG or the shipped
// simulated rig, as everywhere in MicroDome).
std::unique_ptr<dev::LightDome> makeDome(const Args& args) {
  if (args.has("port") && args.has("rig")) throw UsageError("give --port PATH or --rig FILE, not both");
  if (args.has("port")) {
    dev::SerialDomeOptions o;
    o.port = QString::fromStdString(args.require("port"));
    o.baud = static_cast<int>(args.integer("baud", o.baud));
    o.check();
    return std::make_unique<dev::SerialDome>("dome", o);
  }
  if (args.has("baud")) throw UsageError("--baud goes with --port (a rig file has its own settings)");
  const std::string file = args.has("rig") ? args.require("rig") : dev::defaultRigPath().string();
  const dev::RigFile rig = dev::RigFile::load(file);
  const dev::DeviceSpec* spec = rig.find(dev::DeviceKind::LightDome);
  if (!spec) throw md::InputError(file, "devices", "the rig has no device of kind \"dome\"");
  dev::registerBuiltinDrivers();
  std::unique_ptr<dev::Device> d = dev::DriverRegistry::instance().create(*spec);
  auto* dome = qobject_cast<dev::LightDome*>(d.get());
  if (!dome) throw md::InputError(file, spec->pointer + "/driver", "driver '" + spec->driver + "' did not make a light dome");
  d.release();
  return std::unique_ptr<dev::LightDome>(dome);
}

// Keeps the link (and so the LEDs) alive for `seconds`, or until Ctrl-C.
void hold(dev::LightDome& dome, double seconds) {
  if (seconds <= 0) return;
  std::cerr << "holding for " << seconds << " s (Ctrl-C to stop); the dome's watchdog switches the LEDs off 2 s after\n";
  QElapsedTimer t;
  t.start();
  dev::waitUntil([&] { return interruptToken().cancelled() || !dome.isOpen() || t.elapsed() >= seconds * 1000.0; },
                 static_cast<int>(seconds * 1000.0) + 100);
  if (!dome.isOpen()) throw dev::DeviceFailure(dev::DeviceError{dome.name(), "hold", "the link to the dome was lost",
                                                                dev::DeviceError::Kind::Disconnected, 0});
}

int runDomeSet(const std::vector<std::string>& argv) {
  const Args args(argv, {"all-off", "all-on"});
  args.allowOnly({"port", "baud", "rig", "led", "level", "all-off", "all-on", "single", "hold"});
  const int modes = int(args.has("led")) + int(args.has("all-off")) + int(args.has("all-on")) + int(args.has("single"));
  if (modes != 1) throw UsageError("give exactly one of --led K, --single K, --all-on or --all-off");
  if (args.has("all-off") && args.has("level")) throw UsageError("--all-off takes no --level");
  const long long level = args.integer("level", dev::kDomeLevelMax);
  if (level < 0 || level > dev::kDomeLevelMax)
    throw UsageError("--level must be in 0.." + std::to_string(dev::kDomeLevelMax) + ", got " + std::to_string(level));
  long long led = -1;
  if (args.has("led") || args.has("single")) {
    led = args.integer(args.has("led") ? "led" : "single", -1);
    if (led < 0 || led >= dev::kDomeLedCount)
      throw UsageError("LED index must be in 0.." + std::to_string(dev::kDomeLedCount - 1) + ", got " + std::to_string(led));
  }
  const double hold_s = args.number("hold", 0.0);
  if (!(hold_s >= 0.0 && hold_s <= 24 * 3600.0)) throw UsageError("--hold must be 0..86400 seconds");

  ensureApp();
  auto dome = makeDome(args);
  dev::openSync(*dome, 5000);
  const auto q = [](long long v) { return static_cast<quint16>(v); };
  std::string what;
  if (args.has("led")) {
    dev::setLedSync(*dome, static_cast<int>(led), q(level));
    what = "LED " + std::to_string(led) + " = " + std::to_string(level);
  } else if (args.has("single")) {
    dev::LedLevels l(dome->ledCount(), 0);
    l[static_cast<int>(led)] = q(level);
    dev::setLevelsSync(*dome, l);
    what = "only LED " + std::to_string(led) + " = " + std::to_string(level);
  } else if (args.has("all-on")) {
    dev::LedLevels l(dome->ledCount(), q(level));
    dev::setLevelsSync(*dome, l);
    what = "all LEDs = " + std::to_string(level);
  } else {
    dev::allOffSync(*dome);
    what = "all LEDs off";
  }
  std::cout << dome->description().toStdString() << ": " << what << " (latched)\n";
  hold(*dome, hold_s);
  dev::closeSync(*dome, 2000);
  return kOk;
}

int runDomeStatus(const std::vector<std::string>& argv) {
  const Args args(argv, {"json"});
  args.allowOnly({"port", "baud", "rig", "json"});
  ensureApp();
  auto dome = makeDome(args);
  auto* serial = dynamic_cast<dev::SerialDome*>(dome.get());
  dev::openSync(*dome, 5000);
  Json out = Json::object();
  out["device"] = dome->description().toStdString();
  for (const auto& p : dome->properties()) {
    if (p.value.typeId() == QMetaType::QString) out[p.name.toStdString()] = p.value.toString().toStdString();
    else out[p.name.toStdString()] = p.value.toLongLong();
  }
  if (serial) {
    std::optional<dev::dome::StatusInfo> st;
    QObject ctx;
    QObject::connect(serial, &dev::SerialDome::statusReceived, &ctx,
                     [&](quint64, const dev::dome::StatusInfo& s) { st = s; });
    std::optional<dev::DeviceError> err;
    QObject::connect(serial, &dev::Device::error, &ctx, [&](const dev::DeviceError& e) { err = e; });
    serial->requestStatus();
    dev::waitUntil([&] { return st.has_value() || err.has_value(); }, 3000);
    if (err) throw dev::DeviceFailure(*err);
    if (!st) throw dev::DeviceFailure(dev::DeviceError{dome->name(), "status", "no STATUS answer within 3000 ms",
                                                       dev::DeviceError::Kind::Timeout, 0});
    out["any_lit"] = st->any_lit;
    out["watchdog_tripped_since_last_status"] = st->watchdog_tripped;
    out["uptime_ms"] = st->uptime_ms;
    out["bad_crc_count"] = st->bad_crc;
    out["bad_length_count"] = st->bad_length;
    out["dropped_frames"] = st->frame_timeouts;
    out["watchdog_trips"] = st->watchdog_trips;
    out["rx_overruns"] = st->rx_overruns;
  }
  dev::closeSync(*dome, 2000);
  if (args.has("json")) {
    std::cout << out.dump(2) << "\n";
  } else {
    for (auto it = out.begin(); it != out.end(); ++it)
      std::cout << it.key() << ": " << (it->is_string() ? it->get<std::string>() : it->dump()) << "\n";
  }
  return kOk;
}

const Registrar regSet({"dome set", "set dome LEDs: one LED, one alone, all on, all off (serial dome firmware)",
                        std::string("usage: microdome dome set (--led K | --single K | --all-on | --all-off) [--level L]\n"
                                    "                          [--port PATH | --rig FILE] [--hold SECONDS]\n"
                                    "  --led K            set LED K (0..373) to --level, the others unchanged\n"
                                    "  --single K         LED K at --level, every other LED off\n"
                                    "  --all-on           every LED at --level\n"
                                    "  --all-off          every LED off\n"
                                    "  --level L          12-bit level 0..4095 (default 4095)\n") +
                            kConnectionHelp +
                            "  --hold SECONDS     keep the link alive this long; the dome's watchdog switches\n"
                            "                     every LED off 2 s after the host goes silent\n"
                            "exit codes: 0 latched, 2 usage, 3 bad rig file, 5 device error (no answer, port gone)",
                        runDomeSet});
const Registrar regStatus({"dome status", "show the dome controller's firmware, counters and watchdog state",
                           std::string("usage: microdome dome status [--port PATH | --rig FILE] [--json]\n") +
                               kConnectionHelp + "  --json             machine-readable output",
                           runDomeStatus});

}  // namespace
}  // namespace md::cli
