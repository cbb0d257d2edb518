#include "core/calibration/colour_chart.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/color/colour.hpp"
#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/util/error.hpp"

namespace md::calibration {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Candidate {
  Eigen::Vector2d c;  // centroid
  double side = 0;    // mean side of the minimum-area rectangle
  int area = 0;
};

// Square-ish connected regions above each threshold of a half-stop ladder, merged across thresholds
// (the largest region per place: the one nearest the frame's level, where blur moves the edge least).
std::vector<Candidate> findCandidates(const cv::Mat& lum, const ChartOptions& opt) {
  std::vector<float> vals;
  vals.reserve(lum.total());
  for (int r = 0; r < lum.rows; ++r) {
    const float* p = lum.ptr<float>(r);
    for (int c = 0; c < lum.cols; ++c) vals.push_back(p[c]);
  }
  const size_t k = std::min(vals.size() - 1, size_t(0.995 * double(vals.size())));
  std::nth_element(vals.begin(), vals.begin() + long(k), vals.end());
  const double hi = vals[k];
  std::vector<Candidate> all;
  if (!(hi > 0)) return all;
  const int min_area = opt.min_patch_px * opt.min_patch_px;
  const double max_area = double(lum.total()) / 20.0;
  cv::Mat bin, labels, stats, centroids;
  for (int step = 1; step <= 16; ++step) {
    const double t = hi * std::pow(2.0, -0.5 * step);
    cv::compare(lum, t, bin, cv::CMP_GT);
    const int n = cv::connectedComponentsWithStats(bin, labels, stats, centroids, 4, CV_32S);
    for (int i = 1; i < n; ++i) {
      const int area = stats.at<int>(i, cv::CC_STAT_AREA);
      const int x = stats.at<int>(i, cv::CC_STAT_LEFT), y = stats.at<int>(i, cv::CC_STAT_TOP);
      const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
      if (area < min_area || area > max_area) continue;
      if (x == 0 || y == 0 || x + w == lum.cols || y + h == lum.rows) continue;  // cut by the border
      std::vector<cv::Point> pts;
      pts.reserve(size_t(area));
      for (int r = y; r < y + h; ++r) {
        const int* lp = labels.ptr<int>(r);
        for (int c = x; c < x + w; ++c)
          if (lp[c] == i) pts.emplace_back(c, r);
      }
      const cv::RotatedRect rr = cv::minAreaRect(pts);
      const double rw = rr.size.width + 1.0, rh = rr.size.height + 1.0;  // pixel extents, not centre spans
      if (std::min(rw, rh) / std::max(rw, rh) < 0.6) continue;
      if (double(area) / (rw * rh) < 0.75) continue;
      Candidate cand;
      cand.c = {centroids.at<double>(i, 0), centroids.at<double>(i, 1)};
      cand.side = 0.5 * (rw + rh);
      cand.area = area;
      all.push_back(cand);
    }
  }
  // Merge: one candidate per place, the largest.
  std::sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) { return a.area > b.area; });
  std::vector<Candidate> merged;
  for (const Candidate& a : all) {
    bool dup = false;
    for (const Candidate& m : merged)
      if ((a.c - m.c).norm() < 0.5 * m.side) dup = true;
    if (!dup) merged.push_back(a);
  }
  return merged;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(m), v.end());
  return v[m];
}

struct Grid {
  Eigen::Vector2d o, a, b;  // pixel = o + i a + j b
  Eigen::Vector2d at(double i, double j) const { return o + i * a + j * b; }
};

// Least-squares affine grid through the candidates with their integer (i, j).
bool fitGrid(const std::vector<Candidate>& cs, const std::vector<Eigen::Vector2i>& ij, const std::vector<bool>& use,
             Grid& g) {
  Eigen::MatrixXd A(0, 3);
  std::vector<int> rows;
  for (size_t k = 0; k < cs.size(); ++k)
    if (use[k]) rows.push_back(int(k));
  if (rows.size() < 4) return false;
  A.resize(long(rows.size()), 3);
  Eigen::MatrixXd B(long(rows.size()), 2);
  for (size_t r = 0; r < rows.size(); ++r) {
    const int k = rows[r];
    A.row(long(r)) << 1.0, ij[size_t(k)].x(), ij[size_t(k)].y();
    B.row(long(r)) = cs[size_t(k)].c.transpose();
  }
  const Eigen::MatrixXd X = A.colPivHouseholderQr().solve(B);
  g.o = X.row(0).transpose();
  g.a = X.row(1).transpose();
  g.b = X.row(2).transpose();
  return std::isfinite(g.o.sum() + g.a.sum() + g.b.sum());
}

// Reading-order index (0..23) of window cell (i, j) for orientation `o` (0..7) of a W x H window.
// Orientations 0..3 turn the chart by 0, 90, 180, 270 degrees; 4..7 are the mirror images.
int readingIndex(int o, int i, int j, int W, int H) {
  if (o >= 4) i = W - 1 - i;  // mirror along the window's columns
  int col = 0, row = 0;
  switch (o % 4) {
    case 0: col = i, row = j; break;                  // W = 6, H = 4
    case 1: col = j, row = W - 1 - i; break;          // W = 4, H = 6
    case 2: col = W - 1 - i, row = H - 1 - j; break;  // W = 6, H = 4
    default: col = H - 1 - j, row = i; break;         // W = 4, H = 6
  }
  if (col < 0 || col >= 6 || row < 0 || row >= 4) return -1;
  return row * 6 + col;
}

// Robust mean and spread of one channel's values: the mean of the middle 60 %, 1.4826 MAD.
void robustStats(std::vector<double>& v, double& mean, double& spread) {
  if (v.empty()) {
    mean = spread = 0;
    return;
  }
  std::sort(v.begin(), v.end());
  const size_t n = v.size(), lo = size_t(0.2 * double(n)), hi = std::max(lo + 1, n - size_t(0.2 * double(n)));
  mean = std::accumulate(v.begin() + long(lo), v.begin() + long(hi), 0.0) / double(hi - lo);
  const double med = v[n / 2];
  std::vector<double> dev(n);
  for (size_t k = 0; k < n; ++k) dev[k] = std::abs(v[k] - med);
  spread = 1.4826 * median(dev);
}

std::string describe(const std::vector<Candidate>& cs) {
  std::ostringstream s;
  s << cs.size() << " patch-like region" << (cs.size() == 1 ? "" : "s");
  return s.str();
}

}  // namespace

ChartDetection detectColorChecker(const cv::Mat& rgb, const std::string& where, const ChartOptions& opt) {
  if (rgb.empty() || rgb.type() != CV_32FC3) throw InputError(where, "", "a ColorChecker needs a colour (3-channel) image");
  if (!(opt.sample_fraction > 0 && opt.sample_fraction <= 1)) throw InputError(where, "sample_fraction", "must be in (0, 1]");
  auto notFound = [&](const std::string& why) {
    return InputError(where, "", "no ColorChecker found (24 patches in a 6 x 4 grid on a dark frame): " + why);
  };
  // Luminance (non-finite and negative values as 0), lightly smoothed against noise.
  cv::Mat lum(rgb.size(), CV_32F);
  for (int r = 0; r < rgb.rows; ++r) {
    const auto* p = rgb.ptr<cv::Vec3f>(r);
    float* q = lum.ptr<float>(r);
    for (int c = 0; c < rgb.cols; ++c) {
      const float y = 0.2126f * p[c][0] + 0.7152f * p[c][1] + 0.0722f * p[c][2];
      q[c] = std::isfinite(y) && y > 0 ? y : 0.f;
    }
  }
  cv::GaussianBlur(lum, lum, cv::Size(0, 0), 0.8);

  std::vector<Candidate> cs = findCandidates(lum, opt);
  if (cs.size() < size_t(opt.min_found)) throw notFound("only " + describe(cs));
  // Keep the candidates of the common size.
  {
    std::vector<double> sides;
    for (const auto& c : cs) sides.push_back(c.side);
    const double s = median(sides);
    std::erase_if(cs, [&](const Candidate& c) { return c.side < 0.6 * s || c.side > 1.6 * s; });
  }
  if (cs.size() < size_t(opt.min_found)) throw notFound("only " + describe(cs) + " of a common size");

  // Spacing and direction from each candidate's nearest neighbour (directions modulo 90 degrees).
  std::vector<double> nn_dist;
  std::complex<double> dir_sum = 0;
  for (size_t k = 0; k < cs.size(); ++k) {
    double best = 1e300;
    Eigen::Vector2d bd(1, 0);
    for (size_t m = 0; m < cs.size(); ++m) {
      if (m == k) continue;
      const Eigen::Vector2d d = cs[m].c - cs[k].c;
      if (d.norm() < best) best = d.norm(), bd = d;
    }
    nn_dist.push_back(best);
    dir_sum += std::polar(1.0, 4.0 * std::atan2(bd.y(), bd.x()));
  }
  const double pitch0 = median(nn_dist);
  const double theta = std::arg(dir_sum) / 4.0;
  Grid g;
  g.a = pitch0 * Eigen::Vector2d(std::cos(theta), std::sin(theta));
  g.b = pitch0 * Eigen::Vector2d(-std::sin(theta), std::cos(theta));
  {
    // Origin at the candidate nearest the candidates' median position.
    std::vector<double> xs, ys;
    for (const auto& c : cs) xs.push_back(c.c.x()), ys.push_back(c.c.y());
    const Eigen::Vector2d med(median(xs), median(ys));
    size_t best = 0;
    for (size_t k = 1; k < cs.size(); ++k)
      if ((cs[k].c - med).norm() < (cs[best].c - med).norm()) best = k;
    g.o = cs[best].c;
  }
  std::vector<Eigen::Vector2i> ij(cs.size());
  std::vector<bool> use(cs.size(), true);
  for (int iter = 0; iter < 4; ++iter) {
    Eigen::Matrix2d AB;
    AB.col(0) = g.a;
    AB.col(1) = g.b;
    const Eigen::Matrix2d inv = AB.inverse();
    for (size_t k = 0; k < cs.size(); ++k) {
      const Eigen::Vector2d f = inv * (cs[k].c - g.o);
      ij[k] = {int(std::lround(f.x())), int(std::lround(f.y()))};
      const double res = (g.at(ij[k].x(), ij[k].y()) - cs[k].c).norm();
      use[k] = res < 0.25 * std::min(g.a.norm(), g.b.norm());
    }
    if (!fitGrid(cs, ij, use, g)) throw notFound(describe(cs) + ", but no grid through them");
  }
  // Drop candidates off the grid or sharing a cell.
  for (size_t k = 0; k < cs.size(); ++k)
    for (size_t m = 0; m < k; ++m)
      if (use[k] && use[m] && ij[k] == ij[m]) use[k] = use[m] = false;

  // The window of the chart: 6 x 4 or 4 x 6 cells with the most candidates.
  int best_count = -1, W = 0, H = 0;
  Eigen::Vector2i best_origin(0, 0);
  int imin = 1 << 30, imax = -(1 << 30), jmin = 1 << 30, jmax = -(1 << 30);
  for (size_t k = 0; k < cs.size(); ++k)
    if (use[k]) imin = std::min(imin, ij[k].x()), imax = std::max(imax, ij[k].x()), jmin = std::min(jmin, ij[k].y()),
                jmax = std::max(jmax, ij[k].y());
  if (imin > imax) throw notFound(describe(cs) + ", none on a regular grid");
  for (auto [w, h] : {std::pair{6, 4}, std::pair{4, 6}}) {
    for (int i0 = std::min(imin, imax - w + 1); i0 <= std::max(imin, imax - w + 1); ++i0)
      for (int j0 = std::min(jmin, jmax - h + 1); j0 <= std::max(jmin, jmax - h + 1); ++j0) {
        int n = 0;
        for (size_t k = 0; k < cs.size(); ++k)
          if (use[k] && ij[k].x() >= i0 && ij[k].x() < i0 + w && ij[k].y() >= j0 && ij[k].y() < j0 + h) ++n;
        if (n > best_count) best_count = n, W = w, H = h, best_origin = {i0, j0};
      }
  }
  const int span_i = imax - imin + 1, span_j = jmax - jmin + 1;
  if (best_count < 0) {
    std::ostringstream s;
    s << describe(cs) << " on a " << span_i << " x " << span_j << " grid, which does not fit the chart's 6 x 4";
    throw notFound(s.str());
  }
  if (best_count < opt.min_found) {
    std::ostringstream s;
    s << "only " << best_count << " of the 24 patches found on one grid (" << describe(cs) << " in all)";
    throw notFound(s.str());
  }
  // Refit on the window's candidates only, with the window's origin at (0, 0).
  for (size_t k = 0; k < cs.size(); ++k) {
    ij[k] -= best_origin;
    use[k] = use[k] && ij[k].x() >= 0 && ij[k].x() < W && ij[k].y() >= 0 && ij[k].y() < H;
  }
  if (!fitGrid(cs, ij, use, g)) throw notFound("the grid fit failed");
  ChartDetection det;
  det.found = best_count;
  double ss = 0;
  std::vector<double> sides;
  for (size_t k = 0; k < cs.size(); ++k)
    if (use[k]) ss += (g.at(ij[k].x(), ij[k].y()) - cs[k].c).squaredNorm(), sides.push_back(cs[k].side);
  det.grid_rms_px = std::sqrt(ss / std::max(1, best_count));
  const double side = median(sides);
  det.patch_side_px = side;
  if (side < opt.min_patch_px) throw notFound("the patches are smaller than " + std::to_string(opt.min_patch_px) + " px");

  // Sample every cell of the window.
  std::vector<ChartPatchSample> cells(size_t(W * H));
  const Eigen::Vector2d ua = g.a.normalized(), ub = g.b.normalized();
  const double half_a = 0.5 * side, half_b = 0.5 * side;
  const double inner = 0.5 * side * opt.sample_fraction;
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      ChartPatchSample& p = cells[size_t(j * W + i)];
      p.centre_px = g.at(i, j);
      for (size_t k = 0; k < cs.size(); ++k)
        if (use[k] && ij[k] == Eigen::Vector2i(i, j)) p.found = true;
      const Eigen::Vector2d corner_dirs[4] = {-half_a * ua - half_b * ub, half_a * ua - half_b * ub, half_a * ua + half_b * ub,
                                              -half_a * ua + half_b * ub};
      double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
      for (int c = 0; c < 4; ++c) {
        p.corners_px[size_t(c)] = p.centre_px + corner_dirs[c];
        x0 = std::min(x0, p.corners_px[size_t(c)].x()), x1 = std::max(x1, p.corners_px[size_t(c)].x());
        y0 = std::min(y0, p.corners_px[size_t(c)].y()), y1 = std::max(y1, p.corners_px[size_t(c)].y());
      }
      // Pixel extents: a pixel at integer (x, y) covers [x - 0.5, x + 0.5).
      p.rect_px = cv::Rect(cv::Point(int(std::floor(x0 + 0.5)), int(std::floor(y0 + 0.5))),
                           cv::Point(int(std::floor(x1 + 0.5)) + 1, int(std::floor(y1 + 0.5)) + 1));
      const double reach = inner * (std::abs(ua.x()) + std::abs(ua.y()));
      const int sx0 = int(std::floor(p.centre_px.x() - reach)), sx1 = int(std::ceil(p.centre_px.x() + reach));
      const int sy0 = int(std::floor(p.centre_px.y() - reach)), sy1 = int(std::ceil(p.centre_px.y() + reach));
      std::array<std::vector<double>, 3> v;
      int bx0 = 1 << 30, by0 = 1 << 30, bx1 = -(1 << 30), by1 = -(1 << 30);
      for (int y = std::max(0, sy0); y <= std::min(rgb.rows - 1, sy1); ++y)
        for (int x = std::max(0, sx0); x <= std::min(rgb.cols - 1, sx1); ++x) {
          const Eigen::Vector2d d = Eigen::Vector2d(x, y) - p.centre_px;
          if (std::abs(d.dot(ua)) > inner || std::abs(d.dot(ub)) > inner) continue;
          const cv::Vec3f px = rgb.at<cv::Vec3f>(y, x);
          if (!std::isfinite(px[0]) || !std::isfinite(px[1]) || !std::isfinite(px[2])) continue;
          for (int ch = 0; ch < 3; ++ch) v[size_t(ch)].push_back(px[ch]);
          bx0 = std::min(bx0, x), by0 = std::min(by0, y), bx1 = std::max(bx1, x), by1 = std::max(by1, y);
        }
      p.pixels = int(v[0].size());
      if (p.pixels > 0) p.sample_rect_px = cv::Rect(cv::Point(bx0, by0), cv::Point(bx1 + 1, by1 + 1));
      for (int ch = 0; ch < 3; ++ch) robustStats(v[size_t(ch)], p.rgb[ch], p.spread[ch]);
    }
  for (const auto& p : cells)
    if (p.pixels < 4) throw notFound("the grid runs off the image (a patch with fewer than 4 pixels inside it)");

  // Orientation: the one of the eight whose colours a 3 x 3 linear map (least squares) explains best.
  const auto& chart = color::colorChecker24();
  Eigen::MatrixXd ref(24, 3);
  for (int k = 0; k < 24; ++k) ref.row(k) = color::labD50ToLinearSrgb(chart[size_t(k)].lab).transpose();
  std::vector<std::pair<double, int>> scores;
  for (int o = 0; o < 8; ++o) {
    const bool wide = (o % 2) == 0;
    if ((W == 6) != wide) continue;
    Eigen::MatrixXd cam(24, 3);
    for (int j = 0; j < H; ++j)
      for (int i = 0; i < W; ++i) cam.row(readingIndex(o, i, j, W, H)) = cells[size_t(j * W + i)].rgb.transpose();
    const Eigen::MatrixXd M = cam.colPivHouseholderQr().solve(ref);
    const double res = (cam * M - ref).squaredNorm() / ref.squaredNorm();
    scores.emplace_back(res, o);
  }
  std::sort(scores.begin(), scores.end());
  const int o = scores[0].second;
  det.orientation_margin = scores.size() > 1 ? scores[1].first / std::max(scores[0].first, 1e-12) : 0;
  det.mirrored = o >= 4;
  det.patches.resize(24);
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      const int idx = readingIndex(o, i, j, W, H);
      det.patches[size_t(idx)] = cells[size_t(j * W + i)];
      det.patches[size_t(idx)].index = idx + 1;
    }
  // The chart's row direction: patch 1 to patch 6.
  const Eigen::Vector2d row_dir = det.patches[5].centre_px - det.patches[0].centre_px;
  det.rotation_deg = std::atan2(row_dir.y(), row_dir.x()) * 180.0 / kPi;
  det.pitch_px = row_dir.norm() / 5.0;
  // Outline corners clockwise from the patch's top-left as the chart reads.
  const Eigen::Vector2d ra = row_dir.normalized();
  const Eigen::Vector2d rb = (det.patches[18].centre_px - det.patches[0].centre_px).normalized();
  for (auto& p : det.patches) {
    p.corners_px = {p.centre_px - half_a * ra - half_b * rb, p.centre_px + half_a * ra - half_b * rb,
                    p.centre_px + half_a * ra + half_b * rb, p.centre_px - half_a * ra + half_b * rb};
  }
  if (det.orientation_margin < 2.0)
    det.warnings.push_back("the chart's orientation is uncertain (second-best orientation explains the colours nearly as well)");
  if (det.mirrored) det.warnings.push_back("the chart appears mirrored in the image");
  if (det.patch_side_px < 8)
    det.warnings.push_back("small patches (" + std::to_string(int(std::lround(det.patch_side_px))) +
                           " px): the sampled inner parts are a few pixels");
  return det;
}

cv::Mat readLinearColourImage(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw IoError(path.string(), "", "no such file");
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  cv::Mat img;
  if (ext == ".exr") {
    img = readExr(path);
  } else {
    const cv::Mat raw = readImageAnyDepth(path);
    if (raw.depth() == CV_8U)
      throw InputError(path.string(), "", "an 8-bit image is gamma-encoded, not linear: give OpenEXR or a 16-bit PNG or TIFF");
    if (raw.depth() == CV_16U)
      raw.convertTo(img, CV_32F, 1.0 / 65535.0);
    else
      raw.convertTo(img, CV_32F);
  }
  if (img.channels() != 3) throw InputError(path.string(), "", "a colour chart needs an RGB image, this one has " +
                                                                   std::to_string(img.channels()) + " channel(s)");
  return img;
}

}  // namespace md::calibration
