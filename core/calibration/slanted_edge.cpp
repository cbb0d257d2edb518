#include "core/calibration/slanted_edge.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/core.hpp>
#include <sstream>
#include <stdexcept>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/util/error.hpp"

namespace md::calibration {
namespace {

using Vec = std::vector<double>;
constexpr double kPi = std::numbers::pi;

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << std::fixed << v;
  return s.str();
}

// sfrmat's Hamming window of n samples centred on `mid` (a 1-based position), reaching the edge of the
// array on the longer side.
Vec hammingWindow(int n, double mid) {
  Vec w(static_cast<size_t>(n));
  const double m = mid + 0.5;
  const double wid = std::max(m - 1.0, double(n) - m);
  for (int i = 1; i <= n; ++i) w[size_t(i - 1)] = 0.54 + 0.46 * std::cos(kPi * (double(i) - m) / wid);
  return w;
}

// 1-based centroid of x; 0 when x sums to (almost) nothing.
double centroid1(const Vec& x) {
  double s = 0, sa = 0, si = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    s += x[i];
    sa += std::abs(x[i]);
    si += double(i + 1) * x[i];
  }
  if (!(s > 1e-6 * sa) || s == 0) return 0;
  return si / s;
}

// Least-squares line loc = slope * index + offset over index 0..n-1.
std::pair<double, double> fitLine(const Vec& loc) {
  const double n = double(loc.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < loc.size(); ++i) {
    const double x = double(i);
    sx += x, sy += loc[i], sxx += x * x, sxy += x * loc[i];
  }
  const double den = n * sxx - sx * sx;
  const double slope = den != 0 ? (n * sxy - sx * sy) / den : 0;
  return {slope, (sy - slope * sx) / n};
}

// Row derivative with the 2-tap filter (f0, f1): d[j] = f0 a[j] + f1 a[j-1], d[0] = d[1].
Vec rowDerivative(const double* a, int n, double f0, double f1) {
  Vec d(size_t(n), 0.0);
  for (int j = 1; j < n; ++j) d[size_t(j)] = f0 * a[j] + f1 * a[j - 1];
  if (n > 1) d[0] = d[1];
  return d;
}

// The LSF from the ESF with the 3-tap filter (f0, 0, f2): c[j] = f0 p[j] + f2 p[j-2], c[1] = c[2], c[0] = 0.
Vec lsfDerivative(const Vec& p, double f0, double f2) {
  const size_t n = p.size();
  Vec c(n, 0.0);
  for (size_t j = 2; j < n; ++j) c[j] = f0 * p[j] + f2 * p[j - 2];
  if (n > 2) c[1] = c[2];
  return c;
}

// Shifts `a` so that the 1-based position `centre` lands on the array's middle (sfrmat's cent).
Vec centre(const Vec& a, double centre) {
  const int n = int(a.size());
  Vec b(a.size(), 0.0);
  const int mid = int(std::round((n + 1) / 2.0));
  const int del = int(std::round(centre - mid));
  if (del > 0) {
    for (int i = 1; i <= n - del; ++i) b[size_t(i - 1)] = a[size_t(i + del - 1)];
  } else {
    for (int i = -del + 1; i <= n; ++i) b[size_t(i - 1)] = a[size_t(i + del - 1)];
  }
  return b;
}

// sfrmat's correction for the response of the 3-tap derivative, limited to [1, 10].
Vec derivativeCorrection(int n) {
  Vec c(size_t(n), 1.0);
  for (int i = 2; i <= n; ++i) {
    const double x = kPi * double(i) / double(n + 1);
    c[size_t(i - 1)] = std::min(std::abs(x / std::sin(x)), 10.0);
  }
  return c;
}

// Projects the rows of `plane` (nlin x npix) along the edge x = slope * y + const into bins of 1/fac
// pixel across it; returns nn = npix * fac bin means. Empty bins take their neighbours' mean.
Vec projectAndBin(const cv::Mat& plane, int nlin, double slope, int fac, int* empty_bins) {
  const int npix = plane.cols;
  const int nn = npix * fac;
  long offset = std::lround(double(fac) * (0.0 - double(nlin - 1) * slope));
  const long del = std::labs(offset);
  if (offset > 0) offset = 0;
  const size_t size = size_t(nn + del + 100);
  Vec count(size, 0.0), sum(size, 0.0);
  for (int m = 0; m < nlin; ++m) {
    const double* row = plane.ptr<double>(m);
    for (int n = 0; n < npix; ++n) {
      const long ling = long(std::ceil((double(n) - double(m) * slope) * fac)) - offset;  // 0-based
      if (ling < 0 || ling >= long(size)) continue;
      count[size_t(ling)] += 1;
      sum[size_t(ling)] += row[n];
    }
  }
  const size_t start = size_t(std::lround(0.5 * double(del)));
  Vec point(size_t(nn), 0.0);
  std::vector<char> have(size_t(nn), 0);
  for (int i = 0; i < nn; ++i) {
    const size_t k = start + size_t(i);
    if (k < size && count[k] > 0) {
      point[size_t(i)] = sum[k] / count[k];
      have[size_t(i)] = 1;
    }
  }
  int empty = 0;
  for (int i = 0; i < nn; ++i) {
    if (have[size_t(i)]) continue;
    ++empty;
    int lo = i - 1, hi = i + 1;
    while (lo >= 0 && !have[size_t(lo)]) --lo;
    while (hi < nn && !have[size_t(hi)]) ++hi;
    if (lo >= 0 && hi < nn)
      point[size_t(i)] = point[size_t(lo)] + (point[size_t(hi)] - point[size_t(lo)]) * double(i - lo) / double(hi - lo);
    else if (lo >= 0)
      point[size_t(i)] = point[size_t(lo)];
    else if (hi < nn)
      point[size_t(i)] = point[size_t(hi)];
  }
  if (empty_bins) *empty_bins = empty;
  return point;
}

// |DFT| of x at bins 0..m-1.
Vec dftMagnitude(const Vec& x, int m) {
  const size_t n = x.size();
  std::vector<std::complex<double>> tw(n);
  for (size_t k = 0; k < n; ++k) tw[k] = std::polar(1.0, -2.0 * kPi * double(k) / double(n));
  Vec out(size_t(m), 0.0);
  for (int k = 0; k < m; ++k) {
    std::complex<double> s = 0;
    size_t idx = 0;
    for (size_t j = 0; j < n; ++j) {
      s += x[j] * tw[idx];
      idx += size_t(k);
      if (idx >= n) idx %= n;
    }
    out[size_t(k)] = std::abs(s);
  }
  return out;
}

double robustSigma(std::vector<double> v) {
  if (v.empty()) return 0;
  auto mid = v.begin() + long(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  const double med = *mid;
  for (double& x : v) x = std::abs(x - med);
  std::nth_element(v.begin(), mid, v.end());
  return 1.4826 * *mid;
}

double normalCdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }
double normalPdf(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * kPi); }

std::vector<cv::Mat> toPlanes(const cv::Mat& roiImage) {
  cv::Mat d;
  roiImage.convertTo(d, CV_64F);
  std::vector<cv::Mat> planes;
  cv::split(d, planes);
  return planes;
}

}  // namespace

const ChannelResponse& SlantedEdgeResult::channel(const std::string& name) const {
  for (const auto& c : channels)
    if (c.name == name) return c;
  throw std::out_of_range("no channel '" + name + "' in the slanted-edge result");
}

double SlantedEdgeResult::sparrowPx(const std::string& name) const { return 2.0 * channel(name).psf.sigma_px; }

std::optional<double> frequencyAtLevel(const Vec& frequency, const Vec& mtf, double level, double max_frequency) {
  const size_t n = std::min(frequency.size(), mtf.size());
  for (size_t i = 1; i < n; ++i) {
    if (frequency[i - 1] > max_frequency) break;
    if (mtf[i] < level) {
      if (mtf[i - 1] < level) return std::nullopt;  // already below at the start
      const double t = (mtf[i - 1] - level) / (mtf[i - 1] - mtf[i]);
      const double f = frequency[i - 1] + t * (frequency[i] - frequency[i - 1]);
      if (f > max_frequency) return std::nullopt;
      return f;
    }
  }
  return std::nullopt;
}

GaussianPsf fitGaussianLsf(const Vec& lsf, double spacing_px) {
  GaussianPsf out;
  const int n = int(lsf.size());
  if (n < 8 || !(spacing_px > 0)) return out;
  // The filter's output at j is centred on bin j-1; bin j covers u in (u_j - h, u_j] with h = spacing.
  int peak = 2;
  for (int j = 2; j < n; ++j)
    if (lsf[size_t(j)] > lsf[size_t(peak)]) peak = j;
  const double top = lsf[size_t(peak)];
  if (!(top > 0)) return out;
  auto crossing = [&](int dir) {
    int j = peak;
    while (j + dir >= 2 && j + dir < n && lsf[size_t(j + dir)] > 0.5 * top) j += dir;
    const int k = j + dir;
    if (k < 2 || k >= n) return double(j);
    const double t = (lsf[size_t(j)] - 0.5 * top) / (lsf[size_t(j)] - lsf[size_t(k)]);
    return double(j) + dir * t;
  };
  const double fwhm_bins = std::max(crossing(+1) - crossing(-1), 1.0);
  double sigma = std::max(fwhm_bins * spacing_px / 2.3548, 0.25 * spacing_px);
  const double h = spacing_px;
  double mu = (double(peak) - 1.0) * h;
  double base = 0;
  double amp = 0;  // the model's step; the 3-tap filter's outputs sum to about the ESF's step
  for (double v : lsf) amp += v;
  const double half_range = std::max(6.0 * sigma, 3.0);
  const int j0 = std::max(2, int(std::floor((mu - half_range) / h)) + 1);
  const int j1 = std::min(n - 1, int(std::ceil((mu + half_range) / h)) + 1);
  if (j1 - j0 < 6) return out;
  const double bin_var = h * h / 12.0;

  Eigen::Vector4d p(amp, mu, sigma, base);
  auto residuals = [&](const Eigen::Vector4d& q, Eigen::VectorXd& r, Eigen::MatrixXd* J) {
    const int m = j1 - j0 + 1;
    r.resize(m);
    if (J) J->resize(m, 4);
    const double s = std::sqrt(q[2] * q[2] + bin_var);
    for (int j = j0; j <= j1; ++j) {
      const double z1 = (double(j) * h - q[1]) / s;
      const double z2 = (double(j - 2) * h - q[1]) / s;
      const double dPhi = normalCdf(z1) - normalCdf(z2);
      r[j - j0] = 0.5 * q[0] * dPhi + q[3] - lsf[size_t(j)];
      if (J) {
        const double p1 = normalPdf(z1), p2 = normalPdf(z2);
        (*J)(j - j0, 0) = 0.5 * dPhi;
        (*J)(j - j0, 1) = 0.5 * q[0] * (p2 - p1) / s;
        (*J)(j - j0, 2) = 0.5 * q[0] * (p2 * z2 - p1 * z1) / s * (q[2] / s);
        (*J)(j - j0, 3) = 1.0;
      }
    }
  };
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  residuals(p, r, &J);
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  for (int it = 0; it < 100; ++it) {
    const Eigen::Matrix4d A = J.transpose() * J;
    const Eigen::Vector4d g = J.transpose() * r;
    Eigen::Matrix4d Ad = A;
    for (int k = 0; k < 4; ++k) Ad(k, k) += lambda * std::max(A(k, k), 1e-12);
    const Eigen::Vector4d step = Ad.ldlt().solve(-g);
    Eigen::Vector4d q = p + step;
    q[2] = std::max(std::abs(q[2]), 1e-3 * h);
    Eigen::VectorXd rq;
    residuals(q, rq, nullptr);
    const double cq = rq.squaredNorm();
    if (cq < cost) {
      const bool converged = (cost - cq) < 1e-12 * cost || step.norm() < 1e-10;
      p = q;
      cost = cq;
      lambda = std::max(lambda / 3.0, 1e-9);
      residuals(p, r, &J);
      if (converged) break;
    } else {
      lambda *= 4.0;
      if (lambda > 1e8) break;
    }
  }
  out.amplitude = p[0];
  out.centre_px = p[1];
  out.sigma_px = std::abs(p[2]);
  out.rms_residual = std::sqrt(cost / double(j1 - j0 + 1));
  return out;
}

SlantedEdgeResult measureSlantedEdge(const cv::Mat& image, const SlantedEdgeOptions& opt, const std::string& source) {
  if (image.empty()) throw InputError(source, "", "the image is empty");
  if (image.channels() != 1 && image.channels() != 3)
    throw InputError(source, "", "expected a grey or RGB image, got " + std::to_string(image.channels()) + " channels");
  if (opt.oversampling < 1) throw InputError(source, "oversampling", "must be at least 1");
  const cv::Rect full(0, 0, image.cols, image.rows);
  const cv::Rect roi = opt.roi.value_or(full);
  if (roi.width <= 0 || roi.height <= 0 || (roi & full) != roi)
    throw InputError(source, "roi",
                     "the region " + std::to_string(roi.x) + "," + std::to_string(roi.y) + "," + std::to_string(roi.width) +
                         "," + std::to_string(roi.height) + " is not inside the " + std::to_string(image.cols) + "x" +
                         std::to_string(image.rows) + " image");
  if (roi.width < 16 || roi.height < 16)
    throw InputError(source, "roi", "the region is " + std::to_string(roi.width) + "x" + std::to_string(roi.height) +
                                        " pixels; the slanted-edge method needs at least 16x16");

  SlantedEdgeResult res;
  res.roi = roi;
  res.pitch_um = opt.pitch_um;
  std::vector<cv::Mat> planes = toPlanes(image(roi));
  std::vector<std::string> names;
  if (planes.size() == 3) {
    cv::Mat lum = opt.luminance_weights[0] * planes[0] + opt.luminance_weights[1] * planes[1] +
                  opt.luminance_weights[2] * planes[2];
    planes.push_back(lum);
    names = {"r", "g", "b", "lum"};
  } else {
    names = {"lum"};
  }
  for (const auto& p : planes) {
    if (cv::checkRange(p, true)) continue;
    throw InputError(source, "", "the image has non-finite values inside the region");
  }

  // Turn a horizontal edge vertical (sfrmat's test on the green record, three lines in from each side).
  {
    const cv::Mat& t = planes[planes.size() == 4 ? 1 : 0];
    const int nn = 3;
    const double testv = std::abs(cv::mean(t.row(t.rows - 1 - nn))[0] - cv::mean(t.row(nn - 1))[0]);
    const double testh = std::abs(cv::mean(t.col(t.cols - 1 - nn))[0] - cv::mean(t.col(nn - 1))[0]);
    if (testv > testh) {
      res.horizontal_edge = true;
      for (auto& p : planes) {
        cv::Mat r;
        cv::rotate(p, r, cv::ROTATE_90_COUNTERCLOCKWISE);
        p = r;
      }
    }
  }
  const int nlin = planes[0].rows;
  const int npix = planes[0].cols;

  // Is there an edge? Its step against the pixel noise of the two sides.
  {
    const cv::Mat& t = planes.back();
    const int band = 5;
    const double left = cv::mean(t.colRange(0, band))[0];
    const double right = cv::mean(t.colRange(npix - band, npix))[0];
    std::vector<double> diffs;
    for (int y = 0; y < nlin; ++y) {
      const double* row = t.ptr<double>(y);
      for (int x = 1; x < band; ++x) diffs.push_back(row[x] - row[x - 1]);
      for (int x = npix - band + 1; x < npix; ++x) diffs.push_back(row[x] - row[x - 1]);
    }
    const double noise = robustSigma(diffs) / std::numbers::sqrt2;
    const double step = std::abs(left - right);
    const double scale = std::max({std::abs(left), std::abs(right), 1e-300});
    if (!(step > 1e-9 * scale) || step < 5.0 * noise)
      throw InputError(source, "",
                       "no edge in the region: the two sides differ by " + fmt(step, 4) + " against a pixel noise of " +
                           fmt(noise, 4) + " (the slanted-edge method needs a dark-to-bright edge across the region)");
  }

  // sfrmat's orientation: the derivative filters are signed so the edge rises.
  double tleft = 0, tright = 0;
  for (int y = 0; y < nlin; ++y) {
    const double* row = planes[0].ptr<double>(y);
    for (int x = 0; x < 5; ++x) tleft += row[x];
    for (int x = npix - 6; x < npix; ++x) tright += row[x];
  }
  const double sgn = tleft > tright ? -1.0 : 1.0;
  res.edge_contrast = std::abs((tleft - tright) / (tleft + tright));
  if (!(res.edge_contrast >= 0.2))
    res.warnings.push_back("edge contrast " + fmt(100 * res.edge_contrast, 1) +
                           " % is below 20 %, which can give large errors in the SFR");

  // Edge location per record: windowed centroids of the row derivative, a line, again with the
  // window centred on that line, a line.
  const size_t ncol = planes.size();
  std::vector<std::pair<double, double>> fit(ncol);
  std::vector<double> rms(ncol, 0);
  const Vec win1 = hammingWindow(npix, (npix + 1) / 2.0);
  for (size_t c = 0; c < ncol; ++c) {
    std::vector<Vec> deriv(static_cast<size_t>(nlin));
    Vec loc(static_cast<size_t>(nlin));
    Vec tmp(static_cast<size_t>(npix));
    for (int y = 0; y < nlin; ++y) {
      deriv[size_t(y)] = rowDerivative(planes[c].ptr<double>(y), npix, 0.5 * sgn, -0.5 * sgn);
      for (int x = 0; x < npix; ++x) tmp[size_t(x)] = deriv[size_t(y)][size_t(x)] * win1[size_t(x)];
      loc[size_t(y)] = centroid1(tmp) - 0.5;
    }
    fit[c] = fitLine(loc);
    for (int y = 0; y < nlin; ++y) {
      const double place = fit[c].second + fit[c].first * double(y + 1);
      const Vec win2 = hammingWindow(npix, place);
      for (int x = 0; x < npix; ++x) tmp[size_t(x)] = deriv[size_t(y)][size_t(x)] * win2[size_t(x)];
      loc[size_t(y)] = centroid1(tmp) - 0.5;
    }
    fit[c] = fitLine(loc);
    double ss = 0;
    for (int y = 0; y < nlin; ++y) {
      const double e = loc[size_t(y)] - (fit[c].second + fit[c].first * y);
      ss += e * e;
    }
    rms[c] = std::sqrt(ss / nlin);
  }

  const double slope = fit[0].first;
  res.edge_angle_deg = std::atan(std::abs(slope)) * 180.0 / kPi;
  const std::string axis = res.horizontal_edge ? "horizontal" : "vertical";
  if (!(res.edge_angle_deg >= opt.min_angle_deg && res.edge_angle_deg <= opt.max_angle_deg))
    throw InputError(source, "edge",
                     "the edge is " + fmt(res.edge_angle_deg, 2) + " degrees from " + axis +
                         "; the slanted-edge method needs " + fmt(opt.min_angle_deg, 1) + " to " +
                         fmt(opt.max_angle_deg, 1) + " degrees (tilt the target or choose another edge)");
  {
    const double a = fit[0].second, b = fit[0].second + slope * (nlin - 1);
    if (std::min(a, b) < 2.0 || std::max(a, b) > npix - 1.0)
      throw InputError(source, "roi",
                       "the edge leaves the region (from column " + fmt(a, 1) + " to " + fmt(b, 1) + " of " +
                           std::to_string(npix) + " across the edge); choose a region that holds it from end to end");
  }
  if (res.edge_angle_deg < 3.5)
    res.warnings.push_back("the edge is only " + fmt(res.edge_angle_deg, 2) +
                           " degrees off the axis; sfrmat3 warns below 3.5 degrees (about 5 is best)");
  if (rms[0] > std::max(1.0, 0.05 * npix))
    res.warnings.push_back("the edge locations scatter by " + fmt(rms[0], 2) + " px about the fitted line");

  // A whole number of phase cycles (ISO 12233), from the first record's slope.
  const double cycles = std::floor(double(nlin) * std::abs(slope));
  if (cycles < 1)
    throw InputError(source, "roi",
                     "the region's " + std::to_string(nlin) + " lines along the edge do not span one pixel of its slant (" +
                         fmt(res.edge_angle_deg, 2) + " degrees); it needs at least " +
                         std::to_string(int(std::ceil(1.0 / std::abs(slope)))) + " lines");
  const int nlin1 = std::min(nlin, int(std::lround(cycles / std::abs(slope))));
  res.rows_used = nlin1;

  const int nbin = opt.oversampling;
  const double del = std::cos(std::atan(slope));
  res.esf_spacing_px = del / nbin;
  const int nn = npix * nbin;
  const int nn2 = nn / 2 + 1;
  const Vec dcorr = derivativeCorrection(nn2);
  const int nn2out = int(std::lround(nn2 / 2.0));
  res.frequency.resize(size_t(nn2out));
  for (int i = 0; i < nn2out; ++i) res.frequency[size_t(i)] = double(nbin) * i / (del * nn);
  const Vec win = hammingWindow(nn, (nn + 1) / 2.0);
  const double nyquist = 0.5 / del;

  int worst_empty = 0;
  for (size_t c = 0; c < ncol; ++c) {
    ChannelResponse ch;
    ch.name = names[c];
    ch.edge_slope = fit[c].first;
    ch.edge_offset = fit[c].second;
    int empty = 0;
    ch.esf = projectAndBin(planes[c], nlin1, fit[c].first, nbin, &empty);
    worst_empty = std::max(worst_empty, empty);
    ch.lsf = lsfDerivative(ch.esf, 0.5 * sgn, -0.5 * sgn);
    Vec lsfc = centre(ch.lsf, std::round(centroid1(ch.lsf)));
    for (int i = 0; i < nn; ++i) lsfc[size_t(i)] *= win[size_t(i)];
    const Vec mag = dftMagnitude(lsfc, nn2);
    ch.mtf.resize(size_t(nn2out));
    for (int i = 0; i < nn2out; ++i)
      ch.mtf[size_t(i)] = mag[0] > 0 ? mag[size_t(i)] / mag[0] * dcorr[size_t(i)] : 0.0;
    ch.mtf50 = frequencyAtLevel(res.frequency, ch.mtf, 0.5, 1.1 * nyquist);
    if (!ch.mtf50)
      res.warnings.push_back("the " + ch.name + " MTF stays above 0.5 up to 1.1x Nyquist: no MTF50");
    ch.psf = fitGaussianLsf(ch.lsf, res.esf_spacing_px);
    res.channels.push_back(std::move(ch));
  }
  if (worst_empty > 0)
    res.warnings.push_back(std::to_string(worst_empty) +
                           " of the oversampled bins received no pixel (filled from their neighbours): the edge "
                           "angle samples too few phases or the region has too few lines");
  return res;
}

SlantedEdgeResult measureSlantedEdgeFile(const std::filesystem::path& path, const SlantedEdgeOptions& opt) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  if (!std::filesystem::exists(path)) throw IoError(path.string(), "", "no such file");
  const cv::Mat image = ext == ".exr" ? readExr(path) : readImageAnyDepth(path);
  return measureSlantedEdge(image, opt, path.string());
}

nlohmann::json toJson(const SlantedEdgeResult& r) {
  using nlohmann::json;
  const bool have_pitch = r.pitch_um > 0;
  json mtf50 = json::object(), mtf50_mm = json::object(), sigma_px = json::object(), sigma_um = json::object(),
       sparrow_px = json::object(), sparrow_um = json::object(), curves = json::object();
  curves["frequency"] = r.frequency;
  for (const char* name : {"lum", "r", "g", "b"}) {
    const ChannelResponse* ch = nullptr;
    for (const auto& c : r.channels)
      if (c.name == name) ch = &c;
    if (!ch) {
      mtf50[name] = nullptr, sigma_px[name] = nullptr, sparrow_px[name] = nullptr;
      if (have_pitch) mtf50_mm[name] = nullptr, sigma_um[name] = nullptr, sparrow_um[name] = nullptr;
      continue;
    }
    mtf50[name] = ch->mtf50 ? json(*ch->mtf50) : json(nullptr);
    sigma_px[name] = ch->psf.sigma_px;
    sparrow_px[name] = 2.0 * ch->psf.sigma_px;
    if (have_pitch) {
      mtf50_mm[name] = ch->mtf50 ? json(*ch->mtf50 / (r.pitch_um * 1e-3)) : json(nullptr);
      sigma_um[name] = ch->psf.sigma_px * r.pitch_um;
      sparrow_um[name] = 2.0 * ch->psf.sigma_px * r.pitch_um;
    }
    curves[name] = ch->mtf;
  }
  json j;
  j["roi"] = {r.roi.x, r.roi.y, r.roi.width, r.roi.height};
  j["edge"] = {{"angle_deg", r.edge_angle_deg},
               {"orientation", r.horizontal_edge ? "horizontal" : "vertical"},
               {"contrast", r.edge_contrast},
               {"rows_used", r.rows_used}};
  j["frequency_unit"] = "cycles/pixel";
  j["mtf50"] = mtf50;
  j["psf_sigma_px"] = sigma_px;
  j["sparrow_px"] = sparrow_px;
  j["pitch_um"] = have_pitch ? json(r.pitch_um) : json(nullptr);
  j["mtf50_cycles_per_mm"] = have_pitch ? mtf50_mm : json(nullptr);
  j["psf_sigma_um"] = have_pitch ? sigma_um : json(nullptr);
  j["sparrow_um"] = have_pitch ? sparrow_um : json(nullptr);
  j["esf_spacing_px"] = r.esf_spacing_px;
  j["curves"] = curves;
  j["warnings"] = r.warnings;
  return j;
}

}  // namespace md::calibration
