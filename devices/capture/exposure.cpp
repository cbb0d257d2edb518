#include "devices/capture/exposure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/util/error.hpp"

namespace md::capture {

void AdaptiveExposureOptions::validate() const {
  auto need = [](bool ok, const char* field, const char* why) {
    if (!ok) throw InputError("adaptive exposure", field, why);
  };
  need(clip_fraction > 0 && clip_fraction < 0.5, "clip_fraction", "must be in (0, 0.5)");
  need(headroom > 0.1 && headroom < 1.0, "headroom", "must be in (0.1, 1)");
  need(dark_quantile > 0 && dark_quantile < 1, "dark_quantile", "must be in (0, 1)");
  need(target_snr > 0 && target_snr < 1e4, "target_snr", "must be in (0, 10000)");
  need(step_ratio >= 1.5 && step_ratio <= 64, "step_ratio", "must be in [1.5, 64]");
  need(max_exposures >= 1 && max_exposures <= 12, "max_exposures", "must be 1..12");
  need(max_exposure_us >= 1 && std::isfinite(max_exposure_us), "max_exposure_us", "must be at least 1 us");
  need(max_previews >= 1 && max_previews <= 20, "max_previews", "must be 1..20");
}

Json AdaptiveExposureOptions::toJson() const {
  return {{"enabled", enabled},       {"clip_fraction", clip_fraction}, {"headroom", headroom},
          {"dark_quantile", dark_quantile}, {"target_snr", target_snr}, {"step_ratio", step_ratio},
          {"max_exposures", max_exposures}, {"max_exposure_us", max_exposure_us}, {"max_previews", max_previews}};
}

Json Metering::toJson() const {
  return {{"exposure_us", exposure_us}, {"clipped_fraction", clipped_fraction}, {"high_dn", high_dn},
          {"dark_rate_dn_per_s", dark_rate_dn_per_s}, {"lit_pixels", lit_pixels}};
}

namespace {
// The q-quantile of a histogram of integer codes.
double quantile(const std::vector<int>& hist, long long n, double q) {
  if (n <= 0) return 0;
  const long long target = std::clamp<long long>(static_cast<long long>(std::ceil(q * double(n))), 1, n);
  long long acc = 0;
  for (size_t v = 0; v < hist.size(); ++v) {
    acc += hist[v];
    if (acc >= target) return double(v);
  }
  return double(hist.size() - 1);
}
}  // namespace

Metering meterFrame(const cv::Mat& raw, double exposure_us, const cv::Rect& roiIn, const AdaptiveExposureOptions& o,
                    const SensorLimits& s) {
  if (raw.empty()) throw InputError("adaptive exposure", "frame", "empty preview frame");
  const cv::Rect all(0, 0, raw.cols, raw.rows);
  const cv::Rect roi = roiIn.area() > 0 ? (roiIn & all) : all;
  if (roi.area() <= 0) throw InputError("adaptive exposure", "roi", "the region of interest lies outside the frame");
  cv::Mat m16;
  if (raw.depth() == CV_16U) m16 = raw(roi);
  else raw(roi).convertTo(m16, CV_16U);
  const int ch = m16.channels();
  const int codes = static_cast<int>(s.full_scale_dn) + 1;
  std::vector<int> hist(static_cast<size_t>(codes), 0);
  const double satLevel = 0.98 * s.full_scale_dn;
  const double litLevel = 5.0 * s.read_noise_dn;
  long long clipped = 0, n = 0;
  std::vector<int> litHist(static_cast<size_t>(codes), 0);
  long long lit = 0;
  for (int r = 0; r < m16.rows; ++r) {
    const std::uint16_t* p = m16.ptr<std::uint16_t>(r);
    for (int c = 0; c < m16.cols; ++c) {
      int hi = 0;
      bool sat = false;
      for (int k = 0; k < ch; ++k) {
        const int v = p[c * ch + k];
        sat |= v >= satLevel;
        hi = std::max(hi, v);
      }
      const int sig = std::clamp(static_cast<int>(std::lround(hi - s.black_level_dn)), 0, codes - 1);
      ++hist[static_cast<size_t>(sig)];
      ++n;
      if (sat) ++clipped;
      if (sig > litLevel) {
        ++litHist[static_cast<size_t>(sig)];
        ++lit;
      }
    }
  }
  Metering mt;
  mt.exposure_us = exposure_us;
  mt.clipped_fraction = double(clipped) / double(std::max<long long>(1, n));
  mt.high_dn = quantile(hist, n, 1.0);  // the brightest pixel: highlights carry the specular lobe
  mt.lit_pixels = static_cast<int>(lit);
  mt.dark_rate_dn_per_s = lit > 0 ? quantile(litHist, lit, o.dark_quantile) / (exposure_us * 1e-6) : 0.0;
  return mt;
}

double nextPreviewExposure(const Metering& m, const AdaptiveExposureOptions& o, const SensorLimits& s) {
  const double lo = s.min_exposure_us, hi = std::min(s.max_exposure_us, o.max_exposure_us);
  if (m.clipped_fraction > 0 && m.exposure_us > lo * 1.0001) return std::max(lo, m.exposure_us / o.step_ratio);
  const double range = s.full_scale_dn - s.black_level_dn;
  // Too little signal to scale from (under 2 % of the range): a longer preview.
  if (m.high_dn < 0.02 * range && m.exposure_us < hi * 0.9999) return std::min(hi, m.exposure_us * o.step_ratio);
  return 0;
}

std::vector<double> chooseBracket(const Metering& m, const AdaptiveExposureOptions& o, const SensorLimits& s) {
  const double lo = std::max(1.0, s.min_exposure_us), hi = std::max(lo, std::min(s.max_exposure_us, o.max_exposure_us));
  const double range = s.full_scale_dn - s.black_level_dn;
  // Shortest: the brightest pixel of an unclipped preview at `headroom` of the range (linear sensor).
  double shortest = m.high_dn > 0 ? m.exposure_us * o.headroom * range / m.high_dn : hi;
  if (m.clipped_fraction > o.clip_fraction) shortest = std::min(shortest, m.exposure_us);  // still clipping at the limit
  shortest = std::clamp(shortest, lo, hi);
  // Longest: electrons e at the dim lit parts with e / sqrt(e + (read * gain)^2) = target SNR.
  double longest = shortest;
  if (m.dark_rate_dn_per_s > 0) {
    const double snr2 = o.target_snr * o.target_snr;
    const double r_e = s.read_noise_dn * s.gain_e_per_dn;
    const double e = 0.5 * (snr2 + std::sqrt(snr2 * snr2 + 4.0 * snr2 * r_e * r_e));
    longest = e / s.gain_e_per_dn / m.dark_rate_dn_per_s * 1e6;
  }
  const double capRatio = std::pow(o.step_ratio, o.max_exposures - 1);
  longest = std::clamp(longest, shortest, std::min(hi, shortest * capRatio));
  const double span = longest / shortest;
  int count = 1;
  if (span > 1.0001) count = 1 + static_cast<int>(std::ceil(std::log(span) / std::log(o.step_ratio) - 1e-9));
  count = std::clamp(count, 1, o.max_exposures);
  std::vector<double> out;
  for (int i = 0; i < count; ++i) {
    const double t = count == 1 ? shortest : shortest * std::pow(span, double(i) / double(count - 1));
    const double us = std::clamp(std::round(t), lo, hi);
    if (out.empty() || us > out.back()) out.push_back(us);
  }
  return out;
}

}  // namespace md::capture
