#include "core/calibration/colour_correction.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/calibration/calibration_file.hpp"
#include "core/color/colour.hpp"
#include "core/registration/registration.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"

namespace md::calibration {
namespace {

int termCount(ColourModel m) { return m == ColourModel::Matrix3x3 ? 3 : 6; }

Eigen::VectorXd terms(ColourModel m, const Eigen::Vector3d& v) {
  if (m == ColourModel::Matrix3x3) return v;
  const Eigen::Vector3d p = v.cwiseMax(0.0);
  Eigen::VectorXd t(6);
  t << v[0], v[1], v[2], std::sqrt(p[0] * p[1]), std::sqrt(p[1] * p[2]), std::sqrt(p[0] * p[2]);
  return t;
}

template <int N>
struct DeltaECost {
  Eigen::Matrix<double, N, 1> f;
  Eigen::Vector3d lab;
  bool operator()(const double* p, double* r) const {
    const Eigen::Map<const Eigen::Matrix<double, 3, N, Eigen::RowMajor>> M(p);
    r[0] = color::deltaE2000(color::linearSrgbToLabD50(M * f), lab);
    return std::isfinite(r[0]);
  }
};

struct Data {
  std::vector<Eigen::Vector3d> cam;      // sampled
  std::vector<Eigen::Vector3d> lab;      // reference D50
  std::vector<Eigen::Vector3d> ref_rgb;  // reference linear sRGB
};

Eigen::Vector3d whiteBalance(const Data& d, const std::vector<int>& neutrals, const std::string& where) {
  Eigen::Vector3d num(0, 0, 0), den(0, 0, 0);
  for (int k : neutrals) {
    num += d.cam[size_t(k)].cwiseProduct(d.ref_rgb[size_t(k)]);
    den += d.cam[size_t(k)].cwiseProduct(d.cam[size_t(k)]);
  }
  Eigen::Vector3d g;
  for (int c = 0; c < 3; ++c) {
    if (!(den[c] > 0) || !(num[c] > 0))
      throw InputError(where, "", "the chart's neutral patches are black or negative in the camera's " +
                                      std::string(1, "RGB"[c]) + " channel: no white balance");
    g[c] = num[c] / den[c];
  }
  return g;
}

// Fits one model on the patches `fit` (0-based), white balance from `neutrals`.
Eigen::MatrixXd fitModel(ColourModel m, const Data& d, const std::vector<int>& fit, const Eigen::Vector3d& wb,
                         bool perceptual, bool* converged) {
  const int k = termCount(m);
  Eigen::MatrixXd C(long(fit.size()), k), R(long(fit.size()), 3);
  for (size_t r = 0; r < fit.size(); ++r) {
    C.row(long(r)) = terms(m, wb.cwiseProduct(d.cam[size_t(fit[r])])).transpose();
    R.row(long(r)) = d.ref_rgb[size_t(fit[r])].transpose();
  }
  Eigen::MatrixXd X = C.colPivHouseholderQr().solve(R).transpose();  // 3 x k
  if (!perceptual) return X;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> P = X;
  ceres::Problem problem;
  for (size_t r = 0; r < fit.size(); ++r) {
    const Eigen::VectorXd f = C.row(long(r)).transpose();
    const Eigen::Vector3d lab = d.lab[size_t(fit[r])];
    if (m == ColourModel::Matrix3x3) {
      auto* cost = new DeltaECost<3>{f, lab};
      problem.AddResidualBlock(new ceres::NumericDiffCostFunction<DeltaECost<3>, ceres::CENTRAL, 1, 9>(cost), nullptr,
                               P.data());
    } else {
      auto* cost = new DeltaECost<6>{f, lab};
      problem.AddResidualBlock(new ceres::NumericDiffCostFunction<DeltaECost<6>, ceres::CENTRAL, 1, 18>(cost), nullptr,
                               P.data());
    }
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 50;
  so.function_tolerance = 1e-8;
  so.parameter_tolerance = 1e-8;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  ceres::Solver::Summary sum;
  ceres::Solve(so, &problem, &sum);
  if (converged) *converged = sum.IsSolutionUsable() && sum.final_cost <= sum.initial_cost;
  if (!sum.IsSolutionUsable() || !(sum.final_cost <= sum.initial_cost)) return X;
  return Eigen::MatrixXd(P);
}

double patchDeltaE(ColourModel m, const Eigen::MatrixXd& X, const Eigen::Vector3d& wb, const Data& d, int k) {
  const Eigen::Vector3d out = applyColourModel(m, X, wb.cwiseProduct(d.cam[size_t(k)]));
  return color::deltaE2000(color::linearSrgbToLabD50(out), d.lab[size_t(k)]);
}

ColourModelFit fitWithHoldOut(ColourModel m, const Data& d, const std::vector<int>& fit, const std::vector<int>& neutrals,
                              const Eigen::Vector3d& wb, const ColourFitOptions& opt, const std::string& where) {
  ColourModelFit r;
  r.model = m;
  r.coefficients = fitModel(m, d, fit, wb, opt.perceptual, &r.converged);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.delta_e.assign(24, nan);
  r.loo_delta_e.assign(24, nan);
  double sum = 0;
  for (int k = 0; k < 24; ++k) r.delta_e[size_t(k)] = patchDeltaE(m, r.coefficients, wb, d, k);
  for (int k : fit) sum += r.delta_e[size_t(k)], r.max_delta_e = std::max(r.max_delta_e, r.delta_e[size_t(k)]);
  r.mean_delta_e = sum / double(fit.size());
  if (!opt.leave_one_out) {
    r.loo_mean_delta_e = r.loo_max_delta_e = nan;
    return r;
  }
  double loo = 0;
  for (int held : fit) {
    std::vector<int> f2, n2;
    for (int k : fit)
      if (k != held) f2.push_back(k);
    for (int k : neutrals)
      if (k != held) n2.push_back(k);
    const Eigen::Vector3d wb2 = whiteBalance(d, n2, where);
    const Eigen::MatrixXd X2 = fitModel(m, d, f2, wb2, opt.perceptual, nullptr);
    const double e = patchDeltaE(m, X2, wb2, d, held);
    r.loo_delta_e[size_t(held)] = e;
    loo += e;
    r.loo_max_delta_e = std::max(r.loo_max_delta_e, e);
  }
  r.loo_mean_delta_e = loo / double(fit.size());
  return r;
}

nlohmann::json vec(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }
nlohmann::json mat(const Eigen::MatrixXd& m) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    j.push_back(row);
  }
  return j;
}
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

const char* colourModelName(ColourModel m) { return m == ColourModel::Matrix3x3 ? "matrix-3x3" : "root-polynomial-2"; }

Eigen::Vector3d applyColourModel(ColourModel model, const Eigen::MatrixXd& coefficients, const Eigen::Vector3d& balanced) {
  return coefficients * terms(model, balanced);
}

Eigen::Vector3d ColourCalibration::apply(const Eigen::Vector3d& camera_rgb) const {
  return applyColourModel(chosen, chosenFit().coefficients, white_balance.cwiseProduct(camera_rgb));
}

std::vector<Eigen::Vector3d> colorChecker24Lab() {
  std::vector<Eigen::Vector3d> v;
  for (const auto& p : color::colorChecker24()) v.push_back(p.lab);
  return v;
}

ColourCalibration fitColourCorrection(const std::vector<Eigen::Vector3d>& camera_rgb,
                                      const std::vector<Eigen::Vector3d>& reference_lab, const std::string& where,
                                      const ColourFitOptions& opt) {
  if (camera_rgb.size() != 24 || reference_lab.size() != 24)
    throw InputError(where, "", "a ColorChecker fit needs 24 patches and 24 references");
  Data d;
  d.cam = camera_rgb;
  d.lab = reference_lab;
  for (const auto& lab : reference_lab) d.ref_rgb.push_back(color::labD50ToLinearSrgb(lab));
  auto excluded = [&](int k) {
    return std::find(opt.excluded_patches.begin(), opt.excluded_patches.end(), k + 1) != opt.excluded_patches.end();
  };
  std::vector<int> fit, neutrals;
  for (int k = 0; k < 24; ++k) {
    if (!camera_rgb[size_t(k)].allFinite()) throw InputError(where, "", "patch " + std::to_string(k + 1) + " has no finite colour");
    if (!excluded(k)) fit.push_back(k);
  }
  for (int n : opt.neutral_patches) {
    if (n < 1 || n > 24) throw InputError(where, "neutral_patches", "patch numbers are 1..24");
    if (!excluded(n - 1)) neutrals.push_back(n - 1);
  }
  if (neutrals.size() < 2) throw InputError(where, "neutral_patches", "at least two neutral patches are needed");
  if (fit.size() < 12) throw InputError(where, "excluded_patches", "at least 12 patches must be fitted");

  ColourCalibration c;
  c.white_balance = whiteBalance(d, neutrals, where);
  c.matrix3 = fitWithHoldOut(ColourModel::Matrix3x3, d, fit, neutrals, c.white_balance, opt, where);
  c.root_poly = fitWithHoldOut(ColourModel::RootPolynomial2, d, fit, neutrals, c.white_balance, opt, where);
  const bool loo = opt.leave_one_out;
  c.chosen = (loo ? c.root_poly.loo_mean_delta_e < c.matrix3.loo_mean_delta_e : false) ? ColourModel::RootPolynomial2
                                                                                        : ColourModel::Matrix3x3;
  c.matrix = Eigen::Matrix3d(c.matrix3.coefficients) * c.white_balance.asDiagonal();
  if (!c.matrix3.converged || !c.root_poly.converged)
    c.warnings.push_back("the perceptual (ΔE00) refinement did not improve on least squares for one model; its least-squares fit is kept");
  const auto& chart = color::colorChecker24();
  double sum = 0, sum_in = 0;
  int n_in = 0;
  for (int k = 0; k < 24; ++k) {
    PatchColour p;
    p.index = k + 1;
    p.name = chart[size_t(k)].name;
    p.camera_rgb = camera_rgb[size_t(k)];
    p.reference_lab = reference_lab[size_t(k)];
    p.reference_rgb = d.ref_rgb[size_t(k)];
    p.corrected_rgb = c.apply(p.camera_rgb);
    p.corrected_lab = color::linearSrgbToLabD50(p.corrected_rgb);
    p.delta_e = color::deltaE2000(p.corrected_lab, p.reference_lab);
    p.out_of_gamut = (p.reference_rgb.array() < -1e-3).any() || (p.reference_rgb.array() > 1.0 + 1e-3).any();
    p.excluded = excluded(k);
    if (!p.excluded) {
      sum += p.delta_e;
      c.max_delta_e = std::max(c.max_delta_e, p.delta_e);
      if (!p.out_of_gamut) sum_in += p.delta_e, ++n_in;
    }
    c.patches.push_back(p);
  }
  c.mean_delta_e = sum / double(fit.size());
  c.mean_delta_e_in_gamut = n_in ? sum_in / n_in : 0;
  return c;
}

nlohmann::json toJson(const ColourCalibration& c) {
  using nlohmann::json;
  json per_patch = json::array(), patches = json::array(), oog = json::array();
  for (const auto& p : c.patches) {
    per_patch.push_back(p.delta_e);
    json e = {{"index", p.index},
              {"name", p.name},
              {"camera_rgb", vec(p.camera_rgb)},
              {"reference_lab", vec(p.reference_lab)},
              {"corrected_rgb", vec(p.corrected_rgb)},
              {"corrected_lab", vec(p.corrected_lab)},
              {"delta_e00", p.delta_e},
              {"loo_delta_e00", num(c.chosenFit().loo_delta_e[size_t(p.index - 1)])},
              {"out_of_gamut", p.out_of_gamut}};
    if (p.excluded) e["excluded"] = true;
    if (p.out_of_gamut) oog.push_back(p.index);
    patches.push_back(e);
  }
  auto model = [](const ColourModelFit& f) {
    return json{{"mean", f.mean_delta_e},
                {"max", f.max_delta_e},
                {"loo_mean", num(f.loo_mean_delta_e)},
                {"loo_max", num(f.loo_max_delta_e)},
                {"coefficients", mat(f.coefficients)}};
  };
  json j = {{"matrix", mat(c.matrix)},
            {"model", colourModelName(c.chosen)},
            {"space", "linear sRGB (D65)"},
            {"white_balance", vec(c.white_balance)},
            {"matrix_balanced", mat(c.matrix3.coefficients)},
            {"root_polynomial", {{"terms", {"R", "G", "B", "sqrt(RG)", "sqrt(GB)", "sqrt(RB)"}},
                                 {"coefficients", mat(c.root_poly.coefficients)}}},
            {"delta_e00", {{"mean", c.mean_delta_e}, {"max", c.max_delta_e}, {"mean_in_gamut", c.mean_delta_e_in_gamut},
                           {"per_patch", per_patch}}},
            {"models", {{colourModelName(ColourModel::Matrix3x3), model(c.matrix3)},
                        {colourModelName(ColourModel::RootPolynomial2), model(c.root_poly)}}},
            {"out_of_gamut_patches", oog},
            {"patches", patches}};
  if (!c.warnings.empty()) j["warnings"] = c.warnings;
  return j;
}

MatrixComparison compareWithInverse(const Eigen::Matrix3d& matrix, const Eigen::Matrix3d& mixing) {
  MatrixComparison r;
  const Eigen::Matrix3d P = matrix * mixing;
  r.scale = P.trace() / 3.0;  // least-squares s of P ~ s I
  r.frobenius = (P / r.scale - Eigen::Matrix3d::Identity()).norm();
  r.max_element_error = (matrix / r.scale - mixing.inverse()).cwiseAbs().maxCoeff();
  return r;
}

ColourCalibrateOptions ColourCalibrateOptions::fromJson(const nlohmann::json& o) {
  ColourCalibrateOptions r;
  const std::string where = "calibrate color options";
  if (!o.is_object()) throw InputError(where, "", "options must be an object");
  if (o.contains("sample_fraction")) {
    if (!o["sample_fraction"].is_number()) throw InputError(where, "sample_fraction", "must be a number");
    r.chart.sample_fraction = o["sample_fraction"].get<double>();
    if (!(r.chart.sample_fraction > 0.05 && r.chart.sample_fraction <= 1))
      throw InputError(where, "sample_fraction", "must be a fraction of the patch side in (0.05, 1]");
  }
  if (o.contains("exclude")) {
    if (!o["exclude"].is_array()) throw InputError(where, "exclude", "must be an array of patch numbers 1..24");
    for (const auto& v : o["exclude"]) {
      if (!v.is_number_integer() || v.get<int>() < 1 || v.get<int>() > 24)
        throw InputError(where, "exclude", "patch numbers are 1..24, got " + v.dump());
      r.fit.excluded_patches.push_back(v.get<int>());
    }
  }
  if (o.contains("no_refine")) {
    if (!o["no_refine"].is_boolean()) throw InputError(where, "no_refine", "must be true or false");
    r.fit.perceptual = !o["no_refine"].get<bool>();
  }
  return r;
}

nlohmann::json colourSection(const cv::Mat& image, const std::string& where, const std::string& source,
                             const std::vector<std::string>& images, const ColourCalibrateOptions& opt, ColourRun* out) {
  using nlohmann::json;
  ColourRun run;
  run.chart = detectColorChecker(image, where, opt.chart);
  std::vector<Eigen::Vector3d> cam;
  for (const auto& p : run.chart.patches) cam.push_back(p.rgb);
  run.fit = fitColourCorrection(cam, colorChecker24Lab(), where, opt.fit);
  const ChartDetection& det = run.chart;
  json section = toJson(run.fit);
  section["source"] = source;
  section["images"] = images;
  section["reference"] = "X-Rite ColorChecker Classic, after November 2014 (L*a*b* D50)";
  auto pt = [](const Eigen::Vector2d& p) { return json{p.x(), p.y()}; };
  auto rect = [](const cv::Rect& r) { return json{r.x, r.y, r.width, r.height}; };
  for (size_t k = 0; k < 24; ++k) {
    const auto& p = det.patches[k];
    auto& e = section["patches"][k];
    e["rect_px"] = rect(p.rect_px);
    e["sample_rect_px"] = rect(p.sample_rect_px);
    e["centre_px"] = pt(p.centre_px);
    e["corners_px"] = {pt(p.corners_px[0]), pt(p.corners_px[1]), pt(p.corners_px[2]), pt(p.corners_px[3])};
    e["found"] = p.found;
    e["camera_spread"] = vec(p.spread);
    e["pixels"] = p.pixels;
  }
  section["chart"] = {{"found_patches", det.found},
                      {"rotation_deg", det.rotation_deg},
                      {"mirrored", det.mirrored},
                      {"pitch_px", det.pitch_px},
                      {"patch_side_px", det.patch_side_px},
                      {"grid_rms_px", det.grid_rms_px},
                      {"orientation_margin", det.orientation_margin},
                      {"sample_fraction", opt.chart.sample_fraction}};
  std::vector<std::string> warnings = det.warnings;
  warnings.insert(warnings.end(), run.fit.warnings.begin(), run.fit.warnings.end());
  std::string oog;
  for (const auto& p : run.fit.patches)
    if (p.out_of_gamut) oog += (oog.empty() ? "" : ", ") + std::to_string(p.index) + " " + p.name;
  if (!oog.empty())
    warnings.push_back("patches outside the sRGB gamut (linear sRGB outside [0, 1]; a simulated chart clips them): " + oog);
  section["warnings"] = warnings;
  if (out) *out = std::move(run);
  return section;
}

cv::Mat sessionChartImage(const Session& s, std::vector<std::string>* used_out) {
  const auto src = reg::openImageSource(s);
  cv::Mat sum;
  std::vector<std::string> used;
  for (const LightCondition* c : s.plan().ofKind(ConditionKind::AllOn)) {
    if (!s.hasHdr(c->id)) continue;
    const cv::Mat img = src->read(c->id);
    if (sum.empty())
      sum = img.clone();
    else
      sum += img;
    used.push_back(c->id);
  }
  if (used.empty())
    throw InputError((s.dir() / "session.json").string(), "/plan",
                     "the session has no all-on HDR image (hdr/ALLON_*.exr) to find the chart in");
  if (used_out) *used_out = used;
  return sum / double(used.size());
}

nlohmann::json colourTruth(const Session& s, const ColourRun& run) {
  using nlohmann::json;
  namespace fs = std::filesystem;
  json t = json::object();
  if (!s.hasGroundTruth()) return t;
  const fs::path rt = s.groundTruthDir() / "rig_truth.json";
  Eigen::Matrix3d mixing = Eigen::Matrix3d::Identity();  // an unperturbed simulated rig has no mixing
  if (fs::exists(rt)) {
    const Json j = readJsonFile(rt);
    const JsonRef m = JsonRef(j, rt.string())["colour_matrix"];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) mixing(r, c) = m[size_t(r)][size_t(c)].num();
    t["rig_truth"] = rt.string();
  }
  const MatrixComparison mc = compareWithInverse(run.fit.matrix, mixing);
  t["colour_matrix"] = mat(mixing);
  t["colour_matrix_inverse"] = mat(mixing.inverse());
  t["matrix_over_scale"] = mat(run.fit.matrix / mc.scale);
  t["matrix_times_mixing_frobenius_from_identity"] = mc.frobenius;
  t["matrix_max_element_error_vs_inverse"] = mc.max_element_error;
  t["exposure_scale"] = mc.scale;
  const fs::path sp = s.groundTruthDir() / "sample.json";
  if (fs::exists(sp)) {
    const Json j = readJsonFile(sp);
    if (j.contains("target") && j["target"].value("kind", "") == "colorchecker") {
      double sum = 0, worst = 0;
      int n = 0;
      for (const auto& p : j["target"]["patches"]) {
        const int idx = p.at("index").get<int>();
        const auto& r = p.at("rect_px");
        if (idx < 1 || idx > 24) continue;
        // The truth's rectangle covers pixels x .. x + w - 1: its centre in pixel coordinates.
        const Eigen::Vector2d c(r[0].get<double>() + 0.5 * (r[2].get<double>() - 1), r[1].get<double>() + 0.5 * (r[3].get<double>() - 1));
        const double e = (run.chart.patches[size_t(idx - 1)].centre_px - c).norm();
        sum += e, worst = std::max(worst, e), ++n;
      }
      if (n) t["patch_centre_error_px"] = {{"mean", sum / n}, {"max", worst}};
    }
  }
  return t;
}

nlohmann::json calibrateColourSession(const Session& s, const std::filesystem::path& calibration_dir,
                                      const ColourCalibrateOptions& opt, ColourRun* out) {
  std::vector<std::string> used;
  const cv::Mat img = sessionChartImage(s, &used);
  std::vector<std::string> files;
  for (const auto& id : used) files.push_back(s.hdrPath(id).string());
  ColourRun run;
  const nlohmann::json section = colourSection(img, files.front(), s.dir().string(), files, opt, &run);
  nlohmann::json report = section;
  report["part"] = "color";
  report["input"] = s.dir().string();
  const nlohmann::json truth = colourTruth(s, run);
  if (!truth.empty()) report["truth"] = truth;
  if (!calibration_dir.empty()) {
    calibration::CalibrationFile cal = calibration::CalibrationFile::openOrCreate(calibration_dir, s.rig());
    cal.setSection("color", section);
    report["calibration"] = {{"dir", calibration_dir.string()}, {"file", cal.jsonPath().string()}, {"revision", cal.revision()}};
  }
  if (out) *out = std::move(run);
  return report;
}

}  // namespace md::calibration
