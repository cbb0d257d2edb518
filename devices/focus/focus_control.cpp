#include "devices/focus/focus_control.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

#include "core/focus/stack_file.hpp"
#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/util/error.hpp"
#include "devices/api/sync.hpp"
#include "devices/sim/sim_world.hpp"

namespace md::focus {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string um(double v) {
  std::ostringstream s;
  s << v << " um";
  return s.str();
}

void checkInLimits(const dev::Stage& stage, double z, const std::string& what) {
  const dev::AxisLimits l = stage.limits(dev::Axis::Z);
  if (!l.contains(z))
    throw InputError(stage.name().toStdString(), "z_um",
                     what + " Z " + um(z) + " is beyond the stage's limits " + std::to_string(l.min_um) + " .. " + std::to_string(l.max_um) + " um");
}

double dofOf(double given, dev::SimWorld* sim) {
  if (given > 0) return given;
  if (sim) return sim->sceneOptions().depth_of_field_um;
  return 50.0;
}

double percentile(const cv::Mat& g, double p) {
  std::vector<float> v;
  v.reserve(g.total());
  for (int y = 0; y < g.rows; ++y) {
    const float* r = g.ptr<float>(y);
    v.insert(v.end(), r, r + g.cols);
  }
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p / 100.0 * double(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

void setLighting(dev::RigDevices& d, Lighting l, double level, dev::SimWorld* sim) {
  if (!d.dome) return;
  const std::vector<float> lv = lightingLevels(l, d.dome->ledCount(), level, sim);
  dev::LedLevels q(int(lv.size()));
  for (int i = 0; i < q.size(); ++i) q[i] = static_cast<quint16>(std::lround(std::clamp(double(lv[size_t(i)]), 0.0, 1.0) * 4095.0));
  dev::setLevelsSync(*d.dome, q);
}

// Sets the camera's exposure so that the bright end of the region (99.5th percentile) sits near half
// of full scale: from `grey`, then from new frames while the region is clipped (each exposure an
// eighth of the last), at most `max_frames` new frames. Returns the frames taken.
int meterExposure(dev::Camera& cam, cv::Mat grey, cv::Rect roi, int max_frames) {
  int frames = 0;
  for (;;) {
    const cv::Mat g = roi.empty() ? grey : grey(roi & cv::Rect(0, 0, grey.cols, grey.rows));
    const double p = percentile(g, 99.5);
    const double e0 = cam.exposure_us();
    const bool clipped = p >= 0.97;
    double e = clipped ? e0 / 8.0 : e0 * 0.5 / std::max(p, 1e-3);
    e = std::clamp(e, e0 / 20.0, e0 * 20.0);
    if (auto prop = cam.findProperty(dev::Camera::kExposure)) {
      if (prop->minimum.isValid()) e = std::max(e, prop->minimum.toDouble());
      if (prop->maximum.isValid()) e = std::min(e, prop->maximum.toDouble());
    }
    if (std::abs(e - e0) < 0.02 * e0) return frames;
    dev::setPropertySync(cam, dev::Camera::kExposure, e);
    if (!clipped || frames >= max_frames) return frames;
    grey = dev::grabSync(cam).toLinearGray();
    ++frames;
  }
}

}  // namespace

const char* lightingName(Lighting l) { return l == Lighting::AllOn ? "all" : "oblique"; }

std::optional<Lighting> parseLighting(const std::string& s) {
  if (s == "all") return Lighting::AllOn;
  if (s == "oblique") return Lighting::Oblique;
  return std::nullopt;
}

std::vector<float> lightingLevels(Lighting l, int led_count, double level, dev::SimWorld* sim) {
  std::vector<float> v(size_t(std::max(0, led_count)), float(level));
  if (l == Lighting::AllOn) return v;
  std::vector<md::Light> lights;
  if (sim) lights = sim->scene().rig().lights;
  else lights = md::defaultDomeLayout();
  if (int(lights.size()) != led_count) return v;  // unknown geometry: every LED
  int on = 0;
  for (size_t i = 0; i < lights.size(); ++i) {
    const auto& p = lights[i].position_mm;
    const double elev = std::atan2(p.z(), std::hypot(p.x(), p.y())) * 180.0 / 3.14159265358979323846;
    v[i] = (elev >= 20.0 && elev <= 60.0) ? float(level) : 0.0f;
    on += v[i] > 0;
  }
  if (on == 0) std::fill(v.begin(), v.end(), float(level));
  return v;
}

void AutofocusOptions::validate() const {
  if (!(range_um > 0 && range_um <= 100000)) throw InputError("autofocus", "range_um", "must be in (0, 100000] um");
  if (max_frames < 8 || max_frames > 1000) throw InputError("autofocus", "max_frames", "must be 8 .. 1000");
  if (!(depth_of_field_um >= 0)) throw InputError("autofocus", "depth_of_field_um", "must be >= 0 (0 = automatic)");
  if (!(level > 0 && level <= 1)) throw InputError("autofocus", "level", "must be in (0, 1]");
  if (roi.width < 0 || roi.height < 0 || (!roi.empty() && (roi.width < 8 || roi.height < 8)))
    throw InputError("autofocus", "roi", "must be at least 8 x 8 pixels");
  if (start_um && !std::isfinite(*start_um)) throw InputError("autofocus", "start_um", "must be finite");
}

Json AutofocusResult::toJson() const {
  Json s = Json::array();
  for (const auto& [z, m] : samples) s.push_back({{"z_um", z}, {"measure", m}});
  return {{"z_um", z_um}, {"start_um", start_um}, {"frames", frames}, {"measure", measure}, {"lighting", lighting},
          {"measure_at_focus", measure_at_focus}, {"exposure_us", exposure_us}, {"depth_of_field_um", depth_of_field_um},
          {"wall_s", wall_s}, {"samples", s}};
}

AutofocusResult autofocus(dev::RigDevices& d, const AutofocusOptions& o, dev::SimWorld* sim) {
  o.validate();
  const auto t0 = Clock::now();
  if (!d.camera) throw InputError("rig", "/devices", "the rig has no camera; autofocus needs a camera and a Z stage");
  if (!d.stage || !d.stage->hasAxis(dev::Axis::Z)) throw InputError("rig", "/devices", "the rig has no Z stage; autofocus needs one");
  dev::Camera& cam = *d.camera;
  dev::Stage& stage = *d.stage;
  AutofocusResult r;
  r.measure = measureName(o.measure);
  r.lighting = lightingName(o.lighting);
  r.depth_of_field_um = dofOf(o.depth_of_field_um, sim);
  const double dof = r.depth_of_field_um;
  r.start_um = o.start_um ? *o.start_um : stage.position_um(dev::Axis::Z);
  checkInLimits(stage, r.start_um, "the start");
  const dev::AxisLimits lim = stage.limits(dev::Axis::Z);
  const double lo = std::max(lim.min_um, r.start_um - o.range_um), hi = std::min(lim.max_um, r.start_um + o.range_um);
  setLighting(d, o.lighting, o.level, sim);

  std::map<double, double> curve;
  auto grabGrey = [&](double z) {
    if (o.cancel) o.cancel->check();
    dev::moveAbsoluteSync(stage, dev::Axis::Z, z);
    const dev::Frame f = dev::grabSync(cam);
    ++r.frames;
    return f.toLinearGray();
  };
  auto measureAt = [&](double z) {
    z = std::clamp(z, lo, hi);
    for (const auto& [zz, m] : curve)
      if (std::abs(zz - z) < 0.25) return m;
    if (r.frames >= o.max_frames) return -1.0;
    const double m = focusMeasure(grabGrey(z), o.measure, o.roi);
    curve[z] = m;
    r.samples.emplace_back(z, m);
    return m;
  };
  auto bestZ = [&]() {
    return std::max_element(curve.begin(), curve.end(), [](const auto& a, const auto& b) { return a.second < b.second; })->first;
  };
  if (o.meter) {
    const cv::Mat g = grabGrey(r.start_um);
    r.frames += meterExposure(cam, g, o.roi, 3);
  }
  r.exposure_us = cam.exposure_us();

  // Coarse sweep.
  const double span = hi - lo;
  const int nc = span <= 0 ? 1 : std::clamp(int(std::ceil(span / (2 * dof))) + 1, 3, 9);
  const double cstep = nc > 1 ? span / (nc - 1) : 0;
  for (int i = 0; i < nc; ++i) measureAt(lo + i * cstep);
  // Halving brackets around the best, keeping frames for the fine grid.
  const double g = std::max(dof / 4.0, 1.0);
  const int fine_reserve = 6;
  double h = cstep / 2;
  while (h > g && o.max_frames - r.frames >= fine_reserve + 2) {
    const double b = bestZ();
    measureAt(b - h);
    measureAt(b + h);
    h /= 2;
  }
  // Fine symmetric grid around the best.
  {
    const double b = bestZ();
    for (int j = 1; j <= 3 && r.frames < o.max_frames; ++j) {
      measureAt(b - j * g);
      measureAt(b + j * g);
    }
  }
  // The middle of the half-maximum crossings around the best sample.
  std::vector<std::pair<double, double>> c(curve.begin(), curve.end());
  size_t ib = 0;
  for (size_t i = 0; i < c.size(); ++i)
    if (c[i].second > c[ib].second) ib = i;
  double base = c[ib].second;
  for (const auto& s : c) base = std::min(base, s.second);
  const double half = base + 0.5 * (c[ib].second - base);
  std::optional<double> left, right;
  for (size_t i = ib; i-- > 0;)
    if (c[i].second < half) {
      const double t = (half - c[i].second) / (c[i + 1].second - c[i].second);
      left = c[i].first + t * (c[i + 1].first - c[i].first);
      break;
    }
  for (size_t i = ib + 1; i < c.size(); ++i)
    if (c[i].second < half) {
      const double t = (c[i - 1].second - half) / (c[i - 1].second - c[i].second);
      right = c[i - 1].first + t * (c[i].first - c[i - 1].first);
      break;
    }
  double z = c[ib].first;
  if (left && right) z = 0.5 * (*left + *right);
  else if (ib > 0 && ib + 1 < c.size()) {
    const double zm = c[ib - 1].first, z0 = c[ib].first, zp = c[ib + 1].first;
    const double fm = c[ib - 1].second, f0 = c[ib].second, fp = c[ib + 1].second;
    const double den = (zm - z0) * (zm - zp) * (z0 - zp);
    const double A = (zp * (f0 - fm) + z0 * (fm - fp) + zm * (fp - f0)) / den;
    const double B = (zp * zp * (fm - f0) + z0 * z0 * (fp - fm) + zm * zm * (f0 - fp)) / den;
    if (A < 0) z = std::clamp(-B / (2 * A), zm, zp);
  }
  r.z_um = std::clamp(z, lo, hi);
  r.measure_at_focus = c[ib].second;
  dev::moveAbsoluteSync(stage, dev::Axis::Z, r.z_um);
  r.wall_s = since(t0);
  return r;
}

void StackOptions::validate() const {
  if (!std::isfinite(from_um) || !std::isfinite(to_um)) throw InputError("focus stack", "from_um", "the range must be finite");
  if (from_um == to_um) throw InputError("focus stack", "to_um", "the range is empty (from = to)");
  if (!(step_um >= 0)) throw InputError("focus stack", "step_um", "must be positive (or 0: half the depth of field)");
  if (!(depth_of_field_um >= 0)) throw InputError("focus stack", "depth_of_field_um", "must be >= 0 (0 = automatic)");
  if (!(level > 0 && level <= 1)) throw InputError("focus stack", "level", "must be in (0, 1]");
  if (exposure_us && !(*exposure_us > 0)) throw InputError("focus stack", "exposure_us", "must be positive");
  if (out.empty()) throw InputError("focus stack", "out", "give the folder to write");
}

Json StackReport::toJson() const {
  return {{"dir", dir.string()}, {"frames", frames}, {"step_um", step_um}, {"exposure_us", exposure_us}, {"wall_s", wall_s}, {"truth", truth}};
}

StackReport captureStack(dev::RigDevices& d, const StackOptions& o, dev::SimWorld* sim) {
  o.validate();
  const auto t0 = Clock::now();
  if (!d.camera) throw InputError("rig", "/devices", "the rig has no camera; a focus stack needs a camera and a Z stage");
  if (!d.stage || !d.stage->hasAxis(dev::Axis::Z)) throw InputError("rig", "/devices", "the rig has no Z stage; a focus stack needs one");
  dev::Camera& cam = *d.camera;
  dev::Stage& stage = *d.stage;
  checkInLimits(stage, o.from_um, "the stack's first");
  checkInLimits(stage, o.to_um, "the stack's last");
  const double dof = dofOf(o.depth_of_field_um, sim);
  const double step = o.step_um > 0 ? o.step_um : dof / 2.0;
  const double span = std::abs(o.to_um - o.from_um);
  const int n = int(std::floor(span / step + 1e-6)) + 1;
  if (n > 1000) throw InputError("focus stack", "step_um", "the stack would have " + std::to_string(n) + " frames (at most 1000); take a larger step");
  std::vector<double> zs;
  const double dir = o.to_um > o.from_um ? 1.0 : -1.0;
  for (int i = 0; i < n; ++i) zs.push_back(o.from_um + dir * step * i);
  if (std::abs(zs.back() - o.to_um) > 1e-6 * std::max(1.0, step)) zs.push_back(o.to_um);
  if (zs.size() < 2) throw InputError("focus stack", "step_um", "the range holds a single frame; take a smaller step");
  std::error_code ec;
  if (fs::exists(o.out, ec) && !fs::is_empty(o.out, ec)) throw InputError(o.out.string(), "", "the folder exists and is not empty");
  fs::create_directories(o.out / "frames", ec);
  if (ec) throw IoError(o.out.string(), "", "cannot create the folder: " + ec.message());
  StackReport rep;
  rep.dir = o.out;
  rep.step_um = step;
  try {
    setLighting(d, o.lighting, o.level, sim);
    const double zmid = 0.5 * (o.from_um + o.to_um);
    if (o.exposure_us) {
      dev::setPropertySync(cam, dev::Camera::kExposure, *o.exposure_us);
    } else {
      dev::moveAbsoluteSync(stage, dev::Axis::Z, zmid);
      meterExposure(cam, dev::grabSync(cam).toLinearGray(), {}, 4);
    }
    rep.exposure_us = cam.exposure_us();
    StackFile sf;
    sf.step_um = step;
    sf.depth_of_field_um = dof;
    sf.exposure_us = rep.exposure_us;
    const auto fmt = cam.pixelFormat();
    const double maxcode = fmt ? dev::pixelFormatMaxCode(*fmt) : 65535.0;
    sf.white_level_dn = maxcode;
    if (sim) sf.black_level_dn = sim->sceneOptions().black_level_dn;
    sf.extra["lighting"] = lightingName(o.lighting);
    sf.extra["pixel_format"] = fmt ? dev::pixelFormatName(*fmt) : "";
    std::optional<double> t_first;
    for (size_t i = 0; i < zs.size(); ++i) {
      if (o.cancel) o.cancel->check();
      const double z = dev::moveAbsoluteSync(stage, dev::Axis::Z, zs[i]);
      if (sim && !t_first) t_first = sim->sceneTime() ? *sim->sceneTime() : sim->now_s();
      const dev::Frame f = dev::grabSync(cam);
      char name[64];
      std::snprintf(name, sizeof name, "frames/slice_%03zu.png", i);
      cv::Mat data = f.data;
      if (fmt && dev::pixelFormatIsBayer(*fmt)) data = dev::demosaicBayer(f.data, *fmt);
      if (data.depth() == CV_8U) writePng8(o.out / name, data);
      else writePng16(o.out / name, data);
      sf.frames.push_back({name, z});
      ++rep.frames;
      if (o.progress) o.progress(double(i + 1) / double(zs.size()), "frame " + std::to_string(i + 1) + " of " + std::to_string(zs.size()));
    }
    if (sim && o.truth) {
      // The truth in the frames' codes: the noiseless render with every pixel in focus, exposed like
      // the frames, plus the black level; and where each pixel is in focus.
      const dev::PhysicsScene& scene = sim->scene();
      fs::create_directories(o.out / "truth");
      std::vector<float> levels = sim->levels();
      cv::Mat rad = scene.allInFocusRadiance(levels, t_first.value_or(0.0));
      const double gain = std::pow(10.0, cam.gain() / 20.0);
      cv::Mat codes;
      rad.convertTo(codes, CV_32F, rep.exposure_us * 1e-6 * gain, sim->sceneOptions().black_level_dn);
      cv::min(codes, maxcode, codes);
      if (fmt && !dev::pixelFormatIsColor(*fmt)) {
        cv::Mat g;
        cv::transform(codes, g, cv::Matx13f(0.2126f, 0.7152f, 0.0722f));
        codes = g;
      }
      ExrWriteOptions eo;
      eo.half = false;
      writeExr(o.out / "truth/all_in_focus.exr", codes, eo);
      writeExr(o.out / "truth/focus_z_um.exr", scene.inFocusStageZ(), eo);
      writeExr(o.out / "truth/height_um.exr", scene.heightField(), eo);
      sf.truth_all_in_focus = "truth/all_in_focus.exr";
      sf.truth_focus_z = "truth/focus_z_um.exr";
      sf.truth_height = "truth/height_um.exr";
      sf.extra["scene"] = scene.sampleJson();
      sf.extra["scene_focus_z_um"] = sim->sceneOptions().focus_z_um;
      rep.truth = true;
    }
    sf.save(o.out);
  } catch (...) {
    fs::remove_all(o.out, ec);
    throw;
  }
  rep.wall_s = since(t0);
  return rep;
}

}  // namespace md::focus
