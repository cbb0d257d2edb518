#include "core/rig/led_visibility.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <vector>
#include <opencv2/core.hpp>

#include "core/rig/cast_shadows.hpp"
#include "core/util/error.hpp"

namespace md {

namespace {

LedVisibility emptyMap(const Rig& rig, const cv::Mat& height_um) {
  LedVisibility v;
  v.size = height_um.size();
  v.leds = static_cast<int>(rig.lights.size());
  v.words = (v.leds + 63) / 64;
  v.bits.assign(static_cast<size_t>(v.size.height) * static_cast<size_t>(v.size.width) * static_cast<size_t>(v.words), 0);
  return v;
}

// Fills `maps[0]` with the LEDs that light each pixel and, when `margin_rad` > 0, `maps[1]` with those
// that stand at least `margin_rad` above its horizon (LEDs lower than the margin at the field's centre
// are never set there). One sweep per LED serves both maps (sweepCastShadowsLanes).
void fillVisibility(const Rig& rig, const cv::Mat& height_um, double tol_um, double margin_rad, LedVisibility* maps) {
  const int nMaps = margin_rad > 0 ? 2 : 1;
  const int R = height_um.rows, C = height_um.cols, words = maps[0].words, leds = maps[0].leds;
  const double pitch = rig.camera.pixel_pitch_um;
  const bool directional = rig.light_model == LightModel::Directional;
  // tan(e - margin) = (tan e - tan margin) / (1 + tan e tan margin): no trigonometry per pixel.
  const double tanMargin = std::tan(margin_rad);
  auto lowered = [tanMargin](double t) {
    const double d = 1 + t * tanMargin;
    return d > 1e-12 ? (t - tanMargin) / d : -1e12;  // an elevation below -90 + margin: never clear
  };
  // The relief's steepest rise between neighbouring pixels, per pitch, along rows (x) and columns
  // (y), and its highest point: an LED above every slope casts no shadow (below). A relief with a
  // non-finite height gets no such shortcut.
  double slopeX = std::numeric_limits<double>::infinity(), slopeY = slopeX, hMax = slopeX;
  if (cv::checkRange(height_um)) {
    auto steepest = [&](const cv::Mat& a, const cv::Mat& b) {
      if (a.empty()) return 0.0;
      cv::Mat d;
      cv::absdiff(a, b, d);
      double hi = 0;
      cv::minMaxLoc(d, nullptr, &hi);
      return hi / pitch;
    };
    slopeX = C > 1 ? steepest(height_um.colRange(1, C), height_um.colRange(0, C - 1)) : 0.0;
    slopeY = R > 1 ? steepest(height_um.rowRange(1, R), height_um.rowRange(0, R - 1)) : 0.0;
    cv::minMaxLoc(height_um, nullptr, &hMax);
  }
  // Tasks of 16 LEDs (a quarter of a 64-LED word): the LEDs are numbered ring by ring from the
  // zenith, so the low, swept ones crowd into the last words, and whole words balanced badly over
  // the threads. Each task writes its LEDs' bits into its own 16-bit plane per map (contiguous, one
  // pixel after another) and ORs them into the shared words under that word's lock at its end. The
  // LEDs that light every pixel are gathered per word and set in one pass after all tasks.
  constexpr int kTaskLeds = 16;
  const int tasks = (leds + kTaskLeds - 1) / kTaskLeds;
  const size_t pixels = static_cast<size_t>(R) * static_cast<size_t>(C);
  std::vector<std::atomic<uint64_t>> allLit(static_cast<size_t>(words) * 2);
  for (auto& a : allLit) a = 0;
  std::vector<std::mutex> wordLock(static_cast<size_t>(words));
  std::atomic<int> swept{0};
  cv::parallel_for_(cv::Range(0, tasks), [&](const cv::Range& tr) {
    std::vector<uint16_t> plane[2];
    for (int task = tr.start; task < tr.end; ++task) {
      const int first = task * kTaskLeds, last = std::min(leds, first + kTaskLeds);
      const size_t word = static_cast<size_t>(first >> 6);
      const int shift = first & 63;
      bool planeUsed = false;
      for (int k = first; k < last; ++k) {
        const Light& L = rig.lights[static_cast<size_t>(k)];
        const Eigen::Vector3d P = directional ? L.direction.normalized() : L.position_mm;
        const double hl = std::hypot(P.x(), P.y());
        const uint64_t bit = uint64_t(1) << (k & 63);
        const uint16_t tbit = static_cast<uint16_t>(1u << (k - first));
        // Whether the LED can clear the margin at all (judged at the field's centre).
        const bool withClear = nMaps == 2 && std::atan2(P.z(), hl) > margin_rad;
        if (hl < 1e-9 || (P.z() <= 0 && directional)) {
          allLit[word * 2] |= bit;
          if (withClear) allLit[word * 2 + 1] |= bit;
          continue;
        }
        // No shadow anywhere when the LED's lowest elevation over the field is steeper than every
        // rise the sweep can meet in one step. The sweep's step goes one pixel along the dominant
        // axis and `off` along the other, where it interpolates two neighbours (one at the field's
        // edge: the nearer), so one step rises at most (sD + sO min(1, 2 |off|)) pitch over a length
        // of sqrt(1 + off^2) pitch; by induction over the steps the occluder then never exceeds the
        // pixel's own height. Exact, not an approximation: the sweep would find every pixel lit.
        bool litAll = false, clearAll = false;
        {
          const double dcol = P.x() / hl, drow = -P.y() / hl;
          const bool alongCols = std::abs(dcol) >= std::abs(drow);
          const double off = alongCols ? drow / std::abs(dcol) : dcol / std::abs(drow);
          const double sD = alongCols ? slopeX : slopeY, sO = alongCols ? slopeY : slopeX;
          const double rise = (sD + sO * std::min(1.0, 2 * std::abs(off))) / std::sqrt(1 + off * off);
          double tanMin = P.z() / hl;
          if (!directional) {  // the farthest point of the field (a corner) at the relief's top
            double far = 0;
            for (int cc : {0, C - 1})
              for (int rr : {0, R - 1}) {
                const Eigen::Vector3d x = rig.pixelPosition_mm(cc, rr);
                far = std::max(far, std::hypot(P.x() - x.x(), P.y() - x.y()));
              }
            tanMin = (P.z() - hMax * 1e-3) / std::max(1e-9, far);
          }
          const double slack = 1e-9 + 1e-6 * rise;
          litAll = std::isfinite(rise) && tanMin > rise + slack;
          clearAll = withClear && litAll && lowered(tanMin) > rise + slack;
        }
        if (litAll) allLit[word * 2] |= bit;
        if (clearAll) allLit[word * 2 + 1] |= bit;
        const bool sweepLit = !litAll, sweepClear = withClear && !clearAll;
        if (!sweepLit && !sweepClear) continue;
        ++swept;
        if (!planeUsed) {
          for (int m = 0; m < nMaps; ++m) plane[m].assign(pixels, 0);
          planeUsed = true;
        }
        auto tanElevation = [&](int r, int c) {
          if (directional) return P.z() / hl;
          const Eigen::Vector3d x = rig.pixelPosition_mm(c, r, height_um.at<float>(r, c));
          const double dx = P.x() - x.x(), dy = P.y() - x.y();
          return (P.z() - x.z()) / std::max(1e-9, std::sqrt(dx * dx + dy * dy));
        };
        auto at = [&](int r, int c) { return static_cast<size_t>(r) * static_cast<size_t>(C) + static_cast<size_t>(c); };
        if (sweepLit && sweepClear) {
          sweepCastShadowsLanes<2>(
              height_um, pitch, P.x(), P.y(),
              [&](int r, int c) {
                const double t = tanElevation(r, c);
                return std::array<double, 2>{t, lowered(t)};
              },
              [&](int r, int c, float h, const std::array<float, 2>& M, const std::array<double, 2>&) {
                const size_t i = at(r, c);
                if (double(h) >= double(M[0]) - tol_um) plane[0][i] |= tbit;
                if (double(h) >= double(M[1]) - tol_um) plane[1][i] |= tbit;
              });
        } else {
          const int m = sweepLit ? 0 : 1;
          sweepCastShadows(
              height_um, pitch, P.x(), P.y(), [&](int r, int c) { return m == 0 ? tanElevation(r, c) : lowered(tanElevation(r, c)); },
              [&](int r, int c, float h, float M, double) {
                if (double(h) >= double(M) - tol_um) plane[m][at(r, c)] |= tbit;
              });
        }
      }
      if (!planeUsed) continue;
      const std::lock_guard<std::mutex> lock(wordLock[word]);
      for (int m = 0; m < nMaps; ++m) {
        uint64_t* bits = maps[m].bits.data() + word;
        const uint16_t* pl = plane[m].data();
        for (size_t i = 0; i < pixels; ++i) bits[i * static_cast<size_t>(words)] |= uint64_t(pl[i]) << shift;
      }
    }
  });
  // The LEDs that light every pixel, one pass over the maps.
  cv::parallel_for_(cv::Range(0, R), [&](const cv::Range& rr) {
    for (int m = 0; m < nMaps; ++m)
      for (int w = 0; w < words; ++w) {
        const uint64_t mask = allLit[static_cast<size_t>(w) * 2 + static_cast<size_t>(m)];
        if (mask == 0) continue;
        uint64_t* bits = maps[m].bits.data() + static_cast<size_t>(w);
        for (size_t i = static_cast<size_t>(rr.start) * C; i < static_cast<size_t>(rr.end) * C; ++i) bits[i * static_cast<size_t>(words)] |= mask;
      }
  });
  for (int m = 0; m < nMaps; ++m) maps[m].swept = swept;
}

void checkInputs(const cv::Mat& height_um, double elevation_margin_deg) {
  if (height_um.empty() || height_um.type() != CV_32FC1)
    throw InputError("LED visibility", "height_um", "expected a CV_32FC1 height map");
  if (!(elevation_margin_deg >= 0 && elevation_margin_deg < 1.5 * 180.0 / 3.14159265358979323846))
    throw InputError("LED visibility", "elevation_margin_deg", "must be in [0, 85] degrees");
}

}  // namespace

LedVisibility ledVisibility(const Rig& rig, const cv::Mat& height_um, double tol_um, double elevation_margin_deg) {
  checkInputs(height_um, elevation_margin_deg);
  if (elevation_margin_deg == 0) {
    LedVisibility v = emptyMap(rig, height_um);
    fillVisibility(rig, height_um, tol_um, 0.0, &v);
    return v;
  }
  LedVisibilityMaps both = ledVisibilityMaps(rig, height_um, tol_um, elevation_margin_deg);
  return std::move(both.clear);
}

LedVisibilityMaps ledVisibilityMaps(const Rig& rig, const cv::Mat& height_um, double tol_um, double elevation_margin_deg) {
  checkInputs(height_um, elevation_margin_deg);
  LedVisibility maps[2] = {emptyMap(rig, height_um), LedVisibility{}};
  if (elevation_margin_deg > 0) maps[1] = emptyMap(rig, height_um);
  fillVisibility(rig, height_um, tol_um, elevation_margin_deg * 3.14159265358979323846 / 180.0, maps);
  return {std::move(maps[0]), std::move(maps[1])};
}

}  // namespace md
