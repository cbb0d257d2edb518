#include "core/svbrdf/model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace md::svbrdf {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kBinRad = kPi / 180.0;  // 1 degree

// Fine quadrature over theta_h in [0, pi/2] (midpoint rule) for the NDF integrals.
constexpr int kQuad = 720;

struct Quadrature {
  std::array<double, kQuad> theta{};
  std::array<double, kQuad> weight{};  // sin(theta) dtheta
  std::array<double, kQuad> cosw{};    // cos(theta) sin(theta) dtheta
  // phiIntegral[k][s] = integral over phi in [0, 2pi] of max(0, k.h) for k at bin centre k, h at theta[s]
  std::vector<std::array<double, kQuad>> phiIntegral;
  Quadrature() {
    const double d = (kPi / 2) / kQuad;
    for (int s = 0; s < kQuad; ++s) {
      theta[s] = (s + 0.5) * d;
      weight[s] = std::sin(theta[s]) * d;
      cosw[s] = std::cos(theta[s]) * weight[s];
    }
    phiIntegral.resize(kNdfBins);
    for (int k = 0; k < kNdfBins; ++k) {
      const double tk = ndfBinCentre_rad(k);
      for (int s = 0; s < kQuad; ++s) {
        // k.h = a cos(phi) + b
        const double a = std::sin(tk) * std::sin(theta[s]);
        const double b = std::cos(tk) * std::cos(theta[s]);
        double v;
        if (b >= a) {
          v = 2 * kPi * b;
        } else {
          const double phi0 = std::acos(std::clamp(-b / a, -1.0, 1.0));
          v = 2 * (a * std::sin(phi0) + b * phi0);
        }
        phiIntegral[k][s] = v;
      }
    }
  }
};

const Quadrature& quad() {
  static const Quadrature q;
  return q;
}

bool allZero(const std::array<double, kNdfBins>& t) {
  return std::all_of(t.begin(), t.end(), [](double v) { return v == 0.0; });
}

}  // namespace

double ndfBinCentre_rad(int b) { return (b + 0.5) * kBinRad; }

double tableAt(const std::array<double, kNdfBins>& table, double theta_rad) {
  const double x = theta_rad / kBinRad - 0.5;  // fractional bin index
  if (x <= 0) return table[0];
  const int b = static_cast<int>(x);
  if (b >= kNdfBins - 1) {
    // between the last centre (89.5 deg) and 90 deg: linear to 0
    const double t = std::clamp((x - (kNdfBins - 1)) / 0.5, 0.0, 1.0);
    return table[kNdfBins - 1] * (1 - t);
  }
  const double t = x - b;
  return table[b] * (1 - t) + table[b + 1] * t;
}

double ndfAt(const Basis& b, double theta_h_rad) { return tableAt(b.ndf, theta_h_rad); }

const std::array<double, kNdfBins>& ndfTable(const Basis& b, int c) {
  return b.ndf_per_channel ? b.ndf_rgb[static_cast<size_t>(c)] : b.ndf;
}
const std::array<double, kNdfBins>& shadowingTable(const Basis& b, int c) {
  return b.ndf_per_channel ? b.shadowing_rgb[static_cast<size_t>(c)] : b.shadowing_table;
}

void makePerChannel(Basis& b) {
  if (b.ndf_per_channel) return;
  b.ndf_per_channel = true;
  b.ndf_rgb.fill(b.ndf);
  b.shadowing_rgb.fill(b.shadowing_table);
}

double shadowingAt(const Basis& b, double theta_rad) {
  if (b.shadowing_from_ndf) return tableAt(b.shadowing_table, theta_rad);
  return theta_rad < kPi / 2 ? 1.0 : 0.0;
}

double vgrooveG(const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i) {
  const Eigen::Vector3d h = (o + i).normalized();
  const double oh = o.dot(h);
  if (oh <= 0) return 0;
  const double nh = n.dot(h);
  return std::clamp(std::min(2 * nh * n.dot(o) / oh, 2 * nh * n.dot(i) / oh), 0.0, 1.0);
}

namespace {
// The APS product G1(o) G1(i) from a G1 table.
double apsG(const std::array<double, kNdfBins>& g1, const Eigen::Vector3d& n, const Eigen::Vector3d& o,
            const Eigen::Vector3d& i) {
  const double to = std::acos(std::clamp(n.dot(o), -1.0, 1.0));
  const double ti = std::acos(std::clamp(n.dot(i), -1.0, 1.0));
  return tableAt(g1, to) * tableAt(g1, ti);
}
}  // namespace

double shadowingG(const Basis& b, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i) {
  return b.shadowing_from_ndf ? apsG(b.shadowing_table, n, o, i) : vgrooveG(n, o, i);
}

double shadowingG(const Basis& b, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i, int c) {
  return b.shadowing_from_ndf ? apsG(shadowingTable(b, c), n, o, i) : vgrooveG(n, o, i);
}

std::array<double, kNdfBins> lobeAlbedoWeights(const Basis& b, int c) {
  // Midpoint rule in theta_i (0.025 degree steps: a lobe inside the first bin still gets many
  // points); each point's weight goes to the two bin centres around theta_h = theta_i / 2, as
  // tableAt interpolates (constant below the first centre).
  std::array<double, kNdfBins> q{};
  const int N = 3600;
  const double dth = 0.5 * kPi / N;
  const Eigen::Vector3d n(0, 0, 1);
  for (int j = 0; j < N; ++j) {
    const double ti = (j + 0.5) * dth;
    const Eigen::Vector3d i(std::sin(ti), 0, std::cos(ti));
    // o = n: h halfway between them, cos theta_d = cos(theta_i / 2)
    const double w = 2 * kPi * std::sin(ti) * dth * shadowingG(b, n, n, i, c) / 4 * fresnelFactor(b, std::cos(0.5 * ti));
    const double x = 0.5 * ti / kBinRad - 0.5;
    if (x <= 0) {
      q[0] += w;
      continue;
    }
    const int b0 = static_cast<int>(x);
    const double t = x - b0;
    q[size_t(b0)] += w * (1 - t);
    q[size_t(b0) + 1] += w * t;
  }
  return q;
}

Eigen::Vector3d directionalAlbedo(const Basis& b) {
  auto lobe = [&](int c) {
    const auto q = lobeAlbedoWeights(b, c);
    const auto& nd = ndfTable(b, c);
    double s = 0;
    for (size_t k = 0; k < size_t(kNdfBins); ++k) s += q[k] * nd[k];
    return s;
  };
  const double mono = b.ndf_per_channel ? 0.0 : lobe(0);  // one lobe for all channels
  Eigen::Vector3d a;
  for (int c = 0; c < 3; ++c) a[c] = b.diffuse_rgb[c] + b.specular * b.fresnel_rgb[c] * (b.ndf_per_channel ? lobe(c) : mono);
  return a;
}

double ndfProjectedIntegral(const std::array<double, kNdfBins>& ndf) {
  const Quadrature& q = quad();
  double s = 0;
  for (int k = 0; k < kQuad; ++k) s += tableAt(ndf, q.theta[k]) * q.cosw[k];
  return 2 * kPi * s;
}

void normaliseNdf(Basis& b) {
  if (b.ndf_per_channel) {
    Eigen::Vector3d scale;
    for (int c = 0; c < 3; ++c) {
      auto& t = b.ndf_rgb[static_cast<size_t>(c)];
      const double I = ndfProjectedIntegral(t);
      if (!(I > 0) || !std::isfinite(I)) {
        t.fill(0.0);
        scale[c] = 0;
        continue;
      }
      for (double& v : t) v /= I;
      scale[c] = b.specular * b.fresnel_rgb[c] * I;
    }
    const double m = scale.maxCoeff();
    b.specular = m > 0 ? m : 0.0;
    b.fresnel_rgb = m > 0 ? Eigen::Vector3d(scale / m) : Eigen::Vector3d::Ones();
    // the mean of the normalised tables (channels without a lobe left out) is normalised too
    b.ndf.fill(0.0);
    int n = 0;
    for (int c = 0; c < 3; ++c)
      if (scale[c] > 0) {
        for (int j = 0; j < kNdfBins; ++j) b.ndf[static_cast<size_t>(j)] += b.ndf_rgb[static_cast<size_t>(c)][static_cast<size_t>(j)];
        ++n;
      }
    if (n > 0)
      for (double& v : b.ndf) v /= n;
    return;
  }
  const double I = ndfProjectedIntegral(b.ndf);
  if (!(I > 0) || !std::isfinite(I)) {
    b.ndf.fill(0.0);
    b.specular = 0;
    return;
  }
  for (double& v : b.ndf) v /= I;
  b.specular *= I;
}

std::array<double, kNdfBins> shadowingFromNdf(const std::array<double, kNdfBins>& ndfIn) {
  std::array<double, kNdfBins> out{};
  const double I = ndfProjectedIntegral(ndfIn);
  if (!(I > 0)) {
    out.fill(1.0);  // no specular lobe: no microfacet shadowing
    return out;
  }
  const Quadrature& q = quad();
  std::array<double, kQuad> d{};
  for (int s = 0; s < kQuad; ++s) d[s] = tableAt(ndfIn, q.theta[s]) / I * q.weight[s];
  for (int k = 0; k < kNdfBins; ++k) {
    double proj = 0;  // integral <k.h> D(h) dw_h
    for (int s = 0; s < kQuad; ++s) proj += q.phiIntegral[k][s] * d[s];
    const double ck = std::cos(ndfBinCentre_rad(k));
    out[k] = proj > 0 ? std::min(1.0, ck / proj) : 0.0;
  }
  return out;
}

void refreshShadowing(Basis& b) {
  b.shadowing_table = shadowingFromNdf(b.ndf);
  if (b.ndf_per_channel)
    for (int c = 0; c < 3; ++c) b.shadowing_rgb[static_cast<size_t>(c)] = shadowingFromNdf(b.ndf_rgb[static_cast<size_t>(c)]);
  b.shadowing_from_ndf = true;
}

double beckmannNdf(double theta_h_rad, double alpha) {
  if (theta_h_rad >= kPi / 2) return 0;
  const double c = std::cos(theta_h_rad);
  const double t = std::tan(theta_h_rad);
  return std::exp(-(t * t) / (alpha * alpha)) / (kPi * alpha * alpha * c * c * c * c);
}

double beckmannSmithG1(double theta_rad, double alpha) {
  if (theta_rad <= 0) return 1.0;
  if (theta_rad >= kPi / 2) return 0.0;
  const double a = 1.0 / (alpha * std::tan(theta_rad));
  const double lambda = (std::erf(a) - 1.0) / 2.0 + std::exp(-a * a) / (2.0 * a * std::sqrt(kPi));
  return 1.0 / (1.0 + lambda);
}

Basis makeBeckmannBasis(const Eigen::Vector3d& diffuse_rgb, double specular, double alpha,
                        const Eigen::Vector3d& fresnel_rgb, bool derive_g) {
  Basis b;
  b.diffuse_rgb = diffuse_rgb;
  b.specular = specular;
  b.fresnel_rgb = fresnel_rgb;
  for (int k = 0; k < kNdfBins; ++k) b.ndf[k] = beckmannNdf(ndfBinCentre_rad(k), alpha);
  // Tabulation changes the integral slightly: renormalise (keeps specular as given).
  const double I = ndfProjectedIntegral(b.ndf);
  for (double& v : b.ndf) v /= I;
  if (derive_g) refreshShadowing(b);
  return b;
}

BasisTerms basisTerms(const Basis& b, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i) {
  BasisTerms t;
  const double no = n.dot(o), ni = n.dot(i);
  if (no <= 0 || ni <= 0) return t;
  t.diffuse = 1.0 / kPi;
  const Eigen::Vector3d h = (o + i).normalized();
  const double th = std::acos(std::clamp(n.dot(h), -1.0, 1.0));
  const double D = ndfAt(b, th);
  if (D <= 0) return t;
  t.specular_shape = D * shadowingG(b, n, o, i) / (4 * no * ni);
  return t;
}

Eigen::Vector3d evalBasis(const Basis& b, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i) {
  if (b.ndf_per_channel) {
    const double no = n.dot(o), ni = n.dot(i);
    if (no <= 0 || ni <= 0) return Eigen::Vector3d::Zero();
    const Eigen::Vector3d h = (o + i).normalized();
    const double th = std::acos(std::clamp(n.dot(h), -1.0, 1.0));
    Eigen::Vector3d f = b.diffuse_rgb / kPi;
    const double fr = fresnelFactor(b, std::clamp(o.dot(h), 0.0, 1.0));
    for (int c = 0; c < 3; ++c) {
      const double D = tableAt(ndfTable(b, c), th);
      if (D > 0) f[c] += b.specular * b.fresnel_rgb[c] * fr * D * shadowingG(b, n, o, i, c) / (4 * no * ni);
    }
    return f;
  }
  const BasisTerms t = basisTerms(b, n, o, i);
  const double fr = b.fresnel_slope == 0 ? 1.0 : fresnelFactor(b, std::clamp(o.dot((o + i).normalized()), 0.0, 1.0));
  return b.diffuse_rgb * t.diffuse + b.fresnel_rgb * (b.specular * fr * t.specular_shape);
}

Eigen::Vector3d evalMixture(const std::vector<Basis>& bases, const float* weights, const Eigen::Vector3d& n,
                            const Eigen::Vector3d& o, const Eigen::Vector3d& i) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < bases.size(); ++k)
    if (weights[k] != 0) sum += double(weights[k]) * evalBasis(bases[k], n, o, i);
  return sum;
}

// ---- JSON ----

namespace {
Json vec3(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json table(const std::array<double, kNdfBins>& t) { return Json(std::vector<double>(t.begin(), t.end())); }
std::array<double, kNdfBins> readTable(const JsonRef& j) {
  const std::vector<double> v = j.numbers();
  if (v.size() != static_cast<size_t>(kNdfBins)) j.fail("expected " + std::to_string(kNdfBins) + " numbers");
  std::array<double, kNdfBins> t{};
  std::copy(v.begin(), v.end(), t.begin());
  return t;
}
Eigen::Vector3d readVec3(const JsonRef& j) {
  const auto a = j.vec3();
  return {a[0], a[1], a[2]};
}
}  // namespace

Json basesToJson(const std::vector<Basis>& bases) {
  Json arr = Json::array();
  for (size_t k = 0; k < bases.size(); ++k) {
    const Basis& b = bases[k];
    Json jb;
    jb["name"] = b.name.empty() ? "basis " + std::to_string(k) : b.name;
    jb["diffuse_rgb"] = vec3(b.diffuse_rgb);
    jb["specular"] = b.specular;
    jb["fresnel_rgb"] = vec3(b.fresnel_rgb);
    jb["fresnel_slope"] = b.fresnel_slope;
    jb["ambient_rgb"] = vec3(b.ambient_rgb);
    jb["ndf"] = table(b.ndf);
    jb["shadowing"] = b.shadowing_from_ndf ? "aps2000" : "vgroove";
    jb["shadowing_table"] = table(b.shadowing_table);
    if (b.ndf_per_channel) {
      Json n = Json::array(), g = Json::array();
      for (int c = 0; c < 3; ++c) {
        n.push_back(table(b.ndf_rgb[static_cast<size_t>(c)]));
        g.push_back(table(b.shadowing_rgb[static_cast<size_t>(c)]));
      }
      jb["ndf_rgb"] = n;
      jb["shadowing_rgb"] = g;
    }
    arr.push_back(jb);
  }
  Json doc;
  doc["model"] = "microdome-nam2016";
  doc["ndf_bins"] = kNdfBins;
  doc["ndf_bin_deg"] = 1.0;
  doc["ndf_sampling"] = "bin centres, linear interpolation";
  doc["ndf_normalisation"] = "integral D(h) (h.n) dw = 1; specular carries the scale";
  const bool slopes = std::any_of(bases.begin(), bases.end(), [](const Basis& b) { return b.fresnel_slope != 0; });
  doc["fresnel"] = slopes ? "rgb-linear-in-cos-theta-d" : "constant-rgb";
  doc["fresnel_formula"] = "F_c = fresnel_rgb[c] * (1 + fresnel_slope * (1 - cos theta_d)), cos theta_d = o.h";
  doc["bases"] = arr;
  return doc;
}

std::vector<Basis> basesFromJson(const JsonRef& j) {
  if (j.has("ndf_bins") && j["ndf_bins"].integer() != kNdfBins)
    j["ndf_bins"].fail("expected " + std::to_string(kNdfBins) + " NDF bins");
  const JsonRef arr = j["bases"];
  arr.requireArray();
  std::vector<Basis> out;
  for (size_t k = 0; k < arr.size(); ++k) {
    const JsonRef jb = arr[k];
    Basis b;
    b.name = jb.strOr("name", "basis " + std::to_string(k));
    b.diffuse_rgb = readVec3(jb["diffuse_rgb"]);
    b.specular = jb["specular"].num();
    b.fresnel_rgb = readVec3(jb["fresnel_rgb"]);
    if (jb.has("fresnel_slope")) {
      b.fresnel_slope = jb["fresnel_slope"].num();
      if (!(b.fresnel_slope >= kFresnelSlopeMin && b.fresnel_slope <= kFresnelSlopeMax))
        jb["fresnel_slope"].fail("must be a number in [-1, 20]");
    }
    b.ndf = readTable(jb["ndf"]);
    if (jb.has("ambient_rgb")) {
      b.ambient_rgb = readVec3(jb["ambient_rgb"]);
      for (int i = 0; i < 3; ++i)
        if (b.ambient_rgb[i] < 0) jb["ambient_rgb"].fail("must be >= 0");
    }
    for (int i = 0; i < 3; ++i)
      if (b.diffuse_rgb[i] < 0 || b.fresnel_rgb[i] < 0) jb.fail("diffuse_rgb and fresnel_rgb must be >= 0");
    if (b.specular < 0) jb["specular"].fail("must be >= 0");
    for (double v : b.ndf)
      if (v < 0) jb["ndf"].fail("NDF values must be >= 0");
    const std::string sh = jb.strOr("shadowing", "vgroove");
    if (sh == "aps2000") {
      b.shadowing_from_ndf = true;
      b.shadowing_table = jb.has("shadowing_table") ? readTable(jb["shadowing_table"]) : shadowingFromNdf(b.ndf);
      if (allZero(b.shadowing_table)) b.shadowing_table = shadowingFromNdf(b.ndf);
    } else if (sh != "vgroove") {
      jb["shadowing"].fail("expected \"vgroove\" or \"aps2000\"");
    }
    if (jb.has("ndf_rgb")) {
      const JsonRef nr = jb["ndf_rgb"];
      nr.requireArray();
      if (nr.size() != 3) nr.fail("expected 3 tables (R, G, B)");
      b.ndf_per_channel = true;
      for (size_t c = 0; c < 3; ++c) {
        b.ndf_rgb[c] = readTable(nr[c]);
        for (double v : b.ndf_rgb[c])
          if (v < 0) nr[c].fail("NDF values must be >= 0");
      }
      for (size_t c = 0; c < 3; ++c) {
        b.shadowing_rgb[c] = b.shadowing_table;
        if (b.shadowing_from_ndf) {
          const bool given = jb.has("shadowing_rgb") && jb["shadowing_rgb"].size() == 3;
          b.shadowing_rgb[c] = given ? readTable(jb["shadowing_rgb"][c]) : shadowingFromNdf(b.ndf_rgb[c]);
          if (allZero(b.shadowing_rgb[c])) b.shadowing_rgb[c] = shadowingFromNdf(b.ndf_rgb[c]);
        }
      }
    }
    out.push_back(b);
  }
  return out;
}

Svbrdf loadSvbrdf(const Session& s) {
  Svbrdf out;
  const auto path = s.resultsDir() / "svbrdf" / "bases.json";
  const Json doc = readJsonFile(path);
  out.bases = basesFromJson(JsonRef(doc, path.string()));
  const int K = out.K();
  const int W = s.rig().camera.width, H = s.rig().camera.height;
  std::vector<cv::Mat> planes;
  for (int k = 0; k < K; ++k) {
    cv::Mat w = s.readResultExr("svbrdf/weights_" + std::to_string(k));
    if (w.channels() != 1 || w.cols != W || w.rows != H)
      throw InputError((s.resultsDir() / ("svbrdf/weights_" + std::to_string(k) + ".exr")).string(), {},
                       "expected a single-channel " + std::to_string(W) + "x" + std::to_string(H) + " map");
    planes.push_back(w);
  }
  if (K > 0) cv::merge(planes, out.weights);
  out.normals = s.readResultExr("svbrdf/normals");
  if (out.normals.channels() != 3 || out.normals.cols != W || out.normals.rows != H)
    throw InputError((s.resultsDir() / "svbrdf/normals.exr").string(), {}, "expected an RGB normal map of the camera's size");
  return out;
}

void saveSvbrdf(Session& s, const Svbrdf& v) {
  const int K = v.K();
  if (v.weights.channels() != K && K > 0)
    throw InputError("saveSvbrdf", "weights", "has " + std::to_string(v.weights.channels()) + " channels for " +
                                                  std::to_string(K) + " bases");
  std::vector<cv::Mat> planes;
  if (K > 0) cv::split(v.weights, planes);
  for (int k = 0; k < K; ++k)
    s.writeResultExr("svbrdf/weights_" + std::to_string(k), planes[k], {{"microdome.basis", std::to_string(k)}}, false);
  s.writeResultExr("svbrdf/normals", v.normals, {}, false);
  s.writeResultJson("svbrdf/bases", basesToJson(v.bases));  // last: its presence marks a complete set
  // Weight maps of a larger K from an earlier fit are not part of this set: removed.
  std::error_code ec;
  for (int k = K;; ++k) {
    const std::filesystem::path stale = s.resultsDir() / "svbrdf" / ("weights_" + std::to_string(k) + ".exr");
    if (!std::filesystem::exists(stale, ec)) break;
    std::filesystem::remove(stale, ec);
  }
}

}  // namespace md::svbrdf
