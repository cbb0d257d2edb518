#include "core/evaluation/ground_truth.hpp"

#include <algorithm>
#include <cmath>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/normals/normals.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace md::eval {
namespace {

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Json finite(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

const Eigen::Vector3d kZ(0, 0, 1);

}  // namespace

GroundTruth loadGroundTruth(const Session& s) {
  if (!s.hasGroundTruth()) throw InputError(s.groundTruthDir().string(), "", "the session has no ground truth (not simulated)");
  GroundTruth gt;
  const auto dir = s.groundTruthDir();
  const auto idsPath = dir / "material_ids.png";
  if (!std::filesystem::exists(idsPath)) throw InputError(idsPath.string(), "", "missing");
  gt.material_ids = readImageAnyDepth(idsPath);
  if (gt.material_ids.type() != CV_8UC1) throw InputError(idsPath.string(), "", "expected an 8-bit single-channel image");
  const auto matsPath = dir / "materials.json";
  const Json doc = readJsonFile(matsPath);
  const JsonRef j(doc, matsPath.string());
  const JsonRef arr = j["materials"];
  arr.requireArray();
  for (size_t i = 0; i < arr.size(); ++i) gt.materials.push_back(sim::Material::fromJson(arr[i]));
  if (gt.materials.empty()) arr.fail("no materials");
  double mn = 0, mx = 0;
  cv::minMaxLoc(gt.material_ids, &mn, &mx);
  if (mx >= static_cast<double>(gt.materials.size()))
    throw InputError(idsPath.string(), "", "material id " + std::to_string(static_cast<int>(mx)) + " but materials.json lists " +
                                              std::to_string(gt.materials.size()));
  const auto nPath = dir / "normals.exr";
  if (std::filesystem::exists(nPath)) gt.normals = readExr(nPath);
  const auto sPath = dir / "sample.json";
  if (std::filesystem::exists(sPath)) {
    const Json sd = readJsonFile(sPath);
    gt.preset = JsonRef(sd, sPath.string()).strOr("preset", "");
  }
  return gt;
}

bool hasMaterialMap(const Session& s) { return std::filesystem::exists(s.groundTruthDir() / "material_ids.png"); }

bool hasTrueNormals(const Session& s) { return std::filesystem::exists(s.groundTruthDir() / "normals.exr"); }

std::string groundTruthPreset(const Session& s) {
  const auto sPath = s.groundTruthDir() / "sample.json";
  if (!std::filesystem::exists(sPath)) return "";
  const Json sd = readJsonFile(sPath);
  return JsonRef(sd, sPath.string()).strOr("preset", "");
}

double radiometricScale(const Session& s, std::string* source) {
  const Json& cal = s.calibration();
  if (cal.is_object() && cal.contains("radiometric_scale_dn_per_s") && cal["radiometric_scale_dn_per_s"].is_number()) {
    if (source) *source = "calibration.radiometric_scale_dn_per_s";
    return cal["radiometric_scale_dn_per_s"].get<double>();
  }
  const auto hist = s.history();
  for (auto it = hist.rbegin(); it != hist.rend(); ++it) {
    if (it->step != "simulate") continue;
    const Json& p = it->parameters;
    if (p.contains("options") && p["options"].contains("render") && p["options"]["render"].contains("led_dn_per_s") &&
        p["options"]["render"]["led_dn_per_s"].is_number()) {
      if (source) *source = "history simulate options.render.led_dn_per_s";
      return p["options"]["render"]["led_dn_per_s"].get<double>();
    }
  }
  if (source) *source = "none (1)";
  return 1.0;
}

LocalBrdf localBrdf(const svbrdf::Basis& b, double scale) {
  return [b, scale](const Eigen::Vector3d& o, const Eigen::Vector3d& i) -> Eigen::Vector3d {
    return svbrdf::evalBasis(b, kZ, o, i) * scale;
  };
}

LocalBrdf localBrdf(const sim::Material& m) {
  return [m](const Eigen::Vector3d& o, const Eigen::Vector3d& i) -> Eigen::Vector3d { return m.eval(kZ, o, i); };
}

LocalBrdf localMixture(const std::vector<svbrdf::Basis>& bases, const std::vector<double>& w, double scale) {
  return [bases, w, scale](const Eigen::Vector3d& o, const Eigen::Vector3d& i) -> Eigen::Vector3d {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < bases.size(); ++k)
      if (w[k] != 0) f += w[k] * svbrdf::evalBasis(bases[k], kZ, o, i);
    return Eigen::Vector3d(f * scale);
  };
}

BrdfReport compareBrdfs(const svbrdf::Svbrdf& fit, const GroundTruth& gt, double scale, const cv::Mat& mask) {
  if (!(scale > 0) || !std::isfinite(scale)) throw InputError("BRDF comparison", "radiometric scale", "must be positive");
  if (fit.weights.size() != gt.material_ids.size())
    throw InputError("BRDF comparison", "weights", "size differs from ground_truth/material_ids.png");
  const int M = static_cast<int>(gt.materials.size()), K = fit.K();
  BrdfReport rep;
  rep.scale = scale;
  rep.matching = matchBasesToMaterials(fit.weights, gt.material_ids, M, mask);
  const cv::Mat meanW = meanWeightsPerMaterial(fit.weights, gt.material_ids, M, mask);
  const double inv = 1.0 / scale;
  std::vector<double> be, me, se;
  const long long total = rep.matching.pixels;
  for (int m = 0; m < M; ++m) {
    MaterialReport mr;
    mr.id = m;
    mr.name = gt.materials[static_cast<size_t>(m)].name;
    // Pixels of material m (whatever their argmax): count from the id map.
    cv::Mat isM = gt.material_ids == m;
    if (!mask.empty()) isM &= mask != 0;
    const double px = cv::countNonZero(isM);
    mr.pixel_fraction = total > 0 ? px / static_cast<double>(total) : 0;
    if (px == 0) {
      rep.materials.push_back(mr);
      continue;
    }
    const LocalBrdf truth = localBrdf(gt.materials[static_cast<size_t>(m)]);
    std::vector<double> w(static_cast<size_t>(K));
    for (int k = 0; k < K; ++k) w[static_cast<size_t>(k)] = meanW.at<double>(k, m);
    const LocalBrdf mix = localMixture(fit.bases, w, inv);
    mr.mixture_error = relativeRmsError(mix, truth, comparisonDirections());
    mr.slice = sliceError(mix, truth);
    mr.basis = rep.matching.material_to_basis[static_cast<size_t>(m)];
    if (mr.basis >= 0) {
      const double wk = meanW.at<double>(mr.basis, m);
      mr.basis_error = relativeRmsError(localBrdf(fit.bases[static_cast<size_t>(mr.basis)], wk * inv), truth, comparisonDirections());
      be.push_back(mr.basis_error);
    } else {
      mr.basis_error = std::nan("");
    }
    me.push_back(mr.mixture_error);
    se.push_back(mr.slice.relative_rms);
    rep.materials.push_back(mr);
  }
  rep.median_basis_error = median(be);
  rep.median_mixture_error = median(me);
  rep.median_slice_error = median(se);
  return rep;
}

Json BrdfReport::toJson() const {
  Json mats = Json::array();
  for (const auto& m : materials) {
    // the shares of the material's pixels whose largest weight is each basis (matching.overlap)
    Json shares = Json::array();
    const cv::Mat& ov = matching.overlap;
    if (!ov.empty() && m.id >= 0 && m.id < ov.cols) {
      double total = 0;
      for (int k = 0; k < ov.rows; ++k) total += ov.at<double>(k, m.id);
      for (int k = 0; k < ov.rows; ++k) shares.push_back(total > 0 ? ov.at<double>(k, m.id) / total : 0.0);
    }
    mats.push_back({{"id", m.id},
                    {"name", m.name},
                    {"basis", m.basis},
                    {"pixel_fraction", m.pixel_fraction},
                    {"basis_error", finite(m.basis_error)},
                    {"mixture_error", finite(m.mixture_error)},
                    {"slice_error", finite(m.slice.relative_rms)},
                    {"slice_log_rms", finite(m.slice.log_rms)},
                    {"slice_error_central", finite(m.slice.central_relative_rms)},
                    {"slice_error_mirror_side", finite(m.slice.mirror_side_relative_rms)},
                    {"argmax_basis_share", shares}});
  }
  return {{"radiometric_scale", scale},
          {"radiometric_scale_source", scale_source},
          {"basis_to_material", matching.basis_to_material},
          {"weight_map_agreement", matching.agreement},
          {"weight_map_agreement_majority", matching.agreement_majority},
          {"median_basis_error", finite(median_basis_error)},
          {"median_mixture_error", finite(median_mixture_error)},
          {"median_slice_error", finite(median_slice_error)},
          {"materials", mats}};
}

RoughnessReport compareRoughness(const cv::Mat& normals, const cv::Mat& truth, const cv::Mat& mask) {
  if (normals.size() != truth.size()) throw InputError("roughness", "normals", "size differs from ground_truth/normals.exr");
  RoughnessReport r;
  r.ours_deg = normalDeviationDeg(normals, mask);
  r.truth_deg = normalDeviationDeg(truth, mask);
  return r;
}

Json normalErrorByMaterial(const cv::Mat& normals, const GroundTruth& gt, const cv::Mat& mask) {
  if (gt.normals.empty()) throw InputError("normal error by material", "ground_truth/normals.exr", "missing");
  if (normals.size() != gt.normals.size() || normals.type() != CV_32FC3)
    throw InputError("normal error by material", "normals", "expected CV_32FC3 of the ground truth's size");
  if (gt.material_ids.size() != normals.size())
    throw InputError("normal error by material", "ground_truth/material_ids.png", "size differs from the normal map");
  cv::Mat inside = mask.empty() ? cv::Mat(normals.size(), CV_8U, cv::Scalar(255)) : (mask != 0);
  const double total = static_cast<double>(cv::countNonZero(inside));
  Json out = Json::array();
  for (size_t id = 0; id < gt.materials.size(); ++id) {
    const cv::Mat m = (gt.material_ids == static_cast<int>(id)) & inside;
    const int count = cv::countNonZero(m);
    if (count == 0) continue;
    const normals::AngularStats a = normals::angularError(normals, gt.normals, m);
    out.push_back({{"id", static_cast<int>(id)},
                   {"name", gt.materials[id].name},
                   {"pixel_fraction", total > 0 ? count / total : 0.0},
                   {"mean_deg", a.mean_deg},
                   {"median_deg", a.median_deg},
                   {"p95_deg", a.p95_deg},
                   {"pixels", a.pixels}});
  }
  return out;
}

Json normalErrorBySlope(const cv::Mat& normals, const cv::Mat& truth, const cv::Mat& mask) {
  if (normals.size() != truth.size() || normals.type() != CV_32FC3 || truth.type() != CV_32FC3)
    throw InputError("normal error by slope", "normals", "expected two CV_32FC3 maps of the same size");
  if (!mask.empty() && mask.size() != normals.size())
    throw InputError("normal error by slope", "mask", "size differs from the normal map");
  static constexpr double kEdges[] = {0, 5, 10, 20, 30, 40, 50, 90};  // the last bin includes 90
  constexpr int kBins = 7;
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  auto slopeOf = [&](const cv::Vec3f& v) {
    const double len = std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]);
    return std::acos(std::clamp(double(v[2]) / len, -1.0, 1.0)) * kDeg;
  };
  const cv::Mat inside = mask.empty() ? cv::Mat() : cv::Mat(mask != 0);
  std::vector<cv::Mat> in(kBins);
  for (auto& m : in) m = cv::Mat(normals.size(), CV_8U, cv::Scalar(0));
  double bias[kBins] = {}, biasN[kBins] = {};
  long long total = 0;
  for (int r = 0; r < truth.rows; ++r)
    for (int c = 0; c < truth.cols; ++c) {
      if (!inside.empty() && inside.at<uint8_t>(r, c) == 0) continue;
      const cv::Vec3f t = truth.at<cv::Vec3f>(r, c);
      if (!(std::isfinite(t[0]) && std::isfinite(t[1]) && std::isfinite(t[2])) || cv::norm(t) < 1e-6) continue;
      const double st = slopeOf(t);
      int b = 0;
      while (b < kBins - 1 && st >= kEdges[b + 1]) ++b;
      in[size_t(b)].at<uint8_t>(r, c) = 255;
      ++total;
      const cv::Vec3f n = normals.at<cv::Vec3f>(r, c);
      if (std::isfinite(n[0]) && std::isfinite(n[1]) && std::isfinite(n[2]) && cv::norm(n) > 1e-6) {
        bias[b] += slopeOf(n) - st;
        biasN[b] += 1;
      }
    }
  Json out = Json::array();
  for (int b = 0; b < kBins; ++b) {
    const int count = cv::countNonZero(in[size_t(b)]);
    if (count == 0) continue;
    const normals::AngularStats a = normals::angularError(normals, truth, in[size_t(b)]);
    out.push_back({{"from_deg", kEdges[b]},
                   {"to_deg", kEdges[b + 1]},
                   {"pixel_fraction", total > 0 ? double(count) / double(total) : 0.0},
                   {"mean_deg", a.mean_deg},
                   {"median_deg", a.median_deg},
                   {"p95_deg", a.p95_deg},
                   {"pixels", a.pixels},
                   {"slope_bias_deg", biasN[b] > 0 ? Json(bias[b] / biasN[b]) : Json(nullptr)}});
  }
  return out;
}

Json RoughnessReport::toJson() const {
  return {{"normal_deviation_deg", ours_deg}, {"truth_normal_deviation_deg", truth_deg},
          {"ratio", truth_deg > 0 ? Json(ours_deg / truth_deg) : Json(nullptr)}};
}

}  // namespace md::eval
