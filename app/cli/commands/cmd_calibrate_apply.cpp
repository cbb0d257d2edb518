// `microdome calibrate apply SESSION CALDIR` and `calibrate show CALDIR`: re-process a session with
// a calibration (its rig becomes the calibrated one, with provenance), and summarise a calibration
// folder (docs/calibration.md, "The calibration file").
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/session/session.hpp"

namespace md::cli {
namespace {

int runApply(const std::vector<std::string>& argv) {
  const Args args(argv, {"json"});
  args.allowOnly({"json"});
  if (args.positional().size() != 2) throw UsageError("expected a session folder and a calibration folder");
  Session s = Session::open(args.positional()[0]);
  const calibration::CalibrationFile cal = calibration::CalibrationFile::open(args.positional()[1]);
  const SessionLock lock = s.lockForWriting("calibrate apply");  // a second writer is refused (exit 4)
  calibration::applyCalibrationToSession(s, cal);
  const Json& rec = s.calibration();
  if (args.has("json")) {
    std::cout << rec.dump(2) << "\n";
    return kOk;
  }
  std::cout << s.dir().string() << ": calibrated with " << rec["file"].get<std::string>() << " (revision " << cal.revision()
            << "; sections";
  for (const auto& n : rec["sections"]) std::cout << " " << n.get<std::string>();
  std::cout << ")\n";
  return kOk;
}

int runShow(const std::vector<std::string>& argv) {
  const Args args(argv, {"json"});
  args.allowOnly({"json"});
  if (args.positional().size() != 1) throw UsageError("expected a calibration folder");
  const calibration::CalibrationFile cal = calibration::CalibrationFile::open(args.positional()[0]);
  if (args.has("json")) {
    std::cout << cal.doc().dump(2) << "\n";
    return kOk;
  }
  std::cout << cal.jsonPath().string() << ": revision " << cal.revision() << ", rig " << cal.doc()["rig"].dump() << "\n";
  for (const auto& n : calibration::CalibrationFile::sectionNames())
    std::cout << "  " << std::left << std::setw(11) << n
              << (cal.has(n) ? "measured " + cal.section(n).value("created_utc", std::string()) : std::string("-")) << "\n";
  return kOk;
}

const Registrar regApply({"calibrate apply", "re-process a session with a calibration: its rig becomes the calibrated one",
                          "usage: microdome calibrate apply SESSION CALDIR [--json]\n"
                          "  The session's rig becomes the nominal rig with CALDIR's sections applied (LED positions,\n"
                          "  intensities, the stage normal); session.json's calibration records the file, its revision\n"
                          "  and the nominal rig, and a copy goes into the session's calibration/ folder. Applying\n"
                          "  another calibration later starts again from the nominal rig. Run normals, fit and\n"
                          "  integrate again afterwards. Exit 3: a calibration from another rig, or a bad file.",
                          runApply});
const Registrar regShow({"calibrate show", "summarise a calibration folder: its rig, revision and sections",
                         "usage: microdome calibrate show CALDIR [--json]\n", runShow});
}  // namespace
}  // namespace md::cli
