#include "core/calibration/light_calibration.hpp"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "core/calibration/calibration_file.hpp"
#include "core/session/session.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"

namespace fs = std::filesystem;

namespace md::calibration {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

Json vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.normalized().cross(b.normalized()).norm(), a.normalized().dot(b.normalized())) * kDeg;
}

// The clipping level of a session's HDR image (DN/s): full scale less the black level over the
// shortest exposure merged; 0 when unknown.
double clipLevel(const Session& s, const std::string& cond) {
  const Json& dev = s.devices();
  int bits = 12;
  double black = 0;
  if (dev.is_object() && dev.contains("camera") && dev["camera"].is_object()) {
    bits = dev["camera"].value("bit_depth", 12);
    black = dev["camera"].value("black_level_dn", 0.0);
  }
  const HdrInfo info = s.readHdrInfo(cond);
  if (info.exposures_us.empty()) return 0;
  const double tmin = *std::min_element(info.exposures_us.begin(), info.exposures_us.end()) * 1e-6;
  return tmin > 0 ? (double((1 << bits) - 1) * 0.98 - black) / tmin : 0;
}

// P = o + t d on the sphere |P| = R (the far intersection: the dome is around the ball).
Eigen::Vector3d raySphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double R) {
  const double b = o.dot(d), c = o.squaredNorm() - R * R;
  const double t = -b + std::sqrt(std::max(0.0, b * b - c));
  return o + t * d;
}

struct RayResidual {
  Eigen::Vector3d o, d;
  double scale;  // 1 / robust scale (rad)
  template <typename T>
  bool operator()(const T* p, T* r) const {
    const T vx = p[0] - T(o.x()), vy = p[1] - T(o.y()), vz = p[2] - T(o.z());
    const T n = ceres::sqrt(vx * vx + vy * vy + vz * vz);
    r[0] = (vx / n - T(d.x())) * T(scale);
    r[1] = (vy / n - T(d.y())) * T(scale);
    r[2] = (vz / n - T(d.z())) * T(scale);
    return true;
  }
};
struct RadiusResidual {
  double R, inv_sigma;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = (ceres::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - T(R)) * T(inv_sigma);
    return true;
  }
};

std::string where(const Session& s, const std::string& cond) { return (s.dir() / "hdr" / (cond + ".exr")).string(); }
}  // namespace

BallPlacement measurePlacement(const Session& s, const LightCalibrationOptions& opt,
                               std::vector<std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>>& rays,
                               const ProgressFn& progress, const CancelToken* cancel) {
  const Rig& rig = s.rig();
  if (rig.light_model != LightModel::Point)
    throw InputError((s.dir() / "session.json").string(), "/rig/light_model", "light positions need a rig of point lights");
  rays.resize(rig.lights.size());
  BallPlacement pl;
  pl.session = s.dir().string();
  std::string allOn;
  for (const LightCondition* c : s.plan().ofKind(ConditionKind::AllOn))
    if (s.hasHdr(c->id)) {
      allOn = c->id;
      break;
    }
  if (allOn.empty())
    throw InputError((s.dir() / "session.json").string(), "/plan", "the session has no all-on HDR image to find the chrome ball on (capture or merge it first)");
  pl.image = where(s, allOn);
  pl.ball = detectChromeBall(s.readHdr(allOn), pl.image);
  pl.fitted_radius_px = pl.ball.radius_px;
  const double pitch_mm = rig.camera.pixel_pitch_um * 1e-3;
  const auto points = s.plan().ofKind(ConditionKind::Point);
  size_t done = 0;
  for (const LightCondition* c : points) {
    if (cancel && cancel->cancelled()) throw Cancelled();
    ++done;
    if (!s.hasHdr(c->id)) continue;
    HighlightOptions ho = opt.highlight;
    const HdrInfo info = s.readHdrInfo(c->id);
    ho.hdr = info.exposures_us.size() >= 2;
    ho.clip_level = clipLevel(s, c->id);
    const std::string ledName = std::to_string(rig.lights.at(size_t(c->led)).id) + " (" + c->id + ")";
    const Highlight h = locateHighlight(s.readHdr(c->id), pl.ball, where(s, c->id), ledName, ho);
    pl.highlight_px.emplace_back(size_t(c->led), Eigen::Vector2d(h.x_px, h.y_px));
    ++pl.highlights;
    if (progress) progress(double(done) / double(points.size()), "highlights " + s.dir().filename().string());
  }
  // The radius from the highlights against the dome's design.
  std::vector<double> rk;
  for (const auto& [k, p] : pl.highlight_px) {
    const Eigen::Vector3d u = rig.lights[k].position_mm.normalized();
    const double th = std::acos(std::clamp(u.z(), -1.0, 1.0));
    if (th < 30.0 / kDeg) continue;
    rk.push_back(std::hypot(p.x() - pl.ball.cx_px, p.y() - pl.ball.cy_px) / std::sin(th / 2));
  }
  if (rk.size() >= 8) {
    std::nth_element(rk.begin(), rk.begin() + long(rk.size() / 2), rk.end());
    pl.highlight_radius_px = rk[rk.size() / 2];
  }
  pl.radius_source = "outline";
  if (opt.ball_radius_um > 0) {
    pl.ball.radius_px = opt.ball_radius_um / rig.camera.pixel_pitch_um;
    pl.radius_source = "given";
  } else if (opt.radius_from_highlights && pl.highlight_radius_px > 0) {
    pl.ball.radius_px = pl.highlight_radius_px;
    pl.radius_source = "highlights";
  }
  pl.centre_mm = {(pl.ball.cx_px + 0.5 - rig.camera.width * 0.5) * pitch_mm, (rig.camera.height * 0.5 - pl.ball.cy_px - 0.5) * pitch_mm,
                  pl.ball.radius_px * pitch_mm};
  for (const auto& [k, p] : pl.highlight_px) {
    if (std::hypot(p.x() - pl.ball.cx_px, p.y() - pl.ball.cy_px) > pl.ball.radius_px)
      throw InputError(where(s, s.plan().ofKind(ConditionKind::Point).front()->id), std::to_string(rig.lights[k].id),
                       "the highlight of LED " + std::to_string(rig.lights[k].id) + " lies outside the ball of radius " +
                           std::to_string(pl.ball.radius_px) + " px");
    rays[k].emplace_back(pl.centre_mm, mirrorOfView(ballNormal(pl.ball, p.x(), p.y())));
  }
  if (pl.highlights == 0)
    throw InputError((s.dir() / "session.json").string(), "/plan", "the session has no point-light HDR image (a light-position capture lights each LED alone)");
  return pl;
}

LightCalibration calibrateLights(const std::vector<const Session*>& sessions, const LightCalibrationOptions& opt,
                                 const ProgressFn& progress, const CancelToken* cancel) {
  if (sessions.empty()) throw InputError("calibrate lights", "sessions", "no session given");
  LightCalibration out;
  out.nominal = sessions.front()->rig();
  const Json ident = calibration::rigIdentity(out.nominal);
  for (const Session* s : sessions)
    if (calibration::rigIdentity(s->rig()) != ident)
      throw InputError((s->dir() / "session.json").string(), "/rig",
                       "this placement was captured with another rig than " + (sessions.front()->dir() / "session.json").string());
  std::vector<std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>> rays;
  for (size_t i = 0; i < sessions.size(); ++i) {
    ProgressFn sub;
    if (progress) sub = [&](double f, const std::string& m) { progress((double(i) + f) / double(sessions.size()) * 0.95, m); };
    out.placements.push_back(measurePlacement(*sessions[i], opt, rays, sub, cancel));
  }
  // The dome's radius about the field centre.
  if (opt.dome_radius_mm > 0) {
    out.dome_radius_mm = opt.dome_radius_mm;
  } else {
    std::vector<double> r;
    for (const auto& l : out.nominal.lights) r.push_back(l.position_mm.norm());
    std::nth_element(r.begin(), r.begin() + long(r.size() / 2), r.end());
    out.dome_radius_mm = r[r.size() / 2];
  }
  // The truth of a simulated rig (camera frame).
  std::map<int, Eigen::Vector3d> truth;
  for (const Session* s : sessions) {
    const fs::path p = s->groundTruthDir() / "rig_truth.json";
    if (!fs::exists(p)) continue;
    const Json j = readJsonFile(p);
    const JsonRef leds = JsonRef(j, p.string())["leds"];
    for (size_t i = 0; i < leds.size(); ++i) {
      if (!leds[i].has("position_mm")) continue;
      const auto a = leds[i]["position_mm"].vec3();
      truth[int(leds[i]["id"].integer())] = {a[0], a[1], a[2]};
    }
    out.truth_file = p.string();
    break;
  }
  const double rs = 1.0 / (opt.robust_deg / kDeg);
  for (size_t k = 0; k < rays.size(); ++k) {
    if (rays[k].empty()) continue;
    LedEstimate e;
    e.index = k;
    e.id = out.nominal.lights[k].id;
    e.nominal_mm = out.nominal.lights[k].position_mm;
    e.placements = int(rays[k].size());
    for (const auto& [o, d] : rays[k]) {
      e.ray_origins.push_back(o);
      e.ray_directions.push_back(d);
    }
    // Start: the mean of each ray's point on the dome.
    Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
    for (const auto& [o, d] : rays[k]) p0 += raySphere(o, d, out.dome_radius_mm);
    p0 /= double(rays[k].size());
    double P[3] = {p0.x(), p0.y(), p0.z()};
    ceres::Problem problem;
    for (const auto& [o, d] : rays[k])
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RayResidual, 3, 3>(new RayResidual{o, d, rs}), new ceres::CauchyLoss(1.0), P);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RadiusResidual, 1, 3>(new RadiusResidual{out.dome_radius_mm, 1.0 / opt.radius_sigma_mm}),
                             nullptr, P);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = 50;
    ceres::Solver::Summary sum;
    ceres::Solve(so, &problem, &sum);
    e.position_mm = {P[0], P[1], P[2]};
    double sa = 0, sm = 0;
    for (const auto& [o, d] : rays[k]) {
      const Eigen::Vector3d v = e.position_mm - o;
      const double a = angleDeg(v, d);
      const double m = v.cross(d).norm();  // distance of the position from the ray
      sa += a * a;
      sm += m * m;
    }
    e.residual_deg = std::sqrt(sa / double(rays[k].size()));
    e.residual_mm = std::sqrt(sm / double(rays[k].size()));
    e.radius_residual_mm = e.position_mm.norm() - out.dome_radius_mm;
    e.nominal_offset_deg = angleDeg(e.position_mm, e.nominal_mm);
    e.nominal_offset_mm = (e.position_mm - e.nominal_mm).norm();
    auto t = truth.find(e.id);
    if (t != truth.end()) {
      e.has_truth = true;
      e.error_deg = angleDeg(e.position_mm, t->second);
      e.error_mm = (e.position_mm - t->second).norm();
      e.nominal_error_deg = angleDeg(e.nominal_mm, t->second);
      e.nominal_error_mm = (e.nominal_mm - t->second).norm();
    }
    out.leds.push_back(e);
  }
  int nt = 0;
  for (const auto& e : out.leds) {
    out.mean_residual_deg += e.residual_deg;
    out.mean_residual_mm += e.residual_mm;
    if (!e.has_truth) continue;
    ++nt;
    out.mean_error_deg += e.error_deg;
    out.mean_error_mm += e.error_mm;
    out.max_error_deg = std::max(out.max_error_deg, e.error_deg);
    out.max_error_mm = std::max(out.max_error_mm, e.error_mm);
    out.nominal_mean_error_deg += e.nominal_error_deg;
    out.nominal_mean_error_mm += e.nominal_error_mm;
  }
  if (!out.leds.empty()) {
    out.mean_residual_deg /= double(out.leds.size());
    out.mean_residual_mm /= double(out.leds.size());
  }
  if (nt > 0) {
    out.has_truth = true;
    out.mean_error_deg /= nt;
    out.mean_error_mm /= nt;
    out.nominal_mean_error_deg /= nt;
    out.nominal_mean_error_mm /= nt;
  }
  if (out.leds.size() < out.nominal.lights.size())
    out.warnings.push_back(std::to_string(out.nominal.lights.size() - out.leds.size()) + " of " +
                           std::to_string(out.nominal.lights.size()) + " LEDs have no point-light image: they keep their nominal positions");
  if (progress) progress(1.0, "light positions");
  return out;
}

Json lightsSection(const LightCalibration& c) {
  Json leds = Json::array();
  for (const auto& e : c.leds)
    leds.push_back({{"id", e.id},
                    {"position_mm", vec(e.position_mm)},
                    {"residual_deg", e.residual_deg},
                    {"residual_mm", e.residual_mm},
                    {"placements", e.placements},
                    {"offset_from_nominal_mm", e.nominal_offset_mm},
                    {"offset_from_nominal_deg", e.nominal_offset_deg}});
  Json src = Json::array(), balls = Json::array();
  for (const auto& p : c.placements) {
    src.push_back(p.session);
    balls.push_back({{"session", p.session}, {"centre_px", {p.ball.cx_px, p.ball.cy_px}}, {"radius_px", p.ball.radius_px}, {"outline_radius_px", p.fitted_radius_px},
                     {"highlight_radius_px", p.highlight_radius_px}, {"radius_source", p.radius_source},
                     {"centre_mm", vec(p.centre_mm)}, {"outline_rms_px", p.ball.rms_px}, {"highlights", p.highlights}});
  }
  return {{"source", c.placements.size() == 1 ? Json(c.placements.front().session) : src},
          {"method", "chrome ball: mirror reflection of the view at each LED's highlight, rays from the ball's centre on a dome of radius "
                     "dome_radius_mm (robust least squares, Ceres)"},
          {"frame", "camera (z along the camera axis, origin at the field centre on the stage)"},
          {"dome_radius_mm", c.dome_radius_mm},
          {"placements", balls},
          {"mean_residual_deg", c.mean_residual_deg},
          {"mean_residual_mm", c.mean_residual_mm},
          {"leds", leds}};
}

Json lightsReport(const LightCalibration& c) {
  Json r = lightsSection(c);
  r["part"] = "lights";
  r["led_count"] = c.leds.size();
  double nomDeg = 0, nomMm = 0;
  for (const auto& e : c.leds) nomDeg += e.nominal_offset_deg, nomMm += e.nominal_offset_mm;
  if (!c.leds.empty()) {
    r["mean_offset_from_nominal_deg"] = nomDeg / double(c.leds.size());
    r["mean_offset_from_nominal_mm"] = nomMm / double(c.leds.size());
  }
  if (c.has_truth) {
    r["mean_error_deg"] = c.mean_error_deg;
    r["mean_error_mm"] = c.mean_error_mm;
    r["truth"] = {{"file", c.truth_file},
                  {"mean_error_deg", c.mean_error_deg},
                  {"mean_error_mm", c.mean_error_mm},
                  {"max_error_deg", c.max_error_deg},
                  {"max_error_mm", c.max_error_mm},
                  {"nominal", {{"mean_error_deg", c.nominal_mean_error_deg}, {"mean_error_mm", c.nominal_mean_error_mm}}}};
    for (size_t i = 0; i < c.leds.size(); ++i)
      if (c.leds[i].has_truth) {
        r["leds"][i]["error_deg"] = c.leds[i].error_deg;
        r["leds"][i]["error_mm"] = c.leds[i].error_mm;
      }
  }
  r["warnings"] = c.warnings;
  return r;
}

void writeLightsPlotSvg(const LightCalibration& c, const fs::path& file, double magnify) {
  const double S = 640, C = S / 2, Rp = 290;
  auto map = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d u = p.normalized();
    const double th = std::acos(std::clamp(u.z(), -1.0, 1.0)), ph = std::atan2(u.y(), u.x());
    const double rho = th / (kPi / 2) * Rp;
    return Eigen::Vector2d(C + rho * std::cos(ph), C - rho * std::sin(ph));
  };
  std::ostringstream o;
  o << std::fixed << std::setprecision(2);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << S << "\" height=\"" << S + 40 << "\" viewBox=\"0 0 " << S << " " << S + 40
    << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"#1b1b1b\"/>\n";
  for (int d = 15; d <= 90; d += 15)
    o << "<circle cx=\"" << C << "\" cy=\"" << C << "\" r=\"" << d / 90.0 * Rp << "\" fill=\"none\" stroke=\"#444\" stroke-width=\"1\"/>\n";
  o << "<line x1=\"" << C - Rp << "\" y1=\"" << C << "\" x2=\"" << C + Rp << "\" y2=\"" << C << "\" stroke=\"#444\"/>\n";
  o << "<line x1=\"" << C << "\" y1=\"" << C - Rp << "\" x2=\"" << C << "\" y2=\"" << C + Rp << "\" stroke=\"#444\"/>\n";
  for (const auto& e : c.leds) {
    const Eigen::Vector2d n = map(e.nominal_mm), m = map(e.position_mm);
    const Eigen::Vector2d a = n + magnify * (m - n);
    o << "<line x1=\"" << n.x() << "\" y1=\"" << n.y() << "\" x2=\"" << a.x() << "\" y2=\"" << a.y()
      << "\" stroke=\"#e0c040\" stroke-width=\"1\"/>\n";
    o << "<path d=\"M" << n.x() - 3 << "," << n.y() - 3 << " L" << n.x() + 3 << "," << n.y() + 3 << " M" << n.x() - 3 << "," << n.y() + 3
      << " L" << n.x() + 3 << "," << n.y() - 3 << "\" stroke=\"#e03030\" stroke-width=\"1.2\"/>\n";
    o << "<circle cx=\"" << a.x() << "\" cy=\"" << a.y() << "\" r=\"2\" fill=\"#ffffff\"><title>LED " << e.id << ": "
      << std::setprecision(2) << e.nominal_offset_mm << " mm, " << e.nominal_offset_deg << " deg from nominal</title></circle>\n";
  }
  o << "<text x=\"10\" y=\"" << S + 16 << "\" fill=\"#ddd\" font-family=\"sans-serif\" font-size=\"13\">LED positions: red x nominal, white "
    << "measured (offsets x" << std::setprecision(0) << magnify << std::setprecision(2) << "), azimuthal equidistant, rings every 15 deg; "
    << c.leds.size() << " LEDs";
  if (c.has_truth) o << "; mean error vs truth " << c.mean_error_deg << " deg / " << c.mean_error_mm << " mm";
  o << "</text>\n</svg>\n";
  std::error_code ec;
  if (!file.parent_path().empty()) fs::create_directories(file.parent_path(), ec);
  writeFileAtomic(file, o.str());
}

Json runLightCalibration(const std::vector<const Session*>& sessions, const fs::path& dir, const Json& options,
                         const ProgressFn& progress, const CancelToken* cancel) {
  LightCalibrationOptions opt;
  if (options.contains("dome_radius_mm")) opt.dome_radius_mm = options["dome_radius_mm"].get<double>();
  if (options.contains("ball_radius_um")) opt.ball_radius_um = options["ball_radius_um"].get<double>();
  const LightCalibration c = calibrateLights(sessions, opt, progress, cancel);
  calibration::CalibrationFile cal = calibration::CalibrationFile::openOrCreate(dir, sessions.front()->rig());
  const fs::path plot = options.contains("plot") ? fs::path(options["plot"].get<std::string>()) : cal.mapPath("lights.svg");
  writeLightsPlotSvg(c, plot);
  Json section = lightsSection(c);
  section["plot"] = plot.string();
  cal.setSection("lights", section);
  Json r = lightsReport(c);
  r["plot"] = plot.string();
  r["calibration"] = cal.jsonPath().string();
  r["revision"] = cal.revision();
  return r;
}

}  // namespace md::calibration
