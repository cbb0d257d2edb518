#include "core/calibration/calibrate.hpp"

#include <algorithm>

#include "core/calibration/calibration_file.hpp"
#include "core/calibration/colour_correction.hpp"
#include "core/calibration/light_calibration.hpp"
#include "core/calibration/stray_calibration.hpp"
#include "core/calibration/white_target.hpp"
#include "core/calibration/slanted_edge.hpp"
#include "core/capture/standard_plan.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace fs = std::filesystem;

namespace md::calibration {
namespace {

const Session& requireOne(const std::vector<Session>& s, const std::string& part) {
  if (s.empty()) throw InputError("calibrate " + part, "sessions", "no session given");
  return s.front();
}

// The session's first all-on HDR image (DN/s, RGB).
cv::Mat allOnImage(const Session& s, std::string* id = nullptr) {
  for (const auto& c : s.plan().conditions)
    if (c.kind == ConditionKind::AllOn && s.hasHdr(c.id)) {
      if (id) *id = c.id;
      return s.readHdr(c.id);
    }
  throw InputError((s.dir() / "session.json").string(), "/plan", "the session has no all-on HDR image (capture or merge it first)");
}

// ground_truth/rig_truth.json of a simulated session, or null.
Json rigTruth(const Session& s) {
  const fs::path p = s.dir() / "ground_truth" / "rig_truth.json";
  return fs::exists(p) ? readJsonFile(p) : Json();
}

Json calibrateResolution(const std::vector<Session>& ss, const CalibrateRequest& rq) {
  const Session& s = requireOne(ss, "resolution");
  std::string id;
  const cv::Mat img = allOnImage(s, &id);
  SlantedEdgeOptions opt;
  opt.pitch_um = s.rig().camera.pixel_pitch_um;
  if (rq.options.contains("roi")) {
    const auto r = rq.options["roi"].get<std::vector<int>>();
    if (r.size() != 4) throw InputError("calibrate resolution", "roi", "expects X,Y,W,H");
    opt.roi = cv::Rect(r[0], r[1], r[2], r[3]);
  }
  const SlantedEdgeResult r = measureSlantedEdge(img, opt, (s.dir() / "hdr" / (id + ".exr")).string());
  Json report = calibration::toJson(r);
  report["part"] = "resolution";
  report["session"] = s.dir().string();
  report["image"] = (s.dir() / "hdr" / (id + ".exr")).string();
  Json sigma = Json::array();
  for (const char* ch : {"r", "g", "b"}) sigma.push_back(r.channel(ch).psf.sigma_px);
  Json section = {{"source", report["image"]},
                  {"psf_model", "gaussian"},
                  {"psf_sigma_px", sigma},
                  {"pixel_pitch_um", opt.pitch_um},
                  {"mtf50", report["mtf50"]},
                  {"sparrow_px", report.value("sparrow_px", Json())},
                  {"edge_angle_deg", r.edge_angle_deg}};
  const Json truth = rigTruth(s);
  if (truth.is_object() && truth.value("perturbed", false)) {
    // The edge holds the pixel aperture as well as the optics (rig_truth.json "with_pixel_sigma_px").
    const Json ts = truth["psf"].value("with_pixel_sigma_px", truth["psf"]["gaussian_sigma_px"]);
    Json err = Json::array();
    double worst = 0;
    for (size_t k = 0; k < 3; ++k) {
      const double t = ts[k].get<double>(), m = sigma[k].get<double>();
      const double rel = t > 0 ? (m - t) / t : 0.0;
      err.push_back(rel);
      worst = std::max(worst, std::abs(rel));
    }
    report["truth"] = {{"psf_sigma_px", ts}, {"psf_sigma_relative_error", err}, {"worst_relative_error", worst},
                       {"model", truth["psf"].value("model", "")}};
  }
  CalibrationFile cal = CalibrationFile::openOrCreate(rq.calibration_dir, s.rig());
  cal.setSection("resolution", section);
  report["calibration"] = cal.jsonPath().string();
  report["revision"] = cal.revision();
  return report;
}

}  // namespace

const std::vector<PartInfo>& calibrationParts() {
  static const std::vector<PartInfo> parts = {
      {"lights", "Light positions", "chrome-ball",
       "Put the chrome ball in the middle of the field, resting on the stage, and focus on its top. The dome "
       "lights every LED alone; each LED's highlight on the ball gives its direction, and the dome's radius "
       "(or several ball placements moved by the stage) its position.",
       true},
      {"stage", "Stage normal", "white-target",
       "Lay the flat white target on the stage so that it fills the field. Photometric stereo on it gives "
       "the stage's normal against the camera's axis.",
       true},
      {"intensity", "Intensity and flat field", "white-target",
       "Keep the white target on the stage. Each LED's image of it gives the LED's RGB intensity and its "
       "flat field (vignetting and near-field fall-off).",
       true},
      {"color", "Colour", "colorchecker",
       "Put the ColorChecker under the objective so that its 24 patches fill the field. Its reference "
       "colours give the camera's colour matrix.",
       false},
      {"resolution", "Resolution", "slanted-edge",
       "Put the slanted-edge target under the objective with its edge a few degrees from vertical, through "
       "the middle of the field. The edge gives the MTF and the PSF per channel.",
       false},
      {"stray", "Stray light", "chrome-ball",
       "Put the chrome ball back on the stage (or reuse the light-position capture). The light the dome "
       "scatters onto the ball, against each LED's direct light, gives the stray-light model.",
       true},
  };
  return parts;
}

const PartInfo& partInfo(const std::string& part) {
  for (const auto& p : calibrationParts())
    if (p.part == part) return p;
  std::string list;
  for (const auto& p : calibrationParts()) list += (list.empty() ? "" : ", ") + p.part;
  throw InputError("calibrate", "part", "unknown calibration \"" + part + "\"; the parts are " + list);
}

CapturePlan calibrationPlan(const Rig& rig, const std::string& part) {
  const PartInfo& info = partInfo(part);
  StandardPlanOptions o;
  o.sh_patterns = false;
  o.point_lights = info.point_lights;
  o.all_on_every = 0;
  // A chrome ball's highlights are far brighter than anything else: a short first exposure keeps
  // them unclipped (the capture engine's adaptive exposure meters its own brackets anyway).
  if (info.target == "chrome-ball") o.exposures_us = {20, 250, 2000, 16000};
  return standardCapturePlan(rig, o);
}

Json calibratePart(const std::string& part, const CalibrateRequest& rq, const ProgressFn& progress, const CancelToken* cancel) {
  (void)partInfo(part);
  (void)cancel;
  if (rq.calibration_dir.empty()) throw InputError("calibrate " + part, "calibration_dir", "no calibration folder given (--out)");
  std::vector<Session> ss;
  for (const auto& p : rq.sessions) ss.push_back(Session::open(p, Session::Mode::ReadOnly));
  if (progress) progress(0.0, "calibrating " + part);
  Json r;
  if (part == "resolution") r = calibrateResolution(ss, rq);
  else if (part == "lights") {
    std::vector<const Session*> ps;
    for (const auto& x : ss) ps.push_back(&x);
    r = calibration::runLightCalibration(ps, rq.calibration_dir, rq.options, progress, cancel);
  } else if (part == "stage")
    r = calibration::calibrateStage(requireOne(ss, "stage").dir(), rq.calibration_dir, rq.options);
  else if (part == "intensity")
    r = calibration::calibrateIntensity(requireOne(ss, "intensity").dir(), rq.calibration_dir, rq.options);
  else if (part == "stray")
    r = calibration::runStrayCalibration(requireOne(ss, "stray"), rq.calibration_dir, rq.options, progress, cancel);
  else if (part == "color")
    r = calibration::calibrateColourSession(requireOne(ss, "color"), rq.calibration_dir, calibration::ColourCalibrateOptions::fromJson(rq.options));
  else throw InputError("calibrate " + part, "part", "this calibration is not available in this build");
  if (progress) progress(1.0, part + " calibrated");
  return r;
}

}  // namespace md::calibration
