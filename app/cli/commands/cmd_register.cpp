// `microdome register S`: rigid registration against the all-on frames, drift interpolated in time
// (results/registration.json). Also the "registration" evaluator of `microdome evaluate`.
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "core/registration/registration.hpp"
#include "core/session/session.hpp"
#include "evaluate_registry.hpp"

namespace md::cli {
namespace {

int runRegister(const std::vector<std::string>& argv) {
  const Args args(argv, {"no-rotation", "quiet"});
  args.allowOnly({"no-rotation", "interpolation", "intensity", "max-rotation-deg", "max-size", "quiet"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one session folder");
  Session s = Session::open(args.positional()[0]);
  const SessionLock lock = s.lockForWriting("register");  // a second writer is refused (exit 4)
  reg::RegistrationOptions opt;
  opt.estimate_rotation = !args.has("no-rotation");
  opt.max_rotation_deg = args.number("max-rotation-deg", opt.max_rotation_deg);
  opt.max_size_px = int(args.integer("max-size", opt.max_size_px));
  const std::string interp = args.get("interpolation", "cubic");
  if (interp == "linear") opt.interpolation = reg::DriftInterpolation::Linear;
  else if (interp == "cubic") opt.interpolation = reg::DriftInterpolation::Cubic;
  else throw UsageError("--interpolation expects linear or cubic");
  const std::string intensity = args.get("intensity", "linear");
  if (intensity == "linear") opt.intensity = reg::IntensityTransform::Linear;
  else if (intensity == "log") opt.intensity = reg::IntensityTransform::Log;
  else throw UsageError("--intensity expects linear or log");
  const reg::Registration r =
      reg::registerSession(s, opt, args.has("quiet") ? ProgressFn{} : stderrProgress("register"), &interruptToken());
  std::cout << "reference " << r.reference << "; " << r.anchors.size() << " all-on anchor(s), " << r.conditions.size()
            << " condition(s) -> results/registration.json\n";
  std::cout << std::fixed << std::setprecision(3);
  for (const auto& [id, a] : r.anchors)
    std::cout << "  " << id << "  t=" << a.time_s << " s  dx=" << a.t.dx_px << " px  dy=" << a.t.dy_px
              << " px  rot=" << a.t.rotation_deg << " deg  ecc=" << a.ecc << "\n";
  return kOk;
}

const Registrar reg({"register", "register the capture against its all-on frames (drift over time)",
                     "usage: microdome register SESSION [options]\n"
                     "  Registers every all-on HDR image against the first one (phase correlation + ECC, rotation\n"
                     "  included), interpolates the drift of the other conditions in time, writes\n"
                     "  results/registration.json. Point-light images are never registered against each other.\n"
                     "  --interpolation linear|cubic   drift between all-on frames (default cubic)\n"
                     "  --intensity linear|log         what the estimate compares (default linear; log weighs dark\n"
                     "                                 pixels like bright ones and was biased on resampled data)\n"
                     "  --no-rotation                  translation only\n"
                     "  --max-rotation-deg D           rotation search range (10)\n"
                     "  --max-size PX                  centre crop used for the estimate (1024)\n"
                     "  --quiet                        no progress on stderr",
                     runRegister});

// evaluate: residual of results/registration.json against ground_truth/drift.json.
const EvaluatorRegistrar evalReg({"registration", 20, [](const Session& s, const Args&) -> Json {
  const auto est = reg::loadRegistration(s);
  const auto driftFile = s.groundTruthDir() / "drift.json";
  if (!est || !std::filesystem::exists(driftFile)) return nullptr;
  const Json drift = readJsonFile(driftFile);
  const auto e = reg::registrationError(*est, JsonRef(drift, driftFile.string()),
                                        cv::Size(s.rig().camera.width, s.rig().camera.height));
  Json j = e.toJson();
  j["target_px"] = 0.1;
  j["reference"] = est->reference;
  return j;
}});

}  // namespace
}  // namespace md::cli
