#include "core/rig/led_visibility.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "core/rig/cast_shadows.hpp"
#include "core/util/error.hpp"

namespace md {

LedVisibility ledVisibility(const Rig& rig, const cv::Mat& height_um, double tol_um, double elevation_margin_deg) {
  if (height_um.empty() || height_um.type() != CV_32FC1)
    throw InputError("LED visibility", "height_um", "expected a CV_32FC1 height map");
  LedVisibility v;
  v.size = height_um.size();
  v.leds = static_cast<int>(rig.lights.size());
  v.words = (v.leds + 63) / 64;
  const int R = v.size.height, C = v.size.width;
  v.bits.assign(static_cast<size_t>(R) * static_cast<size_t>(C) * static_cast<size_t>(v.words), 0);
  const double pitch = rig.camera.pixel_pitch_um;
  const bool directional = rig.light_model == LightModel::Directional;
  const double margin = elevation_margin_deg * 3.14159265358979323846 / 180.0;
  if (!(margin >= 0 && margin < 1.5)) throw InputError("LED visibility", "elevation_margin_deg", "must be in [0, 85] degrees");
  auto lowered = [margin](double tanE) { return margin == 0 ? tanE : std::tan(std::atan(tanE) - margin); };
  // Threads over 64-LED groups: each thread owns whole words of the bit array (no shared writes).
  cv::parallel_for_(cv::Range(0, v.words), [&](const cv::Range& wr) {
    for (int k = wr.start * 64; k < std::min(v.leds, wr.end * 64); ++k) {
      const Light& L = rig.lights[static_cast<size_t>(k)];
      const Eigen::Vector3d P = directional ? L.direction.normalized() : L.position_mm;
      const double hl = std::hypot(P.x(), P.y());
      const size_t word = static_cast<size_t>(k >> 6);
      const uint64_t bit = uint64_t(1) << (k & 63);
      auto setVisible = [&](int r, int c) {
        v.bits[(static_cast<size_t>(r) * static_cast<size_t>(C) + static_cast<size_t>(c)) * static_cast<size_t>(v.words) + word] |= bit;
      };
      if (margin > 0 && std::atan2(P.z(), hl) <= margin) continue;  // below the margin: never clear of it
      if (hl < 1e-9 || (P.z() <= 0 && directional)) {
        for (int r = 0; r < R; ++r)
          for (int c = 0; c < C; ++c) setVisible(r, c);
        continue;
      }
      auto tanElevation = [&](int r, int c) {
        if (directional) return lowered(P.z() / hl);
        const Eigen::Vector3d x = rig.pixelPosition_mm(c, r, height_um.at<float>(r, c));
        return lowered((P.z() - x.z()) / std::max(1e-9, std::hypot(P.x() - x.x(), P.y() - x.y())));
      };
      sweepCastShadows(height_um, pitch, P.x(), P.y(), tanElevation, [&](int r, int c, float h, float M, double) {
        if (double(h) >= double(M) - tol_um) setVisible(r, c);
      });
    }
  });
  return v;
}

}  // namespace md
