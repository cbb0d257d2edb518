#include "core/hdr/hdr_merge.hpp"

#include <array>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <numeric>
#include <opencv2/core/utility.hpp>
#include <sstream>

#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::hdr {

namespace {
constexpr size_t kMaxBracket = 32;  // exposures in one bracket at most

// The per-exposure loops of the merge over one chunk of elements, as functions of their own so that
// every pointer is a __restrict parameter and every constant a value (captured by reference in a
// lambda, a float constant may alias the float arrays and its loads stay in the loop, which then
// does not vectorise). The dark offset is a functor, so that each loop is compiled once with and
// once without a dark frame and has no test inside.
struct DarkFrame {
  const float* d;
  float operator()(size_t j) const { return d[j]; }
};
struct BlackLevel {
  float black;
  float operator()(size_t) const { return black; }
};
struct ChunkConstants {
  float invt, t, t2;  // 1/t, t and t^2 of the exposure (s)
  float sat, min_signal, inv_gain, var_floor;
};

// The longest valid exposure's estimate x0, the count of valid exposures nv and the fallback fb;
// returns the largest raw value.
template <class Dark>
int firstPass(const uint16_t* __restrict r, Dark dark, size_t m, const ChunkConstants c, bool first, float* __restrict x0,
              int* __restrict nv, float* __restrict fb) {
  int rm = 0;
  const float it = c.invt, sat = c.sat, minS = c.min_signal;
  if (first) {
    for (size_t j = 0; j < m; ++j) {
      rm = std::max(rm, int(r[j]));
      const float rv = float(r[j]);
      const float sg = rv - dark(j);
      const bool ok = (rv < sat) & (sg >= minS);
      x0[j] = ok ? sg * it : 0.0f;
      nv[j] = int(ok);
      fb[j] = std::max(sg, 0.0f) * it;  // the shortest exposure's value, for when all are saturated
    }
  } else {
    for (size_t j = 0; j < m; ++j) {
      rm = std::max(rm, int(r[j]));
      const float rv = float(r[j]);
      const float sg = rv - dark(j);
      const bool unsat = rv < sat;
      const bool ok = unsat & (sg >= minS);
      x0[j] = ok ? sg * it : x0[j];
      nv[j] += int(ok);
      // The fallback: the longest unsaturated exposure, else the shortest one (a lower bound).
      fb[j] = unsat ? std::max(sg, 0.0f) * it : fb[j];
    }
  }
  return rm;
}

// The inverse-variance weights with the signal predicted from x0, summed into sw and swx.
template <class Dark>
void weightPass(const uint16_t* __restrict r, Dark dark, size_t m, const ChunkConstants c, bool first, const float* __restrict x0,
                float* __restrict sw, float* __restrict swx) {
  const float it = c.invt, tk = c.t, tk2 = c.t2, sat = c.sat, minS = c.min_signal, invGain = c.inv_gain, varFloor = c.var_floor;
  if (first) {  // the sums start at 0
    for (size_t j = 0; j < m; ++j) {
      sw[j] = 0.0f;
      swx[j] = 0.0f;
    }
  }
  for (size_t j = 0; j < m; ++j) {
    const float rv = float(r[j]);
    const float sg = rv - dark(j);
    const bool ok = (rv < sat) & (sg >= minS);
    const float var = std::max(x0[j] * tk, 0.0f) * invGain + varFloor;
    const float q = tk2 / var;
    const float wk = ok ? q : 0.0f;
    sw[j] += wk;
    swx[j] += wk * (sg * it);
  }
}

// The weighted mean (or the fallback) into out, the per-position extremes of the valid values
// (hi: largest; lo: smallest positive) and, per pixel, the smallest count over its channels.
// Returns the number of pixels without a valid exposure.
size_t finishChunk(size_t mp, size_t ch, const float* __restrict sw, const float* __restrict swx, const int* __restrict nv,
                   const float* __restrict fb, float* __restrict out, float* __restrict hi, float* __restrict lo,
                   uint8_t* __restrict valid) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const size_t m = mp * ch;
  for (size_t j = 0; j < m; ++j) {
    const float q = swx[j] / sw[j];
    const bool any = nv[j] > 0;
    const float value = any ? q : fb[j];
    out[j] = value;
    hi[j] = std::max(hi[j], any ? value : 0.0f);
    lo[j] = std::min(lo[j], (any & (value > 0.0f)) ? value : kInf);
  }
  size_t invalid = 0;
  if (ch == 3) {
    for (size_t p = 0; p < mp; ++p) {
      const int v = std::min(nv[3 * p], std::min(nv[3 * p + 1], nv[3 * p + 2]));
      valid[p] = uint8_t(v);
      invalid += size_t(v == 0);
    }
  } else {
    for (size_t p = 0; p < mp; ++p) {
      valid[p] = uint8_t(nv[p]);
      invalid += size_t(nv[p] == 0);
    }
  }
  return invalid;
}

// The exposure check's sums for the elements [i0, i1) of a pair of raw frames (constant black
// level): the elements whose four neighbours' sum is well exposed in both frames (>= loLimit in the
// short one, <= hiLimit in the long one) and which are unsaturated in both. Blocks of at most 2^15
// elements are summed in 32-bit integers (the widest vectors; 2^15 x 65535 < 2^31), then added to
// the 64-bit totals: exact.
void pairSums(const uint16_t* __restrict lo, const uint16_t* __restrict hi, size_t i0, size_t i1, size_t st, size_t rs, int loLimit,
              int hiLimit, int sat, long long& sumLo, long long& sumHi, long long& used) {
  constexpr size_t kBlock = size_t(1) << 15;
  for (size_t b0 = i0; b0 < i1; b0 += kBlock) {
    const size_t b1 = std::min(i1, b0 + kBlock);
    int aLo = 0, aHi = 0, n = 0;
    for (size_t i = b0; i < b1; ++i) {
      const int nlo = int(lo[i - st]) + int(lo[i + st]) + int(lo[i - rs]) + int(lo[i + rs]);
      const int nhi = int(hi[i - st]) + int(hi[i + st]) + int(hi[i - rs]) + int(hi[i + rs]);
      // Also the pixel itself unsaturated in both (clipped values are not measurements).
      const int use = int(nlo >= loLimit) & int(nhi <= hiLimit) & int(lo[i] < sat) & int(hi[i] < sat);
      aLo += use * int(lo[i]);
      aHi += use * int(hi[i]);
      n += use;
    }
    sumLo += aLo;
    sumHi += aHi;
    used += n;
  }
}

}  // namespace

namespace {

std::string fmt(double v, int prec = 4) {
  std::ostringstream s;
  s << std::setprecision(prec) << v;
  return s.str();
}

std::string where(const MergeOptions& opt) { return opt.condition.empty() ? std::string("HDR merge") : "condition " + opt.condition; }

}  // namespace

void SensorModel::validate() const {
  if (bit_depth < 8 || bit_depth > 16)
    throw InputError("sensor", "bit_depth", "must be 8..16, got " + std::to_string(bit_depth));
  if (!(gain_e_per_dn > 0) || !std::isfinite(gain_e_per_dn))
    throw InputError("sensor", "gain_e_per_dn", "must be a positive number, got " + fmt(gain_e_per_dn));
  if (!(read_noise_dn >= 0) || !std::isfinite(read_noise_dn))
    throw InputError("sensor", "read_noise_dn", "must be >= 0, got " + fmt(read_noise_dn));
  if (!(black_level_dn >= 0) || !(black_level_dn < full_well_dn()))
    throw InputError("sensor", "black_level_dn", "must be in [0, full scale), got " + fmt(black_level_dn));
}

void MergeOptions::validate() const {
  sensor.validate();
  if (!(saturation_fraction > 0 && saturation_fraction <= 1))
    throw InputError("merge options", "saturation_fraction", "must be in (0, 1], got " + fmt(saturation_fraction));
  if (!(min_signal_dn >= 0) || !std::isfinite(min_signal_dn))
    throw InputError("merge options", "min_signal_dn", "must be >= 0, got " + fmt(min_signal_dn));
  if (!(exposure_tolerance > 0 && exposure_tolerance < 1))
    throw InputError("merge options", "exposure_tolerance", "must be in (0, 1), got " + fmt(exposure_tolerance));
  if (exposure_check_min_pixels < 1)
    throw InputError("merge options", "exposure_check_min_pixels", "must be >= 1");
}

MergeResult mergeBracketWithDarks(const std::vector<cv::Mat>& frames16, const std::vector<double>& exposures_us,
                                  const MergeOptions& opt, const std::vector<cv::Mat>& darks32) {
  MergeResult res;
  mergeBracketInto(frames16, exposures_us, opt, darks32, res);
  return res;
}

void mergeBracketInto(const std::vector<cv::Mat>& frames16, const std::vector<double>& exposures_us, const MergeOptions& opt,
                      const std::vector<cv::Mat>& darks32, MergeResult& res) {
  opt.validate();
  const std::string w = where(opt);
  if (frames16.empty()) throw InputError(w, "frames", "no frames to merge");
  if (frames16.size() != exposures_us.size())
    throw InputError(w, "exposures_us",
                     std::to_string(frames16.size()) + " frames but " + std::to_string(exposures_us.size()) + " exposures");
  if (frames16.size() > 255) throw InputError(w, "frames", "more than 255 exposures in one bracket");
  if (!darks32.empty() && darks32.size() != frames16.size())
    throw InputError(w, "dark", std::to_string(darks32.size()) + " dark frames for " + std::to_string(frames16.size()) + " exposures");
  const cv::Size size = frames16[0].size();
  const int nch = frames16[0].channels();
  for (size_t i = 0; i < frames16.size(); ++i) {
    const cv::Mat& f = frames16[i];
    if (f.empty()) throw InputError(w, "frame " + std::to_string(i), "empty frame");
    if (f.depth() != CV_16U || (f.channels() != 1 && f.channels() != 3))
      throw InputError(w, "frame " + std::to_string(i), "a raw frame must be 16-bit mono or RGB");
    if (f.size() != size || f.channels() != nch)
      throw InputError(w, "frame " + std::to_string(i),
                       "frame is " + std::to_string(f.cols) + "x" + std::to_string(f.rows) + "x" + std::to_string(f.channels()) +
                           " but the first is " + std::to_string(size.width) + "x" + std::to_string(size.height) + "x" +
                           std::to_string(nch));
    if (!std::isfinite(exposures_us[i]) || exposures_us[i] <= 0)
      throw InputError(w, "exposures_us[" + std::to_string(i) + "]", "exposure must be a positive number of µs, got " + fmt(exposures_us[i]));
    if (!darks32.empty()) {
      const cv::Mat& d = darks32[i];
      if (d.depth() != CV_32F || d.size() != size || d.channels() != nch)
        throw InputError(w, "dark " + std::to_string(i), "dark estimate must be CV_32F of the frames' size and channels");
    }
  }
  const double fullScale = opt.sensor.full_well_dn();

  // Sort exposures ascending.
  const size_t n = frames16.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return exposures_us[a] < exposures_us[b]; });
  std::vector<cv::Mat> raw(n), dark(n);
  std::vector<double> t(n);  // seconds
  for (size_t k = 0; k < n; ++k) {
    raw[k] = frames16[order[k]].isContinuous() ? frames16[order[k]] : frames16[order[k]].clone();
    if (!darks32.empty()) dark[k] = darks32[order[k]].isContinuous() ? darks32[order[k]] : darks32[order[k]].clone();
    t[k] = exposures_us[order[k]] * 1e-6;
  }

  const double satThreshold = opt.saturation_fraction * fullScale;
  const double minSignal = opt.min_signal_dn;
  const double gain = opt.sensor.gain_e_per_dn;
  const double read2 = opt.sensor.read_noise_dn * opt.sensor.read_noise_dn;
  const double black = opt.sensor.black_level_dn;

  // The buffers of `res` are reused when they have the size and type (no new pages to fault in).
  res.image.create(size, CV_32FC(nch));
  res.valid_exposures.create(size, CV_8U);  // every pixel written below
  res.dynamic_range_db = 0;
  res.invalid_fraction = 0;
  res.warnings.clear();
  res.ratio_checks.clear();
  float* out = res.image.ptr<float>();
  uint8_t* valid = res.valid_exposures.ptr<uint8_t>();

  std::vector<const uint16_t*> rp(n);
  std::vector<const float*> dp(n, nullptr);
  for (size_t k = 0; k < n; ++k) {
    rp[k] = raw[k].ptr<uint16_t>();
    if (!dark[k].empty()) dp[k] = dark[k].ptr<float>();
  }

  // Exposure check per neighbouring pair: see exposureCheckSums below.
  const double wellLo = std::max(minSignal, std::max(10.0 * opt.sensor.read_noise_dn, 0.02 * fullScale));
  std::vector<double> sumLo(n, 0), sumHi(n, 0);
  std::vector<int> pairPixels(n, 0);

  if (n > kMaxBracket)
    throw InputError(w, "exposures_us", std::to_string(n) + " exposures in one bracket; at most " + std::to_string(kMaxBracket));
  // Every element is independent: pixel bands in parallel, each with its own extremes and count
  // (max, min and a count do not depend on the order of the bands, so neither does the result).
  // Within a band, chunks of whole pixels pass over the exposures one at a time in simple loops the
  // compiler vectorises: first the longest valid exposure's estimate (the weights' predicted
  // signal, so that they do not correlate with each frame's own noise) and the fallback, then the
  // inverse-variance weighted sum. The loops have no branches: every choice is a select, and the
  // division is computed for every element and then selected (the file is compiled with
  // -fno-trapping-math, without which GCC keeps the selects around comparisons and divisions as
  // branches and vectorises none of these loops: 6x the time; the values are the same either way).
  const size_t px_total = size_t(size.area());
  const size_t ch = size_t(nch);
  const int bands = int(std::min<size_t>(px_total, 64));
  std::vector<double> bandMax(size_t(bands), 0.0), bandMin(size_t(bands), std::numeric_limits<double>::infinity());
  std::vector<size_t> bandInvalid(size_t(bands), 0);
  std::vector<int> bandRawMax(size_t(bands), 0);
  std::array<float, kMaxBracket> tf{}, invt{}, t2{};
  for (size_t k = 0; k < n; ++k) {
    tf[k] = float(t[k]);
    invt[k] = float(1.0 / t[k]);
    t2[k] = float(t[k] * t[k]);
  }
  const float satF = float(satThreshold), minF = float(minSignal), invGain = float(1.0 / gain), varFloor = float(read2 + 1e-12),
              blackF = float(black);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& br) {
    constexpr size_t kChunkPx = 256;  // 3 channels x 7 float/int arrays of 768 + the raw rows: within L1
    const size_t cap = kChunkPx * ch;
    std::vector<float> buf(6 * cap);
    std::vector<int> nvBuf(cap);
    float* __restrict x0 = buf.data();
    float* __restrict fb = x0 + cap;
    float* __restrict sw = fb + cap;
    float* __restrict swx = sw + cap;
    float* __restrict hi = swx + cap;  // per element position: the largest valid value of the band
    float* __restrict lo = hi + cap;   // and the smallest positive one
    int* __restrict nv = nvBuf.data();
    for (int b = br.start; b < br.end; ++b) {
      const size_t p0 = px_total * size_t(b) / size_t(bands), p1 = px_total * size_t(b + 1) / size_t(bands);
      std::fill_n(hi, cap, 0.0f);
      std::fill_n(lo, cap, kInf);
      int rawMax = 0;
      size_t invalidPixels = 0;
      for (size_t q0 = p0; q0 < p1; q0 += kChunkPx) {
        const size_t mp = std::min(kChunkPx, p1 - q0), m = mp * ch, c0 = q0 * ch;
        for (size_t k = 0; k < n; ++k) {
          const ChunkConstants cc{invt[k], tf[k], t2[k], satF, minF, invGain, varFloor};
          if (dp[k]) rawMax = std::max(rawMax, firstPass(rp[k] + c0, DarkFrame{dp[k] + c0}, m, cc, k == 0, x0, nv, fb));
          else rawMax = std::max(rawMax, firstPass(rp[k] + c0, BlackLevel{blackF}, m, cc, k == 0, x0, nv, fb));
        }
        for (size_t k = 0; k < n; ++k) {
          const ChunkConstants cc{invt[k], tf[k], t2[k], satF, minF, invGain, varFloor};
          if (dp[k]) weightPass(rp[k] + c0, DarkFrame{dp[k] + c0}, m, cc, k == 0, x0, sw, swx);
          else weightPass(rp[k] + c0, BlackLevel{blackF}, m, cc, k == 0, x0, sw, swx);
        }
        invalidPixels += finishChunk(mp, ch, sw, swx, nv, fb, out + c0, hi, lo, valid + q0);
      }
      float mx = 0.0f, mn = kInf;
      for (size_t j = 0; j < cap; ++j) {
        mx = std::max(mx, hi[j]);
        mn = std::min(mn, lo[j]);
      }
      bandMax[size_t(b)] = double(mx);
      bandMin[size_t(b)] = double(mn);
      bandInvalid[size_t(b)] = invalidPixels;
      bandRawMax[size_t(b)] = rawMax;
    }
  });
  const double maxRaw = double(*std::max_element(bandRawMax.begin(), bandRawMax.end()));
  if (maxRaw > fullScale)
    throw InputError(w, "frames",
                     "raw value " + fmt(maxRaw, 6) + " exceeds the " + std::to_string(opt.sensor.bit_depth) +
                         "-bit full scale " + fmt(fullScale, 6) + ": wrong bit depth in the sensor model?");
  double maxValid = 0, minValid = std::numeric_limits<double>::infinity();
  size_t invalidPixels = 0;
  for (int b = 0; b < bands; ++b) {
    maxValid = std::max(maxValid, bandMax[size_t(b)]);
    minValid = std::min(minValid, bandMin[size_t(b)]);
    invalidPixels += bandInvalid[size_t(b)];
  }

  res.invalid_fraction = double(invalidPixels) / double(size.area());
  res.dynamic_range_db = (maxValid > 0 && std::isfinite(minValid)) ? 20.0 * std::log10(maxValid / minValid) : 0.0;

  if (opt.check_exposures) {
    // Pixels for the ratio of the pair (k, k+1) are chosen by their four neighbours: their mean
    // signal must be well exposed in both frames (short frame >= wellLo, long frame <= 70 % of the
    // saturation threshold), and the pixel itself unsaturated in both. Choosing a pixel by its own
    // noisy values biases the ratio (one near the lower threshold is kept when its short-frame noise
    // is positive, one near saturation when its long-frame noise is negative: both lower the measured
    // ratio, by up to 9 % on the simulated captures); the neighbours' noise is independent of the
    // pixel's, so the sums over pixels chosen this way have the expected ratio t_{k+1}/t_k. (The
    // pixel's own saturation test still depends on its noise, but only for pixels within a few
    // sigma of saturation, which the 70 % limit on the neighbours leaves rare.)
    const double hiMax = 0.7 * satThreshold - black;
    const int H = size.height;
    const size_t st = size_t(nch), rs = size_t(size.width) * size_t(nch);
    for (size_t k = 0; k + 1 < n; ++k) {
      if (!(t[k + 1] > t[k])) continue;
      // Straight from the raw frames, row by row (image-sized buffers would cost more in page
      // faults than the check itself), branch-free in the inner loop.
      const uint16_t* lo = rp[k];
      const uint16_t* hi = rp[k + 1];
      const float* dlo = dp[k];
      const float* dhi = dp[k + 1];
      if (!dlo && !dhi) {
        // Constant black level: integer arithmetic on the raw values (sums of four raw values).
        const int loLimit = int(std::ceil(4 * (wellLo + black))), hiLimit = int(std::floor(4 * (hiMax + black)));
        const int sat = int(std::ceil(satThreshold));
        // Integer sums over row bands in parallel (exact, so the order of the bands does not matter).
        const int rowBands = std::max(1, std::min(H - 2, 32));
        std::vector<long long> bLo(size_t(rowBands), 0), bHi(size_t(rowBands), 0), bUsed(size_t(rowBands), 0);
        cv::parallel_for_(cv::Range(0, rowBands), [&](const cv::Range& rr) {
          for (int band = rr.start; band < rr.end; ++band) {
            const int y0 = 1 + (H - 2) * band / rowBands, y1 = 1 + (H - 2) * (band + 1) / rowBands;
            long long accLo = 0, accHi = 0, used = 0;
            for (int y = y0; y < y1; ++y)
              pairSums(lo, hi, size_t(y) * rs + st, size_t(y + 1) * rs - st, st, rs, loLimit, hiLimit, sat, accLo, accHi, used);
            bLo[size_t(band)] = accLo;
            bHi[size_t(band)] = accHi;
            bUsed[size_t(band)] = used;
          }
        });
        long long accLo = 0, accHi = 0, used = 0;
        for (int band = 0; band < rowBands; ++band) {
          accLo += bLo[size_t(band)];
          accHi += bHi[size_t(band)];
          used += bUsed[size_t(band)];
        }
        sumLo[k] += double(accLo) - double(used) * black;
        sumHi[k] += double(accHi) - double(used) * black;
        pairPixels[k] += int(used);
        continue;
      }
      const float blk = float(black), loLimit = float(4 * wellLo), hiLimit = float(4 * hiMax), sat = float(satThreshold);
      auto dark = [blk](const float* d, size_t i) { return d ? d[i] : blk; };
      for (int y = 1; y + 1 < H; ++y) {
        double accLo = 0, accHi = 0;
        int used = 0;
        for (size_t i = size_t(y) * rs + st, end = size_t(y + 1) * rs - st; i < end; ++i) {
          auto nsum = [&](const uint16_t* r, const float* d) {
            return float(r[i - st]) - dark(d, i - st) + float(r[i + st]) - dark(d, i + st) + float(r[i - rs]) - dark(d, i - rs) +
                   float(r[i + rs]) - dark(d, i + rs);
          };
          const bool use = (nsum(lo, dlo) >= loLimit) & (nsum(hi, dhi) <= hiLimit) & (float(lo[i]) < sat) & (float(hi[i]) < sat);
          accLo += use ? double(float(lo[i]) - dark(dlo, i)) : 0.0;
          accHi += use ? double(float(hi[i]) - dark(dhi, i)) : 0.0;
          used += int(use);
        }
        sumLo[k] += accLo;
        sumHi[k] += accHi;
        pairPixels[k] += used;
      }
    }
    for (size_t k = 0; k + 1 < n; ++k) {
      if (!(t[k + 1] > t[k])) continue;
      MergeResult::RatioCheck rc;
      rc.declared = t[k + 1] / t[k];
      rc.pixels = pairPixels[k];
      if (pairPixels[k] >= opt.exposure_check_min_pixels && sumLo[k] > 0) {
        rc.measured = sumHi[k] / sumLo[k];
        const double rel = std::abs(rc.measured / rc.declared - 1.0);
        if (rel > opt.exposure_tolerance) {
          const std::string msg = w + ": exposures " + fmt(t[k] * 1e6) + " µs -> " + fmt(t[k + 1] * 1e6) +
                                  " µs: declared ratio " + fmt(rc.declared) + " but the data give " + fmt(rc.measured) +
                                  " (from " + std::to_string(rc.pixels) + " pixels well exposed in both; tolerance " +
                                  fmt(100 * opt.exposure_tolerance, 3) + " %)";
          if (opt.exposure_mismatch_is_error) throw InputError(w, "exposures_us", msg);
          res.warnings.push_back(msg);
        }
      }
      res.ratio_checks.push_back(rc);
    }
  }
  if (res.invalid_fraction > 0.5 && !opt.dark_bracket)
    res.warnings.push_back(w + ": " + fmt(100 * res.invalid_fraction, 3) +
                           " % of pixels have no valid exposure (all saturated or too dark)");
}

MergeResult mergeBracket(const std::vector<cv::Mat>& frames16, const std::vector<double>& exposures_us,
                         const MergeOptions& opt, const cv::Mat& dark16, double dark_exposure_us) {
  std::vector<cv::Mat> darks;
  if (!dark16.empty()) {
    const std::string w = where(opt);
    if (dark16.depth() != CV_16U) throw InputError(w, "dark", "the dark frame must be 16-bit raw");
    if (!frames16.empty() && (dark16.size() != frames16[0].size() || dark16.channels() != frames16[0].channels()))
      throw InputError(w, "dark", "the dark frame's size or channels differ from the frames'");
    if (!std::isfinite(dark_exposure_us) || dark_exposure_us < 0)
      throw InputError(w, "dark_exposure_us", "must be >= 0 µs, got " + fmt(dark_exposure_us));
    cv::Mat d32;
    dark16.convertTo(d32, CV_32F);
    const double black = opt.sensor.black_level_dn;
    for (double e : exposures_us) {
      if (dark_exposure_us == 0) {
        darks.push_back(d32);  // a bias frame: the same at every exposure
      } else {
        // bias + dark current · t: the part above the black level scales with the exposure.
        cv::Mat d = (d32 - cv::Scalar::all(black)) * (e / dark_exposure_us) + cv::Scalar::all(black);
        darks.push_back(d);
      }
    }
  }
  return mergeBracketWithDarks(frames16, exposures_us, opt, darks);
}

SensorModel sensorFromSession(const Session& s) {
  SensorModel m;
  m.bit_depth = s.rig().camera.bit_depth;
  const Json& dev = s.devices();
  if (dev.is_object() && dev.contains("camera") && dev["camera"].is_object()) {
    const JsonRef cam(dev["camera"], (s.dir() / "session.json").string(), "/devices/camera");
    if (cam.has("bit_depth")) m.bit_depth = int(cam["bit_depth"].integer());
    m.gain_e_per_dn = cam.numOr("gain_e_per_dn", m.gain_e_per_dn);
    m.read_noise_dn = cam.numOr("read_noise_dn", m.read_noise_dn);
    m.black_level_dn = cam.numOr("black_level_dn", m.black_level_dn);
  }
  return m;
}

SessionMergeStats mergeSessionWithStats(Session& s, const MergeOptions& optIn, const ProgressFn& progress,
                                        const CancelToken* cancel) {
  optIn.validate();
  SessionMergeStats st;
  const CapturePlan& plan = s.plan();

  // Frame capture times from the journal (the plan's time_s when the journal has none).
  std::map<std::string, std::pair<double, int>> frameTimes;
  for (const Json& e : s.journal().entries()) {
    if (e.value("event", "") != "frame") continue;
    auto& acc = frameTimes[e.value("condition", "")];
    acc.first += e.value("time_s", 0.0);
    acc.second += 1;
  }

  // Dark frames from the first Dark condition that has frames.
  std::map<double, cv::Mat> darkByExposure;  // CV_32F
  std::string darkId;
  for (const LightCondition* d : plan.ofKind(ConditionKind::Dark)) {
    for (double e : plan.exposuresFor(*d))
      if (s.hasFrame(d->id, e)) {
        cv::Mat f32;
        s.readFrame(d->id, e).convertTo(f32, CV_32F);
        darkByExposure[e] = f32;
      }
    if (!darkByExposure.empty()) {
      darkId = d->id;
      break;
    }
  }
  const double black = optIn.sensor.black_level_dn;
  auto darkFor = [&](double e, const cv::Mat& like) -> cv::Mat {
    auto it = darkByExposure.find(e);
    cv::Mat d;
    if (it != darkByExposure.end()) {
      d = it->second;
    } else {
      // Closest dark exposure, scaled linearly above the black level.
      auto best = darkByExposure.begin();
      for (auto j = darkByExposure.begin(); j != darkByExposure.end(); ++j)
        if (std::abs(std::log(j->first / e)) < std::abs(std::log(best->first / e))) best = j;
      d = (best->second - cv::Scalar::all(black)) * (e / best->first) + cv::Scalar::all(black);
    }
    if (d.channels() != like.channels()) {
      // A mono dark frame for a colour sensor (or the reverse): use the mean over channels.
      cv::Mat m;
      if (d.channels() == 3) cv::transform(d, m, cv::Matx13f(1.f / 3, 1.f / 3, 1.f / 3));
      else m = d;
      if (like.channels() == 3) cv::merge(std::vector<cv::Mat>{m, m, m}, d);
      else d = m;
    }
    return d;
  };

  const size_t total = plan.conditions.size();
  size_t idx = 0;
  double maxInvalid = 0, minDr = std::numeric_limits<double>::infinity(), maxDr = 0;
  for (const LightCondition& c : plan.conditions) {
    if (cancel) cancel->check();
    ++idx;
    if (progress) progress(double(idx - 1) / double(std::max<size_t>(total, 1)), "HDR " + c.id);
    if (s.hasHdr(c.id)) {
      ++st.skipped_existing;
      continue;
    }
    std::vector<double> exps;
    std::vector<cv::Mat> frames;
    for (double e : plan.exposuresFor(c))
      if (s.hasFrame(c.id, e)) {
        exps.push_back(e);
        frames.push_back(s.readFrame(c.id, e));
      }
    if (frames.empty()) {
      ++st.skipped_no_frames;
      continue;
    }
    if (frames.size() < plan.exposuresFor(c).size()) {
      const std::string m = "condition " + c.id + ": only " + std::to_string(frames.size()) + " of " +
                            std::to_string(plan.exposuresFor(c).size()) + " exposures have frames; merging those";
      log::warning("hdr", m);
      st.warnings.push_back(m);
    }
    MergeOptions opt = optIn;
    opt.condition = c.id;
    opt.dark_bracket = c.kind == ConditionKind::Dark;
    std::vector<cv::Mat> darks;
    if (!darkByExposure.empty() && c.kind != ConditionKind::Dark)
      for (size_t k = 0; k < exps.size(); ++k) darks.push_back(darkFor(exps[k], frames[k]));
    MergeResult r = mergeBracketWithDarks(frames, exps, opt, darks);
    for (const auto& wmsg : r.warnings) {
      log::warning("hdr", wmsg);
      st.warnings.push_back(wmsg);
    }
    HdrInfo info;
    info.condition = c.id;
    info.exposures_us = exps;
    auto ft = frameTimes.find(c.id);
    info.time_s = (ft != frameTimes.end() && ft->second.second > 0) ? ft->second.first / ft->second.second : c.time_s;
    info.dynamic_range_db = r.dynamic_range_db;
    info.invalid_fraction = r.invalid_fraction;
    s.writeHdr(info, r.image);  // half floats, with a power-of-two scale when brighter than the half range
    if (!opt.dark_bracket) {  // a dark frame is all "too dark" and has no dynamic range to speak of
      maxInvalid = std::max(maxInvalid, r.invalid_fraction);
      minDr = std::min(minDr, r.dynamic_range_db);
      maxDr = std::max(maxDr, r.dynamic_range_db);
    }
    ++st.merged;
  }
  if (progress) progress(1.0, "HDR done");
  if (st.merged > 0) {
    Json params = {{"saturation_fraction", optIn.saturation_fraction},
                   {"min_signal_dn", optIn.min_signal_dn},
                   {"bit_depth", optIn.sensor.bit_depth},
                   {"gain_e_per_dn", optIn.sensor.gain_e_per_dn},
                   {"read_noise_dn", optIn.sensor.read_noise_dn},
                   {"black_level_dn", optIn.sensor.black_level_dn},
                   {"dark_condition", darkId},
                   {"merged", st.merged},
                   {"skipped_existing", st.skipped_existing},
                   {"warnings", st.warnings.size()},
                   {"max_invalid_fraction", maxInvalid},
                   {"dynamic_range_db_min", std::isfinite(minDr) ? minDr : 0.0},
                   {"dynamic_range_db_max", maxDr}};
    s.addHistory("hdr", params);
  }
  return st;
}

void mergeSession(Session& s, const MergeOptions& opt, const ProgressFn& progress, const CancelToken* cancel) {
  mergeSessionWithStats(s, opt, progress, cancel);
}

}  // namespace md::hdr
