#pragma once
// Cast shadows of a height field under one light: the horizon sweep shared by the simulator (soft
// visibility per LED) and the shadow-aware SH normals (a visibility bit per pixel and LED).
// Hand-written: no library in the stack computes shadows on a height field.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

namespace md {

// Sweeps the relief away from a light whose horizontal direction from the field is (toward_x,
// toward_y) in stage axes (x right, y up; pixel rows run down). For every pixel (r, c) it calls
//   visit(r, c, h_um, occluder_um, rise_um)
// where occluder_um is the highest point of the relief on the ray from the pixel toward the light,
// lowered along that ray to the pixel (−infinity when the ray leaves the field unobstructed), and
// rise_um the ray's rise over one sweep step. The pixel is shadowed when occluder_um > h_um.
// tan_elevation(r, c) gives the tangent of the light's elevation seen from the pixel (constant for a
// directional light). Cost: one pass over the field; lines are processed from the light's side and
// the previous line is interpolated linearly. A light straight above (no horizontal direction) casts
// no shadows: the caller handles it (the function then visits nothing and returns false).
template <class TanElevation, class Visit>
bool sweepCastShadows(const cv::Mat& height_um, double pitch_um, double toward_x, double toward_y,
                      TanElevation&& tan_elevation, Visit&& visit);

// The same sweep for N elevations of the same light direction at once (N "lanes"; e.g. the LED's
// own elevation and that elevation lowered by a margin, for LedVisibility's two maps): one pass
// over the relief instead of N. tan_elevation(r, c) returns std::array<double, N>, and
//   visit(r, c, h_um, const std::array<float, N>& occluder_um, const std::array<double, N>& rise_um)
// Lane k computes exactly what sweepCastShadows computes for lane k's elevation alone.
template <int N, class TanElevation, class Visit>
bool sweepCastShadowsLanes(const cv::Mat& height_um, double pitch_um, double toward_x, double toward_y,
                           TanElevation&& tan_elevation, Visit&& visit) {
  const double hl = std::hypot(toward_x, toward_y);
  if (hl < 1e-9) return false;
  const int R = height_um.rows, C = height_um.cols;
  const double dcol = toward_x / hl, drow = -toward_y / hl;
  const float NEG = -std::numeric_limits<float>::infinity();
  // M(p) = max over the ray toward the light of (h(q) − dist·tan) satisfies
  // M(p) = max(h, M)(p + step) − |step|·tan, with the step along the dominant axis.
  const bool alongCols = std::abs(dcol) >= std::abs(drow);
  const int nLines = alongCols ? C : R, len = alongCols ? R : C;
  const double off = alongCols ? drow / std::abs(dcol) : dcol / std::abs(drow);  // offset per step
  const int sgn = alongCols ? (dcol > 0 ? 1 : -1) : (drow > 0 ? 1 : -1);
  const double stepUm = std::sqrt(1.0 + off * off) * pitch_um;
  // The previous line's value of every lane, lane-interleaved: index j * N + k.
  std::vector<float> prev(static_cast<size_t>(len) * N, NEG), cur(static_cast<size_t>(len) * N, NEG);
  std::array<float, N> M;
  std::array<double, N> rise;
  for (int li = 0; li < nLines; ++li) {
    const int line = sgn > 0 ? nLines - 1 - li : li;  // the line nearest the light first
    for (int j = 0; j < len; ++j) {
      const int r = alongCols ? j : line, c = alongCols ? line : j;
      const float h = height_um.at<float>(r, c);
      M.fill(NEG);
      rise.fill(0.0);
      if (li > 0) {
        const double q = j + off;
        const int q0 = static_cast<int>(std::floor(q));
        const double f = q - q0;
        const bool in0 = q0 >= 0 && q0 < len, in1 = q0 + 1 >= 0 && q0 + 1 < len;
        bool any = false;
        std::array<float, N> w;
        for (int k = 0; k < N; ++k) {
          const float a = in0 ? prev[static_cast<size_t>(q0) * N + k] : NEG;
          const float b = in1 ? prev[static_cast<size_t>(q0 + 1) * N + k] : NEG;
          w[k] = NEG;
          if (a != NEG && b != NEG) w[k] = static_cast<float>(a + (b - a) * f);
          else if (a != NEG && f < 0.5) w[k] = a;
          else if (b != NEG && f >= 0.5) w[k] = b;
          any = any || w[k] != NEG;
        }
        if (any) {
          const std::array<double, N> t = tan_elevation(r, c);
          for (int k = 0; k < N; ++k)
            if (w[k] != NEG) {
              rise[k] = stepUm * t[k];
              M[k] = static_cast<float>(w[k] - rise[k]);
            }
        }
      }
      visit(r, c, h, M, rise);
      for (int k = 0; k < N; ++k) cur[static_cast<size_t>(j) * N + k] = std::max(h, M[k]);
    }
    std::swap(prev, cur);
  }
  return true;
}

template <class TanElevation, class Visit>
bool sweepCastShadows(const cv::Mat& height_um, double pitch_um, double toward_x, double toward_y,
                      TanElevation&& tan_elevation, Visit&& visit) {
  return sweepCastShadowsLanes<1>(
      height_um, pitch_um, toward_x, toward_y, [&](int r, int c) { return std::array<double, 1>{tan_elevation(r, c)}; },
      [&](int r, int c, float h, const std::array<float, 1>& M, const std::array<double, 1>& rise) {
        visit(r, c, h, M[0], rise[0]);
      });
}

}  // namespace md
