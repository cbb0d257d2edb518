// `microdome stage move --z-um Z [--rig FILE]`: moves the rig's stage and prints where it ended.
// A manual stage asks on the terminal and waits for Enter (or takes --reading-um).
#include <QCoreApplication>
#include <cmath>
#include <iostream>

#include "command.hpp"
#include "qt_app.hpp"
#include "core/util/error.hpp"
#include "devices/api/sync.hpp"
#include "devices/rig/rig_file.hpp"

namespace md::cli {
namespace {

int runMove(const std::vector<std::string>& argv) {
  const Args args(argv, {"relative", "home"});
  args.allowOnly({"rig", "z-um", "relative", "home", "timeout-ms"});
  if (!args.has("z-um") && !args.has("home")) throw UsageError("give --z-um Z (or --home)");
  const double z = args.number("z-um", std::nan(""));
  if (args.has("z-um") && !std::isfinite(z)) throw UsageError("--z-um must be a number (micrometres)");
  const int timeout_ms = static_cast<int>(args.integer("timeout-ms", 60000));
  ensureApp();
  const auto path = args.has("rig") ? std::filesystem::path(args.get("rig")) : dev::defaultRigPath();
  dev::RigDevices rig = dev::createRig(dev::RigFile::load(path));
  if (!rig.stage) throw md::InputError(path.string(), "/devices", "the rig has no stage");
  dev::Stage& stage = *rig.stage;
  QObject ctx;
  QObject::connect(&stage, &dev::Stage::operatorRequested, &ctx, [&stage](const dev::OperatorRequest& r) {
    std::cout << r.instruction.toStdString() << "\nPress Enter when done (or type the reading in um): " << std::flush;
    std::string line;
    std::getline(std::cin, line);
    double reading = std::nan("");
    try {
      if (!line.empty()) reading = std::stod(line);
    } catch (...) {
    }
    stage.answerOperator(r.request, static_cast<bool>(std::cin), reading);
  });
  dev::openSync(stage, 10000);
  double pos = stage.position_um(dev::Axis::Z);
  if (args.has("home")) {
    dev::homeSync(stage, timeout_ms);
    pos = stage.position_um(dev::Axis::Z);
  }
  if (args.has("z-um"))
    pos = args.has("relative") ? dev::moveRelativeSync(stage, dev::Axis::Z, z, timeout_ms)
                               : dev::moveAbsoluteSync(stage, dev::Axis::Z, z, timeout_ms);
  std::cout << "stage " << stage.name().toStdString() << " (" << stage.driver().toStdString() << "): z = " << pos << " um\n";
  dev::closeSync(stage, 3000);
  return kOk;
}

const Registrar reg({"stage move", "move the rig's Z stage (micrometres)",
                     "usage: microdome stage move --z-um Z [--relative] [--home] [--rig FILE] [--timeout-ms N]\n"
                     "  --z-um Z       target in micrometres (stage frame, 0 = home)\n"
                     "  --relative     Z is a step from the current position\n"
                     "  --home         home first (Zaber stages refuse moves until homed)\n"
                     "  --rig FILE     the rig whose stage to move (default: the simulated rig)\n"
                     "Exit 5 when the stage fails, refuses or does not answer.",
                     runMove});

}  // namespace
}  // namespace md::cli
