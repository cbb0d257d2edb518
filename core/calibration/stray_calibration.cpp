#include "core/calibration/stray_calibration.hpp"

#include <algorithm>
#include <cmath>

#include "core/calibration/calibration_file.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace fs = std::filesystem;

namespace md::calibration {
namespace {
constexpr double kPi = 3.14159265358979323846;

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t k = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

// Robust straight line y = a + b x (iteratively reweighted least squares, Tukey's biweight).
void fitLine(const std::vector<double>& x, const std::vector<double>& y, double& a, double& b, double& rms) {
  std::vector<double> w(x.size(), 1.0);
  for (int it = 0; it < 10; ++it) {
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      sw += w[i], sx += w[i] * x[i], sy += w[i] * y[i], sxx += w[i] * x[i] * x[i], sxy += w[i] * x[i] * y[i];
    }
    const double det = sw * sxx - sx * sx;
    if (std::abs(det) < 1e-18) {
      a = sy / std::max(sw, 1e-12);
      b = 0;
    } else {
      b = (sw * sxy - sx * sy) / det;
      a = (sy - b * sx) / sw;
    }
    std::vector<double> r;
    for (size_t i = 0; i < x.size(); ++i) r.push_back(std::abs(y[i] - a - b * x[i]));
    const double s = std::max(1e-6, 1.4826 * median(r));
    for (size_t i = 0; i < x.size(); ++i) {
      const double u = r[i] / (4.685 * s);
      w[i] = u < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
    }
  }
  double ss = 0;
  for (size_t i = 0; i < x.size(); ++i) ss += std::pow(y[i] - a - b * x[i], 2);
  rms = x.empty() ? 0 : std::sqrt(ss / double(x.size()));
}
}  // namespace

StrayCalibration calibrateStray(const Session& s, const StrayOptions& opt, const ProgressFn& progress, const CancelToken* cancel) {
  StrayCalibration out;
  out.session = s.dir().string();
  std::string allOn;
  for (const LightCondition* c : s.plan().ofKind(ConditionKind::AllOn))
    if (s.hasHdr(c->id)) {
      allOn = c->id;
      break;
    }
  if (allOn.empty())
    throw InputError((s.dir() / "session.json").string(), "/plan", "the session has no all-on HDR image to find the chrome ball on");
  out.ball = detectChromeBall(s.readHdr(allOn), (s.dir() / "hdr" / (allOn + ".exr")).string());
  const BallFit& b = out.ball;
  const double margin = opt.ball_margin_px > 0 ? opt.ball_margin_px : std::max(10.0, 0.2 * b.radius_px);
  const auto points = s.plan().ofKind(ConditionKind::Point);
  size_t done = 0;
  for (const LightCondition* c : points) {
    if (cancel && cancel->cancelled()) throw Cancelled();
    ++done;
    if (!s.hasHdr(c->id)) continue;
    const std::string file = (s.dir() / "hdr" / (c->id + ".exr")).string();
    const cv::Mat img = s.readHdr(c->id);
    HighlightOptions ho;  // saturation does not matter here: only the direction is used
    const Highlight h = locateHighlight(img, b, file, std::to_string(s.rig().lights.at(size_t(c->led)).id) + " (" + c->id + ")", ho);
    // The LED's direction in image axes (x along columns, y along rows).
    const Eigen::Vector3d l(h.direction.x(), -h.direction.y(), h.direction.z());
    const cv::Mat L = channelMean(img);
    std::vector<double> lit, shadow;
    const Eigen::Vector3d C(b.cx_px, b.cy_px, b.radius_px);  // the ball's centre, heights in pixels
    for (int r = 2; r < L.rows - 2; ++r)
      for (int col = 2; col < L.cols - 2; ++col) {
        if (std::hypot(col - b.cx_px, r - b.cy_px) < b.radius_px + margin) continue;
        const Eigen::Vector3d d = C - Eigen::Vector3d(col, r, 0);
        const double t = d.dot(l);
        const double dist = std::sqrt(std::max(0.0, d.squaredNorm() - t * t));  // from the ray toward the LED
        if (std::abs(dist - b.radius_px) < opt.shadow_margin_px) continue;
        const double v = L.at<float>(r, col);
        if (t > 0 && dist < b.radius_px) shadow.push_back(v);
        else lit.push_back(v);
      }
    if (int(shadow.size()) < opt.min_shadow_pixels || lit.size() < 50) {
      ++out.skipped;
      continue;
    }
    const double sh = median(shadow), li = median(lit);
    if (!(li > sh)) {
      ++out.skipped;
      continue;
    }
    StraySample smp;
    smp.id = s.rig().lights.at(size_t(c->led)).id;
    smp.condition = c->id;
    smp.polar_deg = std::acos(std::clamp(h.direction.z(), -1.0, 1.0)) * 180 / kPi;
    smp.ratio = sh / (li - sh);
    smp.shadow_pixels = int(shadow.size());
    smp.lit_pixels = int(lit.size());
    out.samples.push_back(smp);
    if (progress) progress(double(done) / double(points.size()), "stray light");
  }
  if (out.samples.size() < 5)
    throw InputError((s.dir() / "session.json").string(), "/plan",
                     "too few LEDs cast the ball's shadow onto the visible stage (" + std::to_string(out.samples.size()) +
                         " of " + std::to_string(points.size()) + "); the stray-light fit needs at least 5 spread over the dome");
  std::vector<double> x, y;
  for (const auto& smp : out.samples) x.push_back(smp.polar_deg / 90.0), y.push_back(smp.ratio);
  double a = 0, sl = 0;
  fitLine(x, y, a, sl, out.rms);
  out.zenith = a;
  out.grazing = a + sl;
  // The simulator's stray model, when the session is simulated.
  // (Read through JsonRef: a history entry of the wrong shape is an error naming session.json and
  // the member, never a raw JSON exception.)
  const std::string sessionJson = (s.dir() / "session.json").string();
  const auto history = s.history();
  for (size_t h = 0; h < history.size(); ++h) {
    const auto& hst = history[h];
    const JsonRef p(hst.parameters, sessionJson, "/history/" + std::to_string(h) + "/parameters");
    if (hst.step != "simulate" || !hst.parameters.is_object() || !p.has("options") || !p["options"].has("render")) continue;
    const JsonRef r = p["options"]["render"];
    out.has_truth = true;
    const bool on = !r.has("stray_light") || r["stray_light"].boolean();
    out.truth_zenith = on ? r.numOr("stray_zenith", 0.0) : 0.0;
    out.truth_grazing = on ? r.numOr("stray_grazing", 0.0) : 0.0;
  }
  return out;
}

Json straySection(const StrayCalibration& c) {
  Json samples = Json::array();
  for (const auto& s : c.samples)
    samples.push_back({{"id", s.id}, {"polar_deg", s.polar_deg}, {"ratio", s.ratio}});
  return {{"source", c.session},
          {"model", "fraction of an LED's direct light on a flat surface at the field centre, linear in its polar angle from zenith (0 deg) to grazing (90 deg)"},
          {"method", "chrome ball's cast shadow on the matte stage against the lit stage, per LED; robust line fit"},
          {"zenith", c.zenith},
          {"grazing", c.grazing},
          {"rms", c.rms},
          {"sample_count", c.samples.size()},
          {"samples", samples}};
}

Json strayReport(const StrayCalibration& c) {
  Json r = straySection(c);
  r["part"] = "stray";
  r["skipped_leds"] = c.skipped;
  r["ball"] = {{"centre_px", {c.ball.cx_px, c.ball.cy_px}}, {"radius_px", c.ball.radius_px}};
  if (c.has_truth)
    r["truth"] = {{"zenith", c.truth_zenith}, {"grazing", c.truth_grazing}, {"zenith_error", c.zenith - c.truth_zenith},
                  {"grazing_error", c.grazing - c.truth_grazing}};
  return r;
}

Json runStrayCalibration(const Session& s, const fs::path& dir, const Json& options, const ProgressFn& progress, const CancelToken* cancel) {
  StrayOptions opt;
  const JsonRef o(options, "stray calibration options");
  if (options.is_object() && o.has("ball_margin_px")) opt.ball_margin_px = o["ball_margin_px"].num();
  const StrayCalibration c = calibrateStray(s, opt, progress, cancel);
  calibration::CalibrationFile cal = calibration::CalibrationFile::openOrCreate(dir, s.rig());
  cal.setSection("stray", straySection(c));
  Json r = strayReport(c);
  r["calibration"] = cal.jsonPath().string();
  r["revision"] = cal.revision();
  return r;
}

}  // namespace md::calibration
