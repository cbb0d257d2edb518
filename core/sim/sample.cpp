#include "core/sim/sample.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <cstdio>
#include <memory>
#include <mutex>
#include <random>

#include "core/sim/targets.hpp"
#include "core/util/error.hpp"

namespace md::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

struct PresetInfo {
  const char* name;
  const char* description;
  double target_ra_um;
};
const PresetInfo kPresets[] = {
    {"coin", "bimetal coin: raised letters, an engraved ring and hatching, brass + nickel with a dark oxide patina", 0},
    {"banknote", "banknote: paper with fibres, intaglio ink ridges in three inks, metallic flakes", 0},
    {"printout", "printout: CMYK halftone dots (toner layers) on rough paper", 0},
    {"leather", "leather: pebbled grain cells, creases and pores", 0},
    {"roughness-s1", "isotropic random surface, Ra 0.1 µm (one material: nickel)", 0.1},
    {"roughness-s2", "isotropic random surface, Ra 0.4 µm (one material: nickel)", 0.4},
    {"roughness-s3", "isotropic random surface, Ra 0.8 µm (one material: nickel)", 0.8},
    {"roughness-s4", "isotropic random surface, Ra 3.2 µm (one material: nickel)", 3.2},
    {"chrome-ball", "calibration target: a polished chrome ball on a matte black stage (light positions, stray light)", 0},
    {"white-target", "calibration target: a flat diffuse white target (stage normal, LED intensities, flat field)", 0},
    {"colorchecker", "calibration target: a ColorChecker Classic, 24 Lambertian patches (colour)", 0},
    {"slanted-edge", "calibration target: an etched slanted edge, about 5 degrees from vertical (resolution, PSF)", 0},
};
// FNV-1a: a platform-independent hash (std::hash is not).
unsigned fnv1a(const std::string& s) {
  unsigned h = 2166136261u;
  for (unsigned char ch : s) h = (h ^ ch) * 16777619u;
  return h;
}
const PresetInfo* findPreset(const std::string& n) {
  for (const auto& p : kPresets)
    if (n == p.name) return &p;
  return nullptr;
}

// Deterministic standard normal numbers from mt19937_64 (Box-Muller on 53-bit uniforms), so a seed
// gives the same sample with every standard library.
class Normal {
public:
  explicit Normal(std::mt19937_64& r) : r_(r) {}
  double uniform() { return (double(r_() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  double operator()() {
    if (have_) {
      have_ = false;
      return spare_;
    }
    const double u = uniform(), v = uniform();
    const double rad = std::sqrt(-2.0 * std::log(u));
    spare_ = rad * std::sin(2 * kPi * v);
    have_ = true;
    return rad * std::cos(2 * kPi * v);
  }

private:
  std::mt19937_64& r_;
  bool have_ = false;
  double spare_ = 0;
};

// Gaussian-correlated noise: white noise blurred with sigma_px, zero mean, unit RMS.
cv::Mat correlatedNoise(std::mt19937_64& rng, int n, double sigma_px) {
  Normal g(rng);
  cv::Mat w(n, n, CV_32F);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) w.at<float>(r, c) = float(g());
  cv::Mat b;
  if (sigma_px > 0.3) {
    // Reflect borders (statistically stationary); large kernels are cheap in OpenCV's separable filter.
    cv::GaussianBlur(w, b, cv::Size(0, 0), sigma_px, sigma_px, cv::BORDER_REFLECT);
  } else {
    b = w;
  }
  cv::Scalar mean, sd;
  cv::meanStdDev(b, mean, sd);
  b = (b - mean[0]) / std::max(1e-12, sd[0]);
  return b;
}

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Grid helper: field coordinates (µm, origin at the field centre, y up) of padded pixel (c, r).
struct Grid {
  int n, m, size;
  double pitch;
  double x(int c) const { return (c - m + 0.5 - size * 0.5) * pitch; }
  double y(int r) const { return (size * 0.5 - (r - m) - 0.5) * pitch; }
  double field_um() const { return size * pitch; }
};

// Rescales h so that its Ra over the field equals `ra` (mean removed).
void normaliseRa(cv::Mat& h, const cv::Rect& field, double ra) {
  const cv::Scalar mean = cv::mean(h(field));
  h -= mean[0];
  const double cur = cv::mean(cv::abs(h(field)))[0];
  if (cur > 0) h *= ra / cur;
}

// ---------------------------------------------------------------- coin
void makeCoin(Sample& s, const Grid& g, std::mt19937_64& rng) {
  s.materials = {merlMaterial("brass"), merlMaterial("nickel"), merlMaterial("black-oxidized-steel")};
  const int n = g.n;
  const double F = g.field_um();
  const double sc = F / 1500.0;  // the design is a 1.5 mm field scaled to this one (slopes kept)
  const double H = 24.0 * sc;    // letter relief
  cv::Mat h(n, n, CV_32F, cv::Scalar(0));
  cv::Mat id(n, n, CV_8U, cv::Scalar(0));

  // Raised letters: a glyph mask drawn with OpenCV's Hershey font, sloped edges from the distance.
  cv::Mat mask(n, n, CV_8U, cv::Scalar(0));
  const std::string text = "MD16";
  const int thick = std::max(1, int(std::lround(0.045 * F / g.pitch)));
  int base = 0;
  const cv::Size ts1 = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 1.0, thick, &base);
  const double fs = 0.62 * (F / g.pitch) / std::max(1, ts1.width);
  const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, fs, thick, &base);
  const cv::Point org(n / 2 - ts.width / 2, n / 2 + ts.height / 2 - int(0.05 * F / g.pitch));
  cv::putText(mask, text, org, cv::FONT_HERSHEY_SIMPLEX, fs, cv::Scalar(255), thick, cv::LINE_AA);
  cv::Mat bin = mask > 127, dist;
  cv::distanceTransform(bin, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const double edge_px = std::max(1.5, 0.02 * F / g.pitch);

  // Two metals: a brass centre disc inside a nickel ring, separated by an engraved groove.
  const double R = 0.55 * F, cx = 0.08 * F, cy = -0.05 * F;
  const double groove_w = 0.012 * F, groove_d = 0.35 * H;
  // Hatching engraved in the ring: V-grooves at 30°, spacing 0.05 F.
  const double hs = 0.05 * F, hw = 0.008 * F, hd = 0.15 * H;
  const double ca = std::cos(kPi / 6), sa = std::sin(kPi / 6);
  cv::Mat fine = correlatedNoise(rng, n, 2.0 / g.pitch);      // polish texture, absolute µm
  cv::Mat patN = correlatedNoise(rng, n, 0.035 * F / g.pitch);  // patina distribution
  cv::Mat patR = correlatedNoise(rng, n, 1.0 / g.pitch);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double x = g.x(c), y = g.y(r);
      const double rr = std::hypot(x - cx, y - cy);
      double z = 0.25 * H * (1.0 - (x * x + y * y) / (F * F));  // gentle dome of the coin face
      const bool centre = rr < R;
      if (centre) {
        z += H * smoothstep(0.0, edge_px, dist.at<float>(r, c));
      } else {
        const double u = x * ca + y * sa;
        const double fr = std::abs(u / hs - std::round(u / hs)) * hs;  // distance to nearest hatch line
        if (fr < hw) z -= hd * (1.0 - fr / hw);
        id.at<uint8_t>(r, c) = 1;
      }
      const double gd = std::abs(rr - R);
      if (gd < groove_w) z -= groove_d * 0.5 * (1 + std::cos(kPi * gd / groove_w));
      z += 0.03 * fine.at<float>(r, c);
      // Patina: oxide in the low parts (recesses, the groove, around the letters' feet).
      const double low = 1.0 - std::clamp((z + 0.3 * H) / (1.2 * H), 0.0, 1.0);
      if (patN.at<float>(r, c) + 1.6 * low > 1.9) {
        id.at<uint8_t>(r, c) = 2;
        z += 0.15 * std::abs(patR.at<float>(r, c)) * std::max(0.2, sc);
      }
      h.at<float>(r, c) = float(z);
    }
  s.height_um = h;
  s.material_id = id;
}

// ---------------------------------------------------------------- banknote
void makeBanknote(Sample& s, const Grid& g, std::mt19937_64& rng) {
  s.materials = {merlMaterial("white-fabric"), merlMaterial("dark-blue-paint"), merlMaterial("green-latex"),
                 merlMaterial("dark-red-paint"), merlMaterial("gold-metallic-paint2"), merlMaterial("red-fabric")};
  const int n = g.n;
  cv::Mat h = correlatedNoise(rng, n, 6.0 / g.pitch) * 1.0;  // paper, Rq 1 µm, 6 µm correlation
  cv::Mat id(n, n, CV_8U, cv::Scalar(0));
  h += correlatedNoise(rng, n, 1.2 / g.pitch) * 0.25;
  Normal gauss(rng);
  auto uni = [&]() { return gauss.uniform(); };

  // Paper fibres: anti-aliased segments 20-80 µm long, 1.5-3 µm wide, +1.5 µm; 4 % are coloured
  // security fibres (red-fabric).
  const double area = double(n) * n * g.pitch * g.pitch;
  const int nf = int(area / 900.0);  // one fibre per 30x30 µm
  cv::Mat fib(n, n, CV_32F, cv::Scalar(0));
  for (int k = 0; k < nf; ++k) {
    const double x0 = uni() * n, y0 = uni() * n, len = (20 + 60 * uni()) / g.pitch, a = uni() * kPi;
    const double w = (1.5 + 1.5 * uni()) / g.pitch;
    const cv::Point p0{int(x0), int(y0)}, p1{int(x0 + len * std::cos(a)), int(y0 + len * std::sin(a))};
    const bool security = uni() < 0.04;
    cv::line(fib, p0, p1, cv::Scalar(1.0), std::max(1, int(std::lround(w))), cv::LINE_AA);
    if (security) cv::line(id, p0, p1, cv::Scalar(5), std::max(1, int(std::lround(w))), cv::LINE_8);
  }
  cv::GaussianBlur(fib, fib, cv::Size(0, 0), std::max(0.5, 0.6 / g.pitch));
  h += fib * 1.5;

  // Intaglio: guilloche ink ridges (wavy lines), 42 µm apart, 18 µm wide, 9 µm high, in three inks
  // (sectors around a point off the field), over most of the field except a paper margin band.
  const double spacing = 42.0, width = 18.0, ink_h = 9.0, amp = 14.0, lambda = 160.0;
  const double F = g.field_um();
  cv::Mat flakeMask(n, n, CV_8U, cv::Scalar(0));
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double x = g.x(c), y = g.y(r);
      if (x < -0.5 * F + 0.12 * F) continue;  // unprinted strip on the left
      const double v = y + amp * std::sin(2 * kPi * x / lambda) + 0.15 * x;
      const double d = std::abs(v / spacing - std::round(v / spacing)) * spacing;
      if (d < width * 0.5) {
        const double prof = std::cos(kPi * d / width);  // cos profile: 0 at the edges
        h.at<float>(r, c) += float(ink_h * prof * prof);
        const double ang = std::atan2(y - 0.9 * F, x + 0.3 * F);
        const int ink = 1 + int(std::floor((ang + kPi) / (2 * kPi) * 9.0)) % 3;
        if (prof > 0.15) id.at<uint8_t>(r, c) = uint8_t(ink);
      }
    }
  // Metallic flakes: small tilted platelets (radius 4-10 µm, tilt up to 25°) 2 µm proud of the surface.
  const int nk = std::max(1, int(area / 3600.0));
  for (int k = 0; k < nk; ++k) {
    const double xc = uni() * n, yc = uni() * n, rad = (4 + 6 * uni()) / g.pitch;
    const double tilt = 25.0 * kPi / 180 * std::sqrt(uni()), az = 2 * kPi * uni();
    const double gx = std::tan(tilt) * std::cos(az), gy = std::tan(tilt) * std::sin(az);
    const int c0 = std::max(0, int(xc - rad)), c1 = std::min(n - 1, int(xc + rad));
    const int r0 = std::max(0, int(yc - rad)), r1 = std::min(n - 1, int(yc + rad));
    if (c0 > c1 || r0 > r1) continue;
    const int ci = std::clamp(int(xc), 0, n - 1), ri = std::clamp(int(yc), 0, n - 1);
    const double base = h.at<float>(ri, ci) + 2.0;
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) {
        const double dx = c - xc, dy = r - yc;
        if (dx * dx + dy * dy > rad * rad) continue;
        // plane through the centre: z = base + slope * (distance in µm), y up = -row
        const double z = base + (gx * dx - gy * dy) * g.pitch;
        if (z > h.at<float>(r, c)) {
          h.at<float>(r, c) = float(z);
          id.at<uint8_t>(r, c) = 4;
        }
      }
  }
  cv::GaussianBlur(h, h, cv::Size(0, 0), 0.7);  // no perfectly sharp steps
  s.height_um = h;
  s.material_id = id;
}

// ---------------------------------------------------------------- printout
void makePrintout(Sample& s, const Grid& g, std::mt19937_64& rng) {
  s.materials = {merlMaterial("white-fabric"), merlMaterial("yellow-paint"), merlMaterial("purple-paint"),
                 merlMaterial("green-plastic"), merlMaterial("black-soft-plastic")};
  const int n = g.n;
  cv::Mat h = correlatedNoise(rng, n, 5.0 / g.pitch) * 0.8;  // paper, Rq 0.8 µm
  h += correlatedNoise(rng, n, 1.0 / g.pitch) * 0.2;
  cv::Mat id(n, n, CV_8U, cv::Scalar(0));
  // Halftone screen: period 48 µm (~530 lpi), angles Y 0°, M 75°, C 15°, K 45°, printed in that order;
  // dot coverage follows smooth tone fields; each toner layer is 1.6 µm thick.
  const double period = 48.0, layer = 1.6;
  const double angles[4] = {0.0, 75.0, 15.0, 45.0};
  const double F = g.field_um();
  Normal gauss(rng);
  double ph[4][2];
  for (auto& p : ph) {
    p[0] = gauss.uniform() * period;
    p[1] = gauss.uniform() * period;
  }
  cv::Mat layers(n, n, CV_32F, cv::Scalar(0));
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double x = g.x(c), y = g.y(r);
      const double u = x / F + 0.5, v = y / F + 0.5;  // 0..1 over the field
      const double cover[4] = {0.15 + 0.6 * u, 0.7 * v * (1 - 0.5 * u), 0.65 * (1 - u) * (0.4 + 0.6 * v),
                               0.05 + 0.45 * std::pow(std::max(0.0, u + v - 1.0), 1.2)};
      int top = 0, count = 0;
      for (int k = 0; k < 4; ++k) {
        const double a = angles[k] * kPi / 180;
        const double xr = x * std::cos(a) + y * std::sin(a) + ph[k][0], yr = -x * std::sin(a) + y * std::cos(a) + ph[k][1];
        const double fx = xr / period - std::floor(xr / period) - 0.5, fy = yr / period - std::floor(yr / period) - 0.5;
        const double rad = std::sqrt(std::clamp(cover[k], 0.0, 0.78) / kPi);  // dot radius in periods
        if (std::hypot(fx, fy) < rad) {
          top = k + 1;
          ++count;
        }
      }
      id.at<uint8_t>(r, c) = uint8_t(top);
      layers.at<float>(r, c) = float(count * layer);
    }
  cv::GaussianBlur(layers, layers, cv::Size(0, 0), std::max(0.6, 0.8 / g.pitch));  // rounded toner edges
  h += layers;
  s.height_um = h;
  s.material_id = id;
}

// ---------------------------------------------------------------- leather
void makeLeather(Sample& s, const Grid& g, std::mt19937_64& rng) {
  s.materials = {merlMaterial("special-walnut-224"), merlMaterial("light-brown-fabric")};
  const int n = g.n;
  Normal gauss(rng);
  // Pebbled grain: Voronoi cells on a jittered 55 µm grid; height from the distance to the cell
  // border (F2 - F1), creases 14 µm deep; pores: pits 2-4 µm wide, 5 µm deep.
  const double cell = 55.0, depth = 14.0;
  const double ext = (n + 2) * g.pitch;
  const int nc = int(std::ceil(ext / cell)) + 2;
  std::vector<double> sx(size_t(nc * nc)), sy(size_t(nc * nc));
  const double x0 = g.x(0) - cell, y0 = g.y(n - 1) - cell;
  for (int j = 0; j < nc; ++j)
    for (int i = 0; i < nc; ++i) {
      sx[size_t(j * nc + i)] = x0 + (i + 0.15 + 0.7 * gauss.uniform()) * cell;
      sy[size_t(j * nc + i)] = y0 + (j + 0.15 + 0.7 * gauss.uniform()) * cell;
    }
  cv::Mat h(n, n, CV_32F), id(n, n, CV_8U, cv::Scalar(0));
  cv::Mat warp = correlatedNoise(rng, n, 20.0 / g.pitch);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double x = g.x(c) + 4.0 * warp.at<float>(r, c), y = g.y(r);
      const int ci = int((x - x0) / cell), cj = int((y - y0) / cell);
      double d1 = 1e30, d2 = 1e30;
      for (int j = std::max(0, cj - 1); j <= std::min(nc - 1, cj + 1); ++j)
        for (int i = std::max(0, ci - 1); i <= std::min(nc - 1, ci + 1); ++i) {
          const double d = std::hypot(x - sx[size_t(j * nc + i)], y - sy[size_t(j * nc + i)]);
          if (d < d1) {
            d2 = d1;
            d1 = d;
          } else if (d < d2) {
            d2 = d;
          }
        }
      const double border = (d2 - d1) / cell;  // 0 at the crease
      const double z = depth * (std::pow(smoothstep(0.0, 0.45, border), 0.7) - 1.0) - 0.08 * depth * (d1 / cell);
      h.at<float>(r, c) = float(z);
      if (border < 0.08) id.at<uint8_t>(r, c) = 1;
    }
  h += correlatedNoise(rng, n, 2.0 / g.pitch) * 0.35;
  const double area = double(n) * n * g.pitch * g.pitch;
  const int np = int(area / 1600.0);
  for (int k = 0; k < np; ++k) {
    const double xc = gauss.uniform() * n, yc = gauss.uniform() * n, rad = (1.0 + gauss.uniform()) / g.pitch;
    const int c0 = std::max(0, int(xc - 2 * rad)), c1 = std::min(n - 1, int(xc + 2 * rad));
    const int r0 = std::max(0, int(yc - 2 * rad)), r1 = std::min(n - 1, int(yc + 2 * rad));
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) {
        const double d2 = ((c - xc) * (c - xc) + (r - yc) * (r - yc)) / (rad * rad);
        h.at<float>(r, c) -= float(5.0 * std::exp(-d2));
        if (d2 < 1) id.at<uint8_t>(r, c) = 1;
      }
  }
  s.height_um = h;
  s.material_id = id;
}

// ---------------------------------------------------------------- roughness standards
void makeRoughness(Sample& s, const Grid& g, std::mt19937_64& rng, double ra) {
  s.materials = {merlMaterial("nickel")};
  // Correlation length grows with Ra (ground / milled finishes): 4, 8, 11, 23 µm for 0.1 .. 3.2 µm,
  // so RMS slopes stay between ~2.5° and ~15°.
  const double corr_um = 4.0 * std::pow(ra / 0.1, 0.5);
  cv::Mat h = correlatedNoise(rng, g.n, corr_um / g.pitch);
  normaliseRa(h, cv::Rect(g.m, g.m, g.size, g.size), ra);
  s.height_um = h;
  s.material_id = cv::Mat(g.n, g.n, CV_8U, cv::Scalar(0));
}
}  // namespace

const std::vector<std::string>& presetNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& p : kPresets) v.push_back(p.name);
    return v;
  }();
  return names;
}

std::string presetDescription(const std::string& preset) {
  const PresetInfo* p = findPreset(preset);
  return p ? p->description : "";
}

double presetTargetRa_um(const std::string& preset) {
  const PresetInfo* p = findPreset(preset);
  return p ? p->target_ra_um : 0.0;
}

void SampleSpec::validate() const {
  if (!findPreset(preset)) {
    std::string list;
    for (const auto& n : presetNames()) list += (list.empty() ? "" : ", ") + n;
    throw InputError("simulator", "preset", "unknown preset \"" + preset + "\"; valid presets: " + list);
  }
  if (size < 8 || size > 8192) throw InputError("simulator", "size", "must be 8 .. 8192 px, got " + std::to_string(size));
  if (margin_px < 0 || margin_px > 4096) throw InputError("simulator", "margin_px", "must be 0 .. 4096");
  if (!std::isfinite(pixel_pitch_um) || pixel_pitch_um <= 0)
    throw InputError("simulator", "pixel_pitch_um", "must be a positive number of µm");
  if (!material_override.empty()) (void)merlMaterial(material_override);
  if (object_px != 0) {
    if (object_px < 8 || object_px > 65536)
      throw InputError("simulator", "object_px", "must be 0 (the object is the field) or 8 .. 65536 px, got " + std::to_string(object_px));
    if (preset == "chrome-ball" || preset == "white-target" || preset == "colorchecker" || preset == "slanted-edge")
      throw InputError("simulator", "object_px", "a calibration target (" + preset + ") is one field; objects larger than the field are sample presets");
    if (!std::isfinite(origin_px.x) || !std::isfinite(origin_px.y) || std::abs(origin_px.x) > 1e6 || std::abs(origin_px.y) > 1e6)
      throw InputError("simulator", "origin_px", "the field's origin in the object must be finite (px)");
  }
}

int objectPadPx(int object_px) { return std::max(32, object_px / 8); }

namespace {
Sample makeField(const SampleSpec& spec);

// The last object made (mosaic tiles of one object are made one after the other).
struct ObjectCache {
  std::mutex m;
  std::string key;
  std::shared_ptr<const Sample> obj;
};
ObjectCache& objectCache() {
  static ObjectCache c;
  return c;
}

std::shared_ptr<const Sample> cachedObject(const SampleSpec& spec) {
  char k[512];
  std::snprintf(k, sizeof k, "%s|%llu|%d|%.17g|%s", spec.preset.c_str(), spec.seed, spec.object_px, spec.pixel_pitch_um,
                spec.material_override.c_str());
  ObjectCache& c = objectCache();
  std::lock_guard<std::mutex> lk(c.m);
  if (c.obj && c.key == k) return c.obj;
  c.obj = std::make_shared<const Sample>(makeObject(spec));
  c.key = k;
  return c.obj;
}

// Keys' cubic convolution kernel (a = -0.5): exact at integer offsets (weights 0, 1, 0, 0).
void cubicWeights(double t, double w[4]) {
  auto k = [](double x) {
    x = std::abs(x);
    const double a = -0.5;
    if (x <= 1) return (a + 2) * x * x * x - (a + 3) * x * x + 1;
    if (x < 2) return a * x * x * x - 5 * a * x * x + 8 * a * x - 4 * a;
    return 0.0;
  };
  w[0] = k(t + 1);
  w[1] = k(t);
  w[2] = k(1 - t);
  w[3] = k(2 - t);
}

// The window of the object for `spec` (object_px > 0): heights bicubic, materials nearest, at the
// window's padded pixel (r, c) = object pixel (origin - margin + (c, r)); clamped beyond the object's pad.
Sample windowOfObject(const SampleSpec& spec) {
  const std::shared_ptr<const Sample> obj = cachedObject(spec);
  const int P = obj->spec.margin_px, no = obj->height_um.cols;
  const int n = spec.size + 2 * spec.margin_px;
  const double ux = spec.origin_px.x - spec.margin_px + P, uy = spec.origin_px.y - spec.margin_px + P;  // padded object coords of (0,0)
  const double fx = std::floor(ux), fy = std::floor(uy);
  double wx[4], wy[4];
  cubicWeights(ux - fx, wx);
  cubicWeights(uy - fy, wy);
  const int ix = int(fx), iy = int(fy);
  auto clampi = [no](long v) { return int(std::clamp<long>(v, 0, no - 1)); };
  // Separable: columns first into a (n + 3) x n band of rows, then rows.
  cv::Mat tmp(n + 3, n, CV_64F);
  for (int rr = 0; rr < n + 3; ++rr) {
    const float* src = obj->height_um.ptr<float>(clampi(long(iy) - 1 + rr));
    double* dst = tmp.ptr<double>(rr);
    for (int c = 0; c < n; ++c) {
      const long b = long(ix) + c - 1;
      dst[c] = wx[0] * src[clampi(b)] + wx[1] * src[clampi(b + 1)] + wx[2] * src[clampi(b + 2)] + wx[3] * src[clampi(b + 3)];
    }
  }
  Sample s;
  s.spec = spec;
  s.materials = obj->materials;
  s.height_um.create(n, n, CV_32F);
  s.material_id.create(n, n, CV_8U);
  const int mx = int(std::floor(ux + 0.5)), my = int(std::floor(uy + 0.5));
  for (int r = 0; r < n; ++r) {
    float* h = s.height_um.ptr<float>(r);
    for (int c = 0; c < n; ++c)
      h[c] = float(wy[0] * tmp.at<double>(r, c) + wy[1] * tmp.at<double>(r + 1, c) + wy[2] * tmp.at<double>(r + 2, c) +
                   wy[3] * tmp.at<double>(r + 3, c));
    const uint8_t* srcId = obj->material_id.ptr<uint8_t>(clampi(long(my) + r));
    uint8_t* id = s.material_id.ptr<uint8_t>(r);
    for (int c = 0; c < n; ++c) id[c] = srcId[clampi(long(mx) + c)];
  }
  return s;
}
}  // namespace

Sample makeObject(const SampleSpec& spec) {
  spec.validate();
  if (spec.object_px <= 0) throw InputError("simulator", "object_px", "makeObject needs an object larger than the field (object_px > 0)");
  SampleSpec os = spec;
  os.size = spec.object_px;
  os.margin_px = objectPadPx(spec.object_px);
  os.object_px = 0;
  os.origin_px = {0, 0};
  return makeField(os);
}

Sample makeSample(const SampleSpec& spec) {
  spec.validate();
  if (spec.object_px > 0) return windowOfObject(spec);
  return makeField(spec);
}

namespace {
Sample makeField(const SampleSpec& spec) {
  Sample s;
  s.spec = spec;
  // One stream per preset and seed; the preset name is mixed in so presets never share noise.
  std::seed_seq seq{static_cast<unsigned>(spec.seed & 0xffffffffu), static_cast<unsigned>(spec.seed >> 32),
                    fnv1a(spec.preset)};
  std::mt19937_64 rng(seq);
  const Grid g{spec.size + 2 * spec.margin_px, spec.margin_px, spec.size, spec.pixel_pitch_um};
  const std::string& p = spec.preset;
  if (p == "coin") makeCoin(s, g, rng);
  else if (p == "banknote") makeBanknote(s, g, rng);
  else if (p == "printout") makePrintout(s, g, rng);
  else if (p == "leather") makeLeather(s, g, rng);
  else if (p == "chrome-ball" || p == "white-target" || p == "colorchecker" || p == "slanted-edge") {
    const TargetGrid tg{g.n, g.m, g.size, g.pitch};
    if (p == "chrome-ball") makeChromeBall(s, tg, rng);
    else if (p == "white-target") makeWhiteTarget(s, tg, rng);
    else if (p == "colorchecker") makeColorChecker(s, tg, rng);
    else makeSlantedEdge(s, tg, rng);
  } else makeRoughness(s, g, rng, presetTargetRa_um(p));
  if (!spec.material_override.empty()) {
    s.materials = {merlMaterial(spec.material_override)};
    s.material_id.setTo(0);
  }
  return s;
}
}  // namespace

cv::Mat normalsFromHeight(const cv::Mat& h, double pitch_um) {
  CV_Assert(h.type() == CV_32F);
  const int rows = h.rows, cols = h.cols;
  cv::Mat n(rows, cols, CV_32FC3);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int c0 = std::max(0, c - 1), c1 = std::min(cols - 1, c + 1);
      const int r0 = std::max(0, r - 1), r1 = std::min(rows - 1, r + 1);
      const double dhdx = (h.at<float>(r, c1) - h.at<float>(r, c0)) / ((c1 - c0) * pitch_um);
      // y is up in the image: the row index grows toward -y.
      const double dhdy = (h.at<float>(r0, c) - h.at<float>(r1, c)) / ((r1 - r0) * pitch_um);
      const double len = std::sqrt(dhdx * dhdx + dhdy * dhdy + 1.0);
      n.at<cv::Vec3f>(r, c) = cv::Vec3f(float(-dhdx / len), float(-dhdy / len), float(1.0 / len));
    }
  return n;
}

cv::Mat Sample::normals() const { return normalsFromHeight(height_um, spec.pixel_pitch_um); }

Sample::Stats Sample::stats() const {
  Stats st;
  const cv::Mat f = height_um(field());
  const double mean = cv::mean(f)[0];
  cv::Mat d = f - mean;
  st.ra_um = cv::mean(cv::abs(d))[0];
  st.rq_um = std::sqrt(cv::mean(d.mul(d))[0]);
  cv::minMaxLoc(f, &st.min_um, &st.max_um);
  return st;
}

Json Sample::toJson() const {
  const Stats st = stats();
  Json mats = Json::array();
  for (const auto& m : materials) mats.push_back(m.name);
  Json doc = {{"preset", spec.preset},
          {"seed", spec.seed},
          {"size", spec.size},
          {"pixel_pitch_um", spec.pixel_pitch_um},
          {"Ra_um", st.ra_um},
          {"Rq_um", st.rq_um},
          {"relief_min_um", st.min_um},
          {"relief_max_um", st.max_um},
          {"relief_range_um", st.max_um - st.min_um},
          {"target_Ra_um", presetTargetRa_um(spec.preset)},
          {"materials", mats},
          {"material_override", spec.material_override},
          {"description", presetDescription(spec.preset)}};
  if (spec.object_px > 0) {
    // A window of a larger object (a mosaic's tile): where the field lies in it.
    doc["object_px"] = spec.object_px;
    doc["origin_px"] = {spec.origin_px.x, spec.origin_px.y};
  }
  // The calibration targets' geometry, in field pixels (without the margin).
  if (spec.preset == "chrome-ball") {
    const BallTruth b = chromeBallTruth(spec);
    doc["target"] = {{"kind", "chrome-ball"},
                     {"center_px", {b.cx_px - spec.margin_px, b.cy_px - spec.margin_px}},
                     {"radius_px", b.radius_px},
                     {"radius_um", b.radius_um},
                     {"center_height_um", b.radius_um}};
  } else if (spec.preset == "slanted-edge") {
    doc["target"] = {{"kind", "slanted-edge"}, {"angle_from_vertical_deg", slantedEdgeAngleDeg(spec)}};
  } else if (spec.preset == "colorchecker") {
    Json patches = Json::array();
    for (int i = 0; i < 24; ++i) {
      const cv::Rect r = colorCheckerPatchRect(spec, i);
      patches.push_back({{"index", i + 1}, {"rect_px", {r.x - spec.margin_px, r.y - spec.margin_px, r.width, r.height}}});
    }
    doc["target"] = {{"kind", "colorchecker"}, {"patches", patches}};
  } else if (spec.preset == "white-target") {
    doc["target"] = {{"kind", "white-target"}, {"albedo", 0.8}};
  }
  return doc;
}

}  // namespace md::sim
