#pragma once
// Cast shadows of a height field under one light: the horizon sweep shared by the simulator (soft
// visibility per LED) and the shadow-aware SH normals (a visibility bit per pixel and LED).
// Hand-written: no library in the stack computes shadows on a height field.
#include <algorithm>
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
  std::vector<float> prev(static_cast<size_t>(len), NEG), cur(static_cast<size_t>(len), NEG);
  for (int li = 0; li < nLines; ++li) {
    const int line = sgn > 0 ? nLines - 1 - li : li;  // the line nearest the light first
    for (int j = 0; j < len; ++j) {
      const int r = alongCols ? j : line, c = alongCols ? line : j;
      const float h = height_um.at<float>(r, c);
      float M = NEG;
      double rise = 0.0;
      if (li > 0) {
        const double q = j + off;
        const int q0 = static_cast<int>(std::floor(q));
        const double f = q - q0;
        const float a = (q0 >= 0 && q0 < len) ? prev[static_cast<size_t>(q0)] : NEG;
        const float b = (q0 + 1 >= 0 && q0 + 1 < len) ? prev[static_cast<size_t>(q0 + 1)] : NEG;
        float w = NEG;
        if (a != NEG && b != NEG) w = static_cast<float>(a + (b - a) * f);
        else if (a != NEG && f < 0.5) w = a;
        else if (b != NEG && f >= 0.5) w = b;
        if (w != NEG) {
          rise = stepUm * tan_elevation(r, c);
          M = static_cast<float>(w - rise);
        }
      }
      visit(r, c, h, M, rise);
      cur[static_cast<size_t>(j)] = std::max(h, M);
    }
    std::swap(prev, cur);
  }
  return true;
}

}  // namespace md
