#include "core/evaluation/brdf_compare.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/util/error.hpp"

namespace md::eval {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector3d polar(double theta_deg, double phi_deg) {
  const double t = theta_deg * kDeg, p = phi_deg * kDeg;
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

// Best one-to-one assignment rows -> columns maximising the sum of score(r, c) (rows <= 12 exact).
std::vector<int> assign(const cv::Mat& score) {
  const int R = score.rows, C = score.cols;
  std::vector<int> out(static_cast<size_t>(R), -1);
  if (R == 0 || C == 0) return out;
  if (R <= C && C <= 16) {
    // DP over rows with the set of used columns.
    const size_t S = size_t(1) << C;
    const double neg = -std::numeric_limits<double>::infinity();
    std::vector<std::vector<double>> best(static_cast<size_t>(R) + 1, std::vector<double>(S, neg));
    std::vector<std::vector<int>> choice(static_cast<size_t>(R) + 1, std::vector<int>(S, -1));
    best[0][0] = 0;
    for (int r = 0; r < R; ++r)
      for (size_t s = 0; s < S; ++s) {
        if (best[static_cast<size_t>(r)][s] == neg) continue;
        for (int c = 0; c < C; ++c) {
          if (s & (size_t(1) << c)) continue;
          const size_t t = s | (size_t(1) << c);
          const double v = best[static_cast<size_t>(r)][s] + score.at<double>(r, c);
          if (v > best[static_cast<size_t>(r) + 1][t]) {
            best[static_cast<size_t>(r) + 1][t] = v;
            choice[static_cast<size_t>(r) + 1][t] = c;
          }
        }
      }
    size_t s = 0;
    double bv = neg;
    for (size_t t = 0; t < S; ++t)
      if (best[static_cast<size_t>(R)][t] > bv) {
        bv = best[static_cast<size_t>(R)][t];
        s = t;
      }
    for (int r = R; r > 0; --r) {
      const int c = choice[static_cast<size_t>(r)][s];
      out[static_cast<size_t>(r) - 1] = c;
      s &= ~(size_t(1) << c);
    }
    return out;
  }
  if (C < R && R <= 16) {
    const std::vector<int> t = assign(score.t());
    for (int c = 0; c < C; ++c)
      if (t[static_cast<size_t>(c)] >= 0) out[static_cast<size_t>(t[static_cast<size_t>(c)])] = c;
    return out;
  }
  // Greedy: repeatedly take the largest remaining entry.
  std::vector<bool> rowUsed(static_cast<size_t>(R)), colUsed(static_cast<size_t>(C));
  for (int n = 0; n < std::min(R, C); ++n) {
    double bv = -1;
    int br = -1, bc = -1;
    for (int r = 0; r < R; ++r)
      for (int c = 0; c < C; ++c)
        if (!rowUsed[static_cast<size_t>(r)] && !colUsed[static_cast<size_t>(c)] && score.at<double>(r, c) > bv) {
          bv = score.at<double>(r, c);
          br = r;
          bc = c;
        }
    rowUsed[static_cast<size_t>(br)] = colUsed[static_cast<size_t>(bc)] = true;
    out[static_cast<size_t>(br)] = bc;
  }
  return out;
}

void checkMaps(const cv::Mat& weights, const cv::Mat& ids, const cv::Mat& mask, int M) {
  if (weights.empty() || weights.depth() != CV_32F) throw InputError("material matching", "weights", "expected float weights");
  if (ids.type() != CV_8UC1 || ids.size() != weights.size())
    throw InputError("material matching", "material_ids", "expected CV_8UC1 of the weights' size");
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != weights.size()))
    throw InputError("material matching", "mask", "expected CV_8UC1 of the weights' size");
  if (M <= 0) throw InputError("material matching", "materials", "no materials");
}

}  // namespace

cv::Mat meanWeightsPerMaterial(const cv::Mat& weights, const cv::Mat& ids, int M, const cv::Mat& mask) {
  checkMaps(weights, ids, mask, M);
  const int K = weights.channels();
  cv::Mat sum(K, M, CV_64F, cv::Scalar(0)), count(1, M, CV_64F, cv::Scalar(0));
  for (int r = 0; r < weights.rows; ++r) {
    const float* w = weights.ptr<float>(r);
    const uchar* id = ids.ptr<uchar>(r);
    for (int c = 0; c < weights.cols; ++c) {
      if ((!mask.empty() && !mask.at<uchar>(r, c)) || id[c] >= M) continue;
      for (int k = 0; k < K; ++k) {
        const float v = w[static_cast<size_t>(c) * K + k];
        if (std::isfinite(v)) sum.at<double>(k, id[c]) += v;
      }
      count.at<double>(0, id[c]) += 1;
    }
  }
  for (int m = 0; m < M; ++m)
    for (int k = 0; k < K; ++k) sum.at<double>(k, m) = count.at<double>(0, m) > 0 ? sum.at<double>(k, m) / count.at<double>(0, m) : 0;
  return sum;
}

Matching matchBasesToMaterials(const cv::Mat& weights, const cv::Mat& ids, int M, const cv::Mat& mask) {
  checkMaps(weights, ids, mask, M);
  const int K = weights.channels();
  Matching out;
  out.overlap = cv::Mat(K, M, CV_64F, cv::Scalar(0));
  for (int r = 0; r < weights.rows; ++r) {
    const float* w = weights.ptr<float>(r);
    const uchar* id = ids.ptr<uchar>(r);
    for (int c = 0; c < weights.cols; ++c) {
      if ((!mask.empty() && !mask.at<uchar>(r, c)) || id[c] >= M) continue;
      int best = -1;
      float bv = 0;
      for (int k = 0; k < K; ++k) {
        const float v = w[static_cast<size_t>(c) * K + k];
        if (std::isfinite(v) && v > bv) {
          bv = v;
          best = k;
        }
      }
      ++out.pixels;
      if (best >= 0) out.overlap.at<double>(best, id[c]) += 1;
    }
  }
  out.basis_to_material = assign(out.overlap);
  out.material_to_basis.assign(static_cast<size_t>(M), -1);
  double matched = 0, majority = 0;
  for (int k = 0; k < K; ++k) {
    const int m = out.basis_to_material[static_cast<size_t>(k)];
    if (m >= 0) {
      out.material_to_basis[static_cast<size_t>(m)] = k;
      matched += out.overlap.at<double>(k, m);
    }
    double mx = 0;
    for (int j = 0; j < M; ++j) mx = std::max(mx, out.overlap.at<double>(k, j));
    majority += mx;
  }
  if (out.pixels > 0) {
    out.agreement = matched / static_cast<double>(out.pixels);
    out.agreement_majority = majority / static_cast<double>(out.pixels);
  }
  return out;
}

const std::vector<DirectionPair>& comparisonDirections() {
  static const std::vector<DirectionPair> pairs = [] {
    std::vector<DirectionPair> p;
    for (int ti = 0; ti <= 70; ti += 10)
      for (int to = 0; to <= 70; to += 10)
        for (int ph = 0; ph <= 180; ph += 45) {
          if ((ti == 0 || to == 0) && ph > 0) continue;  // azimuth is meaningless at the pole
          // Light at azimuth 180 (the -x side), view at azimuth 180 + phi: phi = 0 puts the view
          // on the light's side (back-scattering), phi = 180 is the forward (specular) plane.
          p.push_back({polar(to, 180.0 + ph), polar(ti, 180.0)});
        }
    return p;
  }();
  return pairs;
}

double relativeRmsError(const LocalBrdf& est, const LocalBrdf& truth, const std::vector<DirectionPair>& pairs,
                        const std::vector<int>& channelsIn) {
  const std::vector<int> channels = channelsIn.empty() ? std::vector<int>{0, 1, 2} : channelsIn;
  double num = 0, den = 0;
  for (const auto& d : pairs) {
    const Eigen::Vector3d a = est(d.o, d.i), b = truth(d.o, d.i);
    for (int c : channels) {
      num += (a[c] - b[c]) * (a[c] - b[c]);
      den += b[c] * b[c];
    }
  }
  if (!(den > 0)) return num > 0 ? std::numeric_limits<double>::infinity() : 0.0;
  return std::sqrt(num / den);
}

std::vector<DirectionPair> slicePairs(const SliceSpec& s) {
  if (!(s.step_deg > 0) || s.to_deg < s.from_deg || s.from_deg < -89.9 || s.to_deg > 89.9)
    throw InputError("slice", "range", "needs -90 < from <= to < 90 and a positive step");
  std::vector<DirectionPair> out;
  const Eigen::Vector3d i(-std::sin(s.theta_i_deg * kDeg), 0, std::cos(s.theta_i_deg * kDeg));
  const int n = static_cast<int>(std::floor((s.to_deg - s.from_deg) / s.step_deg + 1e-9)) + 1;
  for (int j = 0; j < n; ++j) {
    const double t = (s.from_deg + j * s.step_deg) * kDeg;
    out.push_back({Eigen::Vector3d(std::sin(t), 0, std::cos(t)), i});
  }
  return out;
}

std::vector<double> sliceValues(const LocalBrdf& f, const SliceSpec& spec) {
  std::vector<double> out;
  for (const auto& d : slicePairs(spec)) out.push_back(f(d.o, d.i)[spec.channel]);
  return out;
}

SliceError sliceError(const LocalBrdf& est, const LocalBrdf& truth, const SliceSpec& spec) {
  const auto a = sliceValues(est, spec), b = sliceValues(truth, spec);
  double num = 0, den = 0, lg = 0, numC = 0, denC = 0, numM = 0, denM = 0;
  for (size_t j = 0; j < a.size(); ++j) {
    const double e2 = (a[j] - b[j]) * (a[j] - b[j]), t2 = b[j] * b[j];
    num += e2;
    den += t2;
    const double t = spec.from_deg + spec.step_deg * static_cast<double>(j);
    if (std::abs(t) <= 10.0) numC += e2, denC += t2;
    if (t > 20.0) numM += e2, denM += t2;
    const double d = std::log10(std::max(a[j], 0.0) + 1e-3) - std::log10(std::max(b[j], 0.0) + 1e-3);
    lg += d * d;
  }
  SliceError e;
  auto rel = [](double n, double d) {
    return d > 0 ? std::sqrt(n / d) : (n > 0 ? std::numeric_limits<double>::infinity() : 0.0);
  };
  e.relative_rms = rel(num, den);
  e.central_relative_rms = rel(numC, denC);
  e.mirror_side_relative_rms = rel(numM, denM);
  e.log_rms = a.empty() ? 0 : std::sqrt(lg / static_cast<double>(a.size()));
  return e;
}

double normalDeviationDeg(const cv::Mat& normals, const cv::Mat& mask) {
  if (normals.type() != CV_32FC3) throw InputError("normal deviation", "normals", "expected CV_32FC3");
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != normals.size()))
    throw InputError("normal deviation", "mask", "expected CV_8UC1 of the normals' size");
  std::vector<Eigen::Vector3d> ns;
  ns.reserve(normals.total());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int r = 0; r < normals.rows; ++r)
    for (int c = 0; c < normals.cols; ++c) {
      if (!mask.empty() && !mask.at<uchar>(r, c)) continue;
      const cv::Vec3f v = normals.at<cv::Vec3f>(r, c);
      Eigen::Vector3d n(v[0], v[1], v[2]);
      const double l = n.norm();
      if (!std::isfinite(l) || l < 1e-9) continue;
      n /= l;
      ns.push_back(n);
      sum += n;
    }
  if (ns.empty() || sum.norm() < 1e-12) throw InputError("normal deviation", "normals", "no valid normals");
  const Eigen::Vector3d mean = sum.normalized();
  double acc = 0;
  for (const auto& n : ns) {
    const double a = std::acos(std::clamp(n.dot(mean), -1.0, 1.0));
    acc += a * a;
  }
  return std::sqrt(acc / static_cast<double>(ns.size())) / kDeg;
}

LinearFit linearFit(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 2) throw InputError("linear fit", "", "needs at least two (x, y) pairs");
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (size_t j = 0; j < x.size(); ++j) {
    mx += x[j] / n;
    my += y[j] / n;
  }
  double sxx = 0, sxy = 0, syy = 0;
  for (size_t j = 0; j < x.size(); ++j) {
    sxx += (x[j] - mx) * (x[j] - mx);
    sxy += (x[j] - mx) * (y[j] - my);
    syy += (y[j] - my) * (y[j] - my);
  }
  LinearFit f;
  f.n = static_cast<int>(x.size());
  if (!(sxx > 0)) throw InputError("linear fit", "x", "all x values are equal");
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  double ssr = 0;
  for (size_t j = 0; j < x.size(); ++j) {
    const double e = y[j] - (f.slope * x[j] + f.intercept);
    ssr += e * e;
  }
  f.r2 = syy > 0 ? 1.0 - ssr / syy : 1.0;
  return f;
}

}  // namespace md::eval
