#include "core/focus/fusion.hpp"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <chrono>
#include <cmath>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <cstdio>
#include <cstdlib>
#include <functional>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"

namespace md::focus {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

double whiteOf(int depth) { return depth == CV_8U ? 255.0 : depth == CV_16U ? 65535.0 : 1.0; }

cv::Mat toGrey(const cv::Mat& img) {
  if (img.channels() == 1) return img;
  cv::Mat g;
  cv::cvtColor(img, g, cv::COLOR_RGB2GRAY);
  return g;
}

double percentileOf(const cv::Mat& f, double p) {
  std::vector<float> v(f.begin<float>(), f.end<float>());
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p / 100.0 * double(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

// Full-resolution pixel X and reduced pixel x (reduced by f with INTER_AREA): x = f (X + 0.5) - 0.5.
cv::Matx33d reduceMap(double f) { return {f, 0, 0.5 * f - 0.5, 0, f, 0.5 * f - 0.5, 0, 0, 1}; }

// The image the alignment fits: a band-pass (difference of Gaussians at sigma 1 and 4 px of its
// level). Both slices of a pair get the same filter; the band-pass drops the illumination's slow
// changes, and a symmetric defocus changes its contrast but moves none of its features.
cv::Mat alignSignal(const cv::Mat& grey) {
  cv::Mat a, b;
  cv::GaussianBlur(grey, a, cv::Size(0, 0), 1.0, 1.0, cv::BORDER_REFLECT);
  cv::GaussianBlur(a, b, cv::Size(0, 0), std::sqrt(15.0), std::sqrt(15.0), cv::BORDER_REFLECT);
  return a - b;
}

// Zero-mean normalised correlation of a and b over mask.
double znccOf(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  if (cv::countNonZero(mask) < 64) return 0.0;
  cv::Scalar ma, da, mb, db;
  cv::meanStdDev(a, ma, da, mask);
  cv::meanStdDev(b, mb, db, mask);
  if (!(da[0] > 0 && db[0] > 0)) return 0.0;
  cv::Mat pa = a - ma[0], pb = b - mb[0];
  const double r = cv::mean(pa.mul(pb), mask)[0] / (da[0] * db[0]);
  return std::isfinite(r) ? r : 0.0;
}

// Magnification about the frame's centre c plus shift: tmpl pixel p shows input pixel s (p - c) + c + t.
struct Similarity {
  double s = 1, tx = 0, ty = 0;
  cv::Matx23d matrix(double cx, double cy) const { return {s, 0, (1 - s) * cx + tx, 0, s, (1 - s) * cy + ty}; }
};

// Gauss-Newton fit of tmpl(p) = a * input(s (p - c) + c + t) + b (gain and offset: the slices' contrast
// differs with their focus) with Huber weights (parallax, glints). Returns false when it diverges.
// With fix_scale, m.s is kept as given.
bool fitSimilarity(const cv::Mat& tmpl, const cv::Mat& input, Similarity& m, int max_iter, bool fix_scale) {
  cv::Mat gx, gy;
  cv::Scharr(input, gx, CV_32F, 1, 0, 1.0 / 32, 0, cv::BORDER_REFLECT);
  cv::Scharr(input, gy, CV_32F, 0, 1, 1.0 / 32, 0, cv::BORDER_REFLECT);
  const int w = tmpl.cols, h = tmpl.rows;
  const double cx = 0.5 * (w - 1), cy = 0.5 * (h - 1), rad = 0.5 * std::hypot(w, h);
  const int margin = 2;
  double a = 1, b = 0, sigma = -1;
  cv::Mat iw, gxw, gyw;
  for (int it = 0; it < max_iter; ++it) {
    const cv::Matx23d M = m.matrix(cx, cy);
    const int flags = cv::INTER_LINEAR | cv::WARP_INVERSE_MAP;
    cv::warpAffine(input, iw, M, tmpl.size(), flags, cv::BORDER_REPLICATE);
    cv::warpAffine(gx, gxw, M, tmpl.size(), flags, cv::BORDER_REPLICATE);
    cv::warpAffine(gy, gyw, M, tmpl.size(), flags, cv::BORDER_REPLICATE);
    cv::Matx<double, 5, 5> H = cv::Matx<double, 5, 5>::zeros();
    cv::Vec<double, 5> g = cv::Vec<double, 5>::all(0);
    double sr2 = 0, sw = 0;
    long cnt = 0;
    const double k = sigma > 0 ? 1.345 * sigma : 1e30;
    for (int y = 0; y < h; ++y) {
      const float* t = tmpl.ptr<float>(y);
      const float* v = iw.ptr<float>(y);
      const float* ux = gxw.ptr<float>(y);
      const float* uy = gyw.ptr<float>(y);
      const double qy0 = m.s * (y - cy) + cy + m.ty;
      if (qy0 < margin || qy0 > h - 1 - margin) continue;
      double row[5];
      for (int x = 0; x < w; ++x) {
        const double qx = m.s * (x - cx) + cx + m.tx;
        if (qx < margin || qx > w - 1 - margin) continue;
        const double r = a * v[x] + b - t[x];
        const double ar = std::abs(r);
        const double wt = ar <= k ? 1.0 : k / ar;
        const double jx = a * ux[x], jy = a * uy[x];
        row[0] = fix_scale ? 0.0 : jx * (x - cx) + jy * (y - cy);
        row[1] = jx;
        row[2] = jy;
        row[3] = v[x];
        row[4] = 1.0;
        for (int i = 0; i < 5; ++i) {
          const double wi = wt * row[i];
          g[i] += wi * r;
          for (int j = i; j < 5; ++j) H(i, j) += wi * row[j];
        }
        sr2 += wt * r * r;
        sw += wt;
        ++cnt;
      }
    }
    if (cnt < 64) return false;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < i; ++j) H(i, j) = H(j, i);
    for (int i = 0; i < 5; ++i) H(i, i) *= 1 + 1e-9;
    if (fix_scale) H(0, 0) = 1;
    cv::Vec<double, 5> d;
    if (!cv::solve(H, -g, d, cv::DECOMP_CHOLESKY)) return false;
    m.s += d[0];
    m.tx += d[1];
    m.ty += d[2];
    a += d[3];
    b += d[4];
    sigma = std::sqrt(sr2 / std::max(1e-12, sw));
    if (!(std::isfinite(m.s) && m.s > 0.7 && m.s < 1.4 && std::abs(m.tx) < w && std::abs(m.ty) < h && a > 0)) return false;
    if (std::abs(d[0]) * rad + std::hypot(d[1], d[2]) < 1e-3) break;
  }
  return true;
}

// Aligns `input` to `tmpl` (reduced greys): the map from tmpl pixels to input pixels, scale + shift.
// A pyramid of band-passed copies: phase correlation seeds the shift at the coarsest level, then the
// Gauss-Newton fit of magnification and shift refines it level by level.
// fixed_scale: the magnification is not fitted but taken as given.
cv::Matx33d alignPair(const cv::Mat& tmpl_in, const cv::Mat& input_in, double* correlation, std::optional<double> fixed_scale = {}) {
  std::vector<cv::Mat> pt{tmpl_in}, pi{input_in};
  while (pt.size() < 4 && std::min(pt.back().cols, pt.back().rows) >= 96) {
    cv::Mat a, b;
    cv::pyrDown(pt.back(), a);
    cv::pyrDown(pi.back(), b);
    pt.push_back(a);
    pi.push_back(b);
  }
  // pyrDown: level-L pixel x is level-0 pixel 2^L x, so s is the same at every level and t scales by 2.
  const int top = int(pt.size()) - 1;
  const cv::Mat t0 = alignSignal(pt[size_t(top)]), i0 = alignSignal(pi[size_t(top)]);
  cv::Mat win;
  cv::createHanningWindow(win, t0.size(), CV_32F);
  const cv::Point2d sh = cv::phaseCorrelate(t0, i0, win);
  Similarity m;
  if (fixed_scale) m.s = *fixed_scale;
  m.tx = sh.x;
  m.ty = sh.y;
  *correlation = 0;
  cv::Mat ts, is;
  for (int l = top; l >= 0; --l) {
    if (l < top) m.tx *= 2, m.ty *= 2;
    ts = l == top ? t0 : alignSignal(pt[size_t(l)]);
    is = l == top ? i0 : alignSignal(pi[size_t(l)]);
    if (!fitSimilarity(ts, is, m, l == top ? 30 : 12, fixed_scale.has_value())) return cv::Matx33d::eye();
  }
  // The correlation of the aligned pair over the pixels both see.
  const double cx = 0.5 * (ts.cols - 1), cy = 0.5 * (ts.rows - 1);
  const cv::Matx23d M = m.matrix(cx, cy);
  cv::Mat iw, inside;
  cv::warpAffine(is, iw, M, ts.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  cv::warpAffine(cv::Mat(is.size(), CV_8U, cv::Scalar(255)), inside, M, ts.size(), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT, cv::Scalar(0));
  *correlation = znccOf(ts, iw, inside);
  return {M(0, 0), 0, M(0, 2), 0, M(1, 1), M(1, 2), 0, 0, 1};
}

// The guided filter (He, Sun, Tang 2013) of p with the grey guide I, from box filters. The guide's
// statistics are computed once per band.
struct GuideStats {
  cv::Mat I, mean_I, var_I;
  int r = 1;
  double eps = 1e-3;
  GuideStats(const cv::Mat& guide, int radius, double e) : I(guide), r(radius), eps(e) {
    const cv::Size k(2 * r + 1, 2 * r + 1);
    cv::boxFilter(I, mean_I, CV_32F, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
    cv::Mat II;
    cv::boxFilter(I.mul(I), II, CV_32F, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
    var_I = II - mean_I.mul(mean_I);
  }
  cv::Mat filter(const cv::Mat& p) const {
    const cv::Size k(2 * r + 1, 2 * r + 1);
    cv::Mat mean_p, mean_Ip;
    cv::boxFilter(p, mean_p, CV_32F, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
    cv::boxFilter(I.mul(p), mean_Ip, CV_32F, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
    cv::Mat a = (mean_Ip - mean_I.mul(mean_p)) / (var_I + eps);
    cv::Mat b = mean_p - a.mul(mean_I);
    cv::boxFilter(a, a, CV_32F, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
    cv::boxFilter(b, b, CV_32F, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
    return a.mul(I) + b;
  }
};

struct Plan {
  int rows = 0, cols = 0, channels = 3, n = 0;
  int levels = 0, unit = 1, core = 0, pad = 0, radius = 1, bands = 2;
  double energy_sigma = 1.5, eps = 1e-3;
  std::vector<double> scale;       // per slice: source code -> normalised
  std::vector<cv::Rect> valid;     // per slice: the reference pixels it covers
  std::vector<double> z;
  double select_conf = 1.0;  // confidence from which a pixel takes its sharpest slice alone
};

// One slice's rows [y0, y1) as normalised float (RGB or grey as the source).
cv::Mat loadRows(const cv::Mat& src, int y0, int y1, double scale) {
  cv::Mat f;
  src.rowRange(y0, y1).convertTo(f, CV_32F, scale);
  return f;
}

cv::Mat focusEnergy(const cv::Mat& grey, const Plan& p) {
  cv::Mat s1, s2, d, e;
  cv::GaussianBlur(grey, s1, cv::Size(0, 0), 1.0, 1.0, cv::BORDER_REFLECT);
  d = grey - s1;
  e = d.mul(d);
  cv::GaussianBlur(s1, s2, cv::Size(0, 0), std::sqrt(3.0), std::sqrt(3.0), cv::BORDER_REFLECT);  // sigma 2 in all
  d = s1 - s2;
  cv::accumulateSquare(d, e);
  if (p.bands > 2) {
    cv::Mat s3;
    cv::GaussianBlur(s2, s3, cv::Size(0, 0), std::sqrt(12.0), std::sqrt(12.0), cv::BORDER_REFLECT);  // sigma 4
    d = s2 - s3;
    cv::accumulateSquare(d, e);
  }
  if (p.energy_sigma >= 0.3) cv::GaussianBlur(e, e, cv::Size(0, 0), p.energy_sigma, p.energy_sigma, cv::BORDER_REFLECT);
  return e;
}

void buildLaplacian(const cv::Mat& img, int levels, std::vector<cv::Mat>& lap) {
  lap.resize(size_t(levels) + 1);
  cv::Mat g = img;
  for (int l = 0; l < levels; ++l) {
    cv::Mat down, up;
    cv::pyrDown(g, down, cv::Size((g.cols + 1) / 2, (g.rows + 1) / 2), cv::BORDER_REFLECT101);
    cv::pyrUp(down, up, g.size(), cv::BORDER_REFLECT101);
    lap[size_t(l)] = g - up;
    g = down;
  }
  lap[size_t(levels)] = g;
}

// acc += lap * w, per channel.
void accumulateWeighted(cv::Mat& acc, const cv::Mat& lap, const cv::Mat& w) {
  const int ch = lap.channels();
  for (int y = 0; y < lap.rows; ++y) {
    float* a = acc.ptr<float>(y);
    const float* l = lap.ptr<float>(y);
    const float* ww = w.ptr<float>(y);
    if (ch == 3) {
      for (int x = 0; x < lap.cols; ++x) {
        const float k = ww[x];
        a[3 * x] += k * l[3 * x];
        a[3 * x + 1] += k * l[3 * x + 1];
        a[3 * x + 2] += k * l[3 * x + 2];
      }
    } else {
      for (int x = 0; x < lap.cols; ++x) a[x] += ww[x] * l[x];
    }
  }
}

// Pass 1 over the band of core rows [r0, r1): the focus energy per pixel and slice, the sharpest slice
// per pixel (and its grey, the guide of pass 2), the depth from the focus curve and its confidence.
void analyseBand(const std::vector<cv::Mat>& slices, const Plan& p, int r0, int r1, FuseResult& out, cv::Mat& guide_all) {
  const int e0 = std::max(0, r0 - p.pad), e1 = std::min(p.rows, r1 + p.pad);
  const int h = e1 - e0, w = p.cols, n = p.n;
  std::vector<cv::Mat> energy(static_cast<size_t>(n));
  cv::Mat best(h, w, CV_32F, cv::Scalar(-1.0f)), guide(h, w, CV_32F, cv::Scalar(0.0f));
  cv::Mat index(h, w, CV_8U, cv::Scalar(0));
  for (int k = 0; k < n; ++k) {
    cv::Mat img = loadRows(slices[size_t(k)], e0, e1, p.scale[size_t(k)]);
    cv::Mat grey = img.channels() == 3 ? toGrey(img) : img;
    cv::Mat e = focusEnergy(grey, p);
    // Pixels the aligned slice does not cover never win.
    const cv::Rect v = p.valid[size_t(k)] & cv::Rect(0, e0, w, h);
    cv::Mat outside(h, w, CV_8U, cv::Scalar(255));
    if (!v.empty()) outside(cv::Rect(v.x, v.y - e0, v.width, v.height)).setTo(0);
    e.setTo(0.0f, outside);
    for (int y = 0; y < h; ++y) {
      const float* er = e.ptr<float>(y);
      const float* gr = grey.ptr<float>(y);
      float* br = best.ptr<float>(y);
      float* dr = guide.ptr<float>(y);
      uchar* ir = index.ptr<uchar>(y);
      for (int x = 0; x < w; ++x)
        if (er[x] > br[x]) {
          br[x] = er[x];
          dr[x] = gr[x];
          ir[x] = static_cast<uchar>(k);
        }
    }
    energy[size_t(k)] = e;
  }
  index.rowRange(r0 - e0, r1 - e0).copyTo(out.index.rowRange(r0, r1));
  guide.rowRange(r0 - e0, r1 - e0).copyTo(guide_all.rowRange(r0, r1));
  // Depth: a Gaussian through the peak of each pixel's focus curve and its neighbours.
  const double tiny = 1e-20;
  for (int y = r0; y < r1; ++y) {
    const int yy = y - e0;
    float* dr = out.depth_um.ptr<float>(y);
    float* cr = out.confidence.ptr<float>(y);
    const uchar* ir = index.ptr<uchar>(yy);
    for (int x = 0; x < w; ++x) {
      const int k = ir[x];
      const double f0 = energy[size_t(k)].ptr<float>(yy)[x];
      double sumf = 0;
      for (int j = 0; j < n; ++j) sumf += energy[size_t(j)].ptr<float>(yy)[x];
      double z = p.z[size_t(k)];
      double conf = f0 > 0 ? std::clamp((f0 - sumf / n) / f0 * double(n) / double(n - 1), 0.0, 1.0) : 0.0;
      if (k > 0 && k < n - 1) {
        const double zm = p.z[size_t(k) - 1], zp = p.z[size_t(k) + 1];
        const double lm = std::log(energy[size_t(k) - 1].ptr<float>(yy)[x] + tiny), l0 = std::log(f0 + tiny),
                     lp = std::log(energy[size_t(k) + 1].ptr<float>(yy)[x] + tiny);
        const double den = (zm - z) * (zm - zp) * (z - zp);
        const double A = (zp * (l0 - lm) + z * (lm - lp) + zm * (lp - l0)) / den;
        const double B = (zp * zp * (lm - l0) + z * z * (lp - lm) + zm * zm * (l0 - lp)) / den;
        if (A < 0) z = std::clamp(-B / (2 * A), 0.5 * (zm + z), 0.5 * (z + zp));
      } else {
        conf *= 0.5;  // the peak is at an end of the stack: the true focus may lie beyond it
      }
      dr[x] = static_cast<float>(z);
      cr[x] = static_cast<float>(conf);
    }
  }
}

// Pass 2 over the band of core rows [r0, r1): the weights and the Laplacian-pyramid blend. Each
// pixel's weight is a mix of the one-hot mask of its sharpest slice (weight a = confidence /
// select_confidence, at most 1) and the two slices that bracket its smoothed depth, interpolated in Z
// (weight 1 - a); the weights are smoothed by the guided filter (guided by the sharpest grey) and
// normalised.
void blendBand(const std::vector<cv::Mat>& slices, const Plan& p, int r0, int r1, const cv::Mat& guide_all, const cv::Mat& zs,
               FuseResult& out) {
  const int e0 = std::max(0, r0 - p.pad), e1 = std::min(p.rows, r1 + p.pad);
  const int h = e1 - e0, w = p.cols, n = p.n;
  std::vector<cv::Mat> weight(static_cast<size_t>(n));
  for (auto& wk : weight) wk = cv::Mat(h, w, CV_32F, cv::Scalar(0.0f));
  for (int y = 0; y < h; ++y) {
    const uchar* ir = out.index.ptr<uchar>(e0 + y);
    const float* cr = out.confidence.ptr<float>(e0 + y);
    const float* zr = zs.ptr<float>(e0 + y);
    for (int x = 0; x < w; ++x) {
      const double a = p.select_conf > 0 ? std::min(1.0, cr[x] / p.select_conf) : 1.0;
      weight[ir[x]].ptr<float>(y)[x] += float(a);
      if (a >= 1) continue;
      const double z = std::clamp(double(zr[x]), p.z.front(), p.z.back());
      int k = 0;
      while (k + 2 < n && p.z[size_t(k) + 1] <= z) ++k;
      const double t = std::clamp((z - p.z[size_t(k)]) / (p.z[size_t(k) + 1] - p.z[size_t(k)]), 0.0, 1.0);
      weight[size_t(k)].ptr<float>(y)[x] += float((1 - a) * (1 - t));
      weight[size_t(k) + 1].ptr<float>(y)[x] += float((1 - a) * t);
    }
  }
  std::optional<GuideStats> gs;
  if (p.radius > 0) gs.emplace(guide_all.rowRange(e0, e1).clone(), p.radius, p.eps);
  cv::Mat sum(h, w, CV_32F, cv::Scalar(0.0f));
  for (int k = 0; k < n; ++k) {
    cv::Mat wk = gs ? gs->filter(weight[size_t(k)]) : weight[size_t(k)];
    cv::max(wk, 0.0f, wk);
    sum += wk;
    weight[size_t(k)] = wk;
  }
  for (int k = 0; k < n; ++k) {
    cv::Mat& wk = weight[size_t(k)];
    for (int y = 0; y < h; ++y) {
      float* wr = wk.ptr<float>(y);
      const float* sr = sum.ptr<float>(y);
      const uchar* ir = out.index.ptr<uchar>(e0 + y);
      for (int x = 0; x < w; ++x) wr[x] = sr[x] > 1e-6f ? wr[x] / sr[x] : (ir[x] == k ? 1.0f : 0.0f);
    }
  }
  // Laplacian-pyramid blending.
  std::vector<cv::Mat> acc, lap;
  for (int k = 0; k < n; ++k) {
    cv::Mat img = loadRows(slices[size_t(k)], e0, e1, p.scale[size_t(k)]);
    buildLaplacian(img, p.levels, lap);
    cv::Mat g = weight[size_t(k)];
    if (acc.empty())
      for (const auto& l : lap) acc.push_back(cv::Mat::zeros(l.size(), l.type()));
    for (int l = 0; l <= p.levels; ++l) {
      accumulateWeighted(acc[size_t(l)], lap[size_t(l)], g);
      if (l < p.levels) {
        cv::Mat d;
        cv::pyrDown(g, d, lap[size_t(l) + 1].size(), cv::BORDER_REFLECT101);
        g = d;
      }
    }
    weight[size_t(k)].release();
  }
  cv::Mat r = acc[size_t(p.levels)];
  for (int l = p.levels - 1; l >= 0; --l) {
    cv::Mat up;
    cv::pyrUp(r, up, acc[size_t(l)].size(), cv::BORDER_REFLECT101);
    r = up + acc[size_t(l)];
  }
  r.rowRange(r0 - e0, r1 - e0).copyTo(out.image.rowRange(r0, r1));
}

}  // namespace

void FuseOptions::validate() const {
  if (align_max_px < 32) throw InputError("focus fuse", "align_max_px", "must be at least 32");
  if (!(min_correlation >= 0 && min_correlation < 1)) throw InputError("focus fuse", "min_correlation", "must be in [0, 1)");
  if (!(min_overlap > 0 && min_overlap <= 1)) throw InputError("focus fuse", "min_overlap", "must be in (0, 1]");
  if (levels < 0 || levels > 10) throw InputError("focus fuse", "levels", "must be 0 (automatic) .. 10");
  if (tile_rows < 0) throw InputError("focus fuse", "tile_rows", "must be 0 (automatic) or positive");
  if (guided_radius_px < 0 || guided_radius_px > 200) throw InputError("focus fuse", "guided_radius_px", "must be 0 (automatic) .. 200");
  if (!(guided_eps > 0)) throw InputError("focus fuse", "guided_eps", "must be positive");
  if (!(energy_sigma_px >= 0 && energy_sigma_px <= 50)) throw InputError("focus fuse", "energy_sigma_px", "must be 0 (automatic) .. 50");
  if (!(depth_smooth_px >= 0 && depth_smooth_px <= 200)) throw InputError("focus fuse", "depth_smooth_px", "must be 0 (automatic) .. 200");
}

cv::Mat readSlice(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) throw InputError(file.string(), "", "cannot read the image: no such file");
  const std::string ext = lower(file.extension().string());
  cv::Mat img = ext == ".exr" ? readExr(file) : readImageAnyDepth(file);
  if (img.empty()) throw InputError(file.string(), "", "cannot read the image");
  if (img.channels() == 4) {
    cv::Mat rgb;
    cv::cvtColor(img, rgb, cv::COLOR_RGBA2RGB);
    img = rgb;
  }
  if (img.channels() != 1 && img.channels() != 3) throw InputError(file.string(), "", "has " + std::to_string(img.channels()) + " channels; expected 1 or 3");
  if (img.depth() != CV_8U && img.depth() != CV_16U && img.depth() != CV_32F) {
    cv::Mat f;
    img.convertTo(f, CV_32F);
    img = f;
  }
  return img;
}

FuseResult fuseFiles(const std::vector<std::filesystem::path>& files, std::vector<double> z_um, const FuseOptions& opt) {
  opt.validate();
  if (files.size() < 2)
    throw InputError(files.empty() ? "focus fuse" : files[0].string(), "", "a focus stack needs at least 2 images, got " + std::to_string(files.size()));
  const auto t0 = Clock::now();
  std::vector<cv::Mat> slices;
  std::vector<std::string> names;
  for (const auto& f : files) {
    if (opt.cancel) opt.cancel->check();
    cv::Mat img = readSlice(f);
    if (!slices.empty() && img.size() != slices[0].size()) {
      std::ostringstream m;
      m << "images of different sizes: " << img.cols << " x " << img.rows << " here, " << slices[0].cols << " x " << slices[0].rows
        << " in " << names[0];
      throw InputError(f.string(), "", m.str());
    }
    if (!slices.empty() && img.channels() != slices[0].channels())
      throw InputError(f.string(), "", "has " + std::to_string(img.channels()) + " channels, " + names[0] + " has " + std::to_string(slices[0].channels()));
    slices.push_back(std::move(img));
    names.push_back(f.string());
  }
  const double read_s = since(t0);
  FuseResult r = fuseImages(std::move(slices), std::move(z_um), opt, std::move(names));
  r.read_s = read_s;
  return r;
}

FuseResult fuseImages(std::vector<cv::Mat> slices, std::vector<double> z_um, const FuseOptions& opt, std::vector<std::string> names) {
  opt.validate();
  const size_t n = slices.size();
  if (n < 2) throw InputError("focus fuse", "", "a focus stack needs at least 2 images, got " + std::to_string(n));
  if (n > 255) throw InputError("focus fuse", "", "at most 255 slices are supported, got " + std::to_string(n));
  if (names.size() != n) {
    names.clear();
    for (size_t i = 0; i < n; ++i) names.push_back("slice " + std::to_string(i));
  }
  if (z_um.empty())
    for (size_t i = 0; i < n; ++i) z_um.push_back(double(i));
  if (z_um.size() != n) throw InputError("focus fuse", "z_um", "got " + std::to_string(z_um.size()) + " Z values for " + std::to_string(n) + " slices");
  for (size_t i = 0; i < n; ++i) {
    if (slices[i].empty()) throw InputError(names[i], "", "is empty");
    if (slices[i].size() != slices[0].size()) {
      std::ostringstream m;
      m << "images of different sizes: " << slices[i].cols << " x " << slices[i].rows << " here, " << slices[0].cols << " x "
        << slices[0].rows << " in " << names[0];
      throw InputError(names[i], "", m.str());
    }
    if (slices[i].channels() != slices[0].channels()) throw InputError(names[i], "", "has a different number of channels than " + names[0]);
    if (!std::isfinite(z_um[i])) throw InputError(names[i], "z_um", "is not a finite number");
  }
  // Z order.
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return z_um[a] < z_um[b]; });
  for (size_t i = 1; i < n; ++i)
    if (std::abs(z_um[order[i]] - z_um[order[i - 1]]) < 1e-9) {
      std::ostringstream m;
      m << "repeated Z: " << names[order[i - 1]] << " and " << names[order[i]] << " are both at " << z_um[order[i]] << " um";
      throw InputError("focus fuse", "z_um", m.str());
    }
  {
    std::vector<cv::Mat> s2;
    std::vector<double> z2;
    std::vector<std::string> n2;
    for (size_t i : order) s2.push_back(std::move(slices[i])), z2.push_back(z_um[i]), n2.push_back(names[i]);
    slices.swap(s2);
    z_um.swap(z2);
    names.swap(n2);
  }
  FuseResult res;
  res.z_um = z_um;
  res.names = names;
  const int ref = opt.reference < 0 ? int(n / 2) : opt.reference;
  if (ref >= int(n)) throw InputError("focus fuse", "reference", "slice " + std::to_string(ref) + " does not exist (" + std::to_string(n) + " slices)");
  res.reference = ref;
  const int rows = slices[0].rows, cols = slices[0].cols;
  if (rows < 16 || cols < 16) throw InputError(names[0], "", "is too small to fuse (at least 16 x 16 pixels)");
  res.source_depth = slices[size_t(ref)].depth();
  res.white = whiteOf(res.source_depth);

  // Reduced greys for alignment and the white level.
  const auto ta = Clock::now();
  const double f = std::min(1.0, double(opt.align_max_px) / std::max(rows, cols));
  std::vector<cv::Mat> small(n);
  cv::parallel_for_(cv::Range(0, int(n)), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      cv::Mat g = toGrey(slices[size_t(i)]), r;
      if (f < 1) cv::resize(g, r, cv::Size(), f, f, cv::INTER_AREA);
      else r = g;
      r.convertTo(small[size_t(i)], CV_32F, 1.0 / whiteOf(slices[size_t(i)].depth()));
    }
  });
  const double white_norm = std::max(1e-12, percentileOf(small[size_t(ref)], 99.5));
  Plan p;
  p.rows = rows;
  p.cols = cols;
  p.channels = slices[0].channels();
  p.n = int(n);
  p.z = z_um;
  for (size_t i = 0; i < n; ++i) p.scale.push_back(1.0 / whiteOf(slices[i].depth()) / white_norm);
  res.alignment.assign(n, SliceAlignment{});
  p.valid.assign(n, cv::Rect(0, 0, cols, rows));
  if (opt.align) {
    std::vector<cv::Matx33d> W(n, cv::Matx33d::eye());  // reduced reference pixel -> reduced slice pixel
    for (size_t i = 0; i < n; ++i) small[i] *= 1.0 / white_norm;
    // Each slice to its neighbour towards the reference, the pairs in parallel, then chained.
    std::vector<cv::Matx33d> pair(n, cv::Matx33d::eye());
    std::vector<double> rho(n, 1.0);
    auto neighbour = [&](int k) { return k > ref ? k - 1 : k + 1; };
    cv::parallel_for_(cv::Range(0, int(n)), [&](const cv::Range& range) {
      for (int k = range.start; k < range.end; ++k) {
        if (k == ref || (opt.cancel && opt.cancel->cancelled())) continue;
        const std::optional<double> fixed = opt.align_model == AlignModel::Shift ? std::optional<double>(1.0) : std::nullopt;
        pair[size_t(k)] = alignPair(small[size_t(neighbour(k))], small[size_t(k)], &rho[size_t(k)], fixed);
      }
    });
    if (opt.align_model == AlignModel::Auto && n > 2) {
      // A change of magnification with Z is linear in Z over a stack: log s = m (z_k - z_j) for every
      // pair. The pairs' scales that this one m does not explain (defocus blurring an edge on one side
      // moves it in the band-passed copies) are refitted with the model's scale.
      double num = 0, den = 0;
      for (int k = 0; k < int(n); ++k) {
        if (k == ref) continue;
        const double dz = z_um[size_t(k)] - z_um[size_t(neighbour(k))];
        num += dz * std::log(0.5 * (pair[size_t(k)](0, 0) + pair[size_t(k)](1, 1)));
        den += dz * dz;
      }
      const double mz = den > 0 ? num / den : 0.0, rad = 0.5 * std::hypot(small[0].cols, small[0].rows);
      cv::parallel_for_(cv::Range(0, int(n)), [&](const cv::Range& range) {
        for (int k = range.start; k < range.end; ++k) {
          if (k == ref || (opt.cancel && opt.cancel->cancelled())) continue;
          const double s = std::exp(mz * (z_um[size_t(k)] - z_um[size_t(neighbour(k))]));
          if (std::abs(0.5 * (pair[size_t(k)](0, 0) + pair[size_t(k)](1, 1)) - s) * rad < 0.25) continue;
          pair[size_t(k)] = alignPair(small[size_t(neighbour(k))], small[size_t(k)], &rho[size_t(k)], s);
        }
      });
    }
    if (opt.cancel) opt.cancel->check();
    auto step = [&](int k) {
      const int j = neighbour(k);
      res.alignment[size_t(k)].correlation = rho[size_t(k)];
      if (rho[size_t(k)] < opt.min_correlation) {
        std::ostringstream s;
        s.precision(2);
        s << "not enough overlap to align it to " << names[size_t(j)] << " (correlation " << std::fixed << rho[size_t(k)]
          << ", at least " << opt.min_correlation << " needed)";
        throw InputError(names[size_t(k)], "", s.str());
      }
      W[size_t(k)] = pair[size_t(k)] * W[size_t(j)];
    };
    for (int k = ref + 1; k < int(n); ++k) step(k);
    for (int k = ref - 1; k >= 0; --k) step(k);
    const cv::Matx33d up = reduceMap(f).inv(), down = reduceMap(f);
    for (size_t k = 0; k < n; ++k) {
      if (int(k) == ref) continue;
      const cv::Matx33d M = up * W[k] * down;  // full reference pixel -> full slice pixel
      SliceAlignment& a = res.alignment[k];
      a.scale = 0.5 * (M(0, 0) + M(1, 1));
      a.dx_px = M(0, 2);
      a.dy_px = M(1, 2);
      // The reference pixels whose slice pixel lies inside the slice.
      const double x0 = (0 - a.dx_px) / a.scale, x1 = (cols - 1 - a.dx_px) / a.scale;
      const double y0 = (0 - a.dy_px) / a.scale, y1 = (rows - 1 - a.dy_px) / a.scale;
      const int vx0 = std::max(0, int(std::ceil(std::min(x0, x1)))), vx1 = std::min(cols - 1, int(std::floor(std::max(x0, x1))));
      const int vy0 = std::max(0, int(std::ceil(std::min(y0, y1)))), vy1 = std::min(rows - 1, int(std::floor(std::max(y0, y1))));
      const cv::Rect v = (vx1 >= vx0 && vy1 >= vy0) ? cv::Rect(vx0, vy0, vx1 - vx0 + 1, vy1 - vy0 + 1) : cv::Rect();
      const double cover = double(v.area()) / (double(rows) * cols);
      if (cover < opt.min_overlap) {
        std::ostringstream s;
        s << "not enough overlap to align it to " << names[size_t(ref)] << ": aligned, it covers " << int(std::round(100 * cover))
          << " % of the reference frame (at least " << int(std::round(100 * opt.min_overlap)) << " % needed)";
        throw InputError(names[k], "", s.str());
      }
      p.valid[k] = v;
      const double r = 0.5 * std::hypot(cols, rows);
      a.identity = std::abs(a.scale - 1.0) * r + std::hypot(a.dx_px, a.dy_px) < 0.1;
      if (a.identity) {
        p.valid[k] = cv::Rect(0, 0, cols, rows);
        continue;
      }
      cv::Mat warped;
      const cv::Matx23d m23(a.scale, 0, a.dx_px, 0, a.scale, a.dy_px);
      cv::warpAffine(slices[k], warped, cv::Mat(m23), slices[k].size(), cv::INTER_CUBIC | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
      slices[k] = warped;
    }
  }
  small.clear();
  res.align_s = since(ta);

  // Bands.
  const auto tf = Clock::now();
  const int mn = std::min(rows, cols);
  p.levels = opt.levels > 0 ? opt.levels : std::clamp(int(std::floor(std::log2(mn / 16.0))), 1, 5);
  p.unit = 1 << p.levels;
  p.radius = opt.guided_radius_px > 0 ? opt.guided_radius_px : int(std::lround(mn / 200.0));
  p.energy_sigma = opt.energy_sigma_px > 0 ? opt.energy_sigma_px : mn / 500.0;

  p.bands = mn >= 512 ? 3 : 2;
  p.eps = opt.guided_eps;
  const int reach = 2 * p.radius + int(std::ceil(3 * p.energy_sigma)) + (p.bands > 2 ? 12 : 6);
  p.pad = ((2 * p.unit + reach + p.unit - 1) / p.unit) * p.unit;
  int core = opt.tile_rows > 0 ? opt.tile_rows : int(1.0e6 / cols);
  core = std::max(p.unit, (core / p.unit) * p.unit);
  p.core = std::min(core, ((rows + p.unit - 1) / p.unit) * p.unit);
  const int tiles = (rows + p.core - 1) / p.core;
  res.levels = p.levels;
  res.tiles = tiles;
  res.tile_rows = p.core;
  res.image = cv::Mat(rows, cols, CV_32FC(p.channels));
  res.index = cv::Mat(rows, cols, CV_8U);
  res.depth_um = cv::Mat(rows, cols, CV_32F);
  res.confidence = cv::Mat(rows, cols, CV_32F);
  cv::Mat guide(rows, cols, CV_32F), zs;
  std::atomic<int> done{0};
  std::atomic<bool> cancelled{false};
  std::string failure;
  std::mutex fm;
  auto overBands = [&](const std::function<void(int, int)>& band) {
    cv::parallel_for_(cv::Range(0, tiles), [&](const cv::Range& range) {
      for (int t = range.start; t < range.end; ++t) {
        if (cancelled.load() || (opt.cancel && opt.cancel->cancelled())) {
          cancelled = true;
          return;
        }
        try {
          band(t * p.core, std::min(rows, (t + 1) * p.core));
        } catch (const std::exception& e) {
          std::lock_guard l(fm);
          failure = e.what();
          cancelled = true;
          return;
        }
        const int d = ++done;
        if (opt.progress) opt.progress(double(d) / (2 * tiles), "band " + std::to_string(d) + " of " + std::to_string(2 * tiles));
      }
    }, tiles);
    if (!failure.empty()) throw Error("focus fuse", "", failure);
    if (cancelled.load()) throw Cancelled();
  };
  overBands([&](int r0, int r1) { analyseBand(slices, p, r0, r1, res, guide); });
  {
    // Confidence-weighted smoothing of the depth: a normalised convolution (Gaussian) of confidence^2
    // times depth, so that pixels without texture take the depth of the textured ones around them.
    const double sd = opt.depth_smooth_px > 0 ? opt.depth_smooth_px : std::max(2.0, mn / 24.0);
    cv::Mat w = res.confidence.mul(res.confidence), wz = w.mul(res.depth_um), sw, swz;
    cv::GaussianBlur(w, sw, cv::Size(0, 0), sd, sd, cv::BORDER_REFLECT);
    cv::GaussianBlur(wz, swz, cv::Size(0, 0), sd, sd, cv::BORDER_REFLECT);
    zs = res.depth_um.clone();
    for (int y = 0; y < rows; ++y) {
      float* d = zs.ptr<float>(y);
      const float* a = swz.ptr<float>(y);
      const float* b = sw.ptr<float>(y);
      for (int x = 0; x < cols; ++x)
        if (b[x] > 1e-6f) d[x] = a[x] / b[x];
    }
  }
  overBands([&](int r0, int r1) { blendBand(slices, p, r0, r1, guide, zs, res); });
  if (opt.depth) {
    res.depth_um = zs;
  } else {
    res.depth_um.release();
    res.confidence.release();
  }
  // Back to the reference's codes.
  res.image *= white_norm * res.white;
  res.fuse_s = since(tf);
  return res;
}

void writeFused(const std::filesystem::path& file, const FuseResult& r) {
  const std::string ext = lower(file.extension().string());
  if (ext == ".exr") {
    cv::Mat f = r.image * (1.0 / r.white);
    writeExr(file, f, ExrWriteOptions{false});
    return;
  }
  if (ext != ".png" && ext != ".tif" && ext != ".tiff")
    throw InputError(file.string(), "", "unknown output format (use .png, .tif or .exr)");
  const bool eight = r.source_depth == CV_8U;
  cv::Mat out;
  if (eight) r.image.convertTo(out, CV_8U);
  else r.image.convertTo(out, CV_16U, r.source_depth == CV_16U ? 1.0 : 65535.0);
  if (ext == ".png" && eight) return writePng8(file, out);
  if (ext == ".png") return writePng16(file, out);
  if (out.channels() == 3) cv::cvtColor(out, out, cv::COLOR_RGB2BGR);
  writeFileAtomicWith(file, [&](const std::filesystem::path& tmp) {
    std::filesystem::path t = tmp;
    // imwrite picks the codec from the extension.
    const std::filesystem::path named = t.string() + ext;
    if (!cv::imwrite(named.string(), out)) throw IoError(file.string(), "", "cannot write the TIFF image");
    std::filesystem::rename(named, t);
  });
}

double psnrDb(const cv::Mat& reference, const cv::Mat& test, const cv::Mat& mask) {
  if (reference.size() != test.size() || reference.type() != test.type())
    throw InputError("psnr", "", "the images differ in size or type");
  double peak = 0;
  cv::minMaxLoc(reference.reshape(1), nullptr, &peak);
  cv::Mat d;
  cv::absdiff(reference, test, d);
  d = d.mul(d);
  const cv::Scalar s = mask.empty() ? cv::mean(d) : cv::mean(d, mask);
  double mse = 0;
  for (int c = 0; c < reference.channels(); ++c) mse += s[c];
  mse /= reference.channels();
  if (mse <= 0) return 200.0;
  return 10.0 * std::log10(peak * peak / mse);
}

}  // namespace md::focus
