// md-fit-diag: diagnostics of the fit on the simulator's sessions, run by hand (not a test:
// it prints figures and asserts nothing). Environment: MD_DIAG_PRESET (coin), MD_DIAG_SIZE (48),
// MD_DIAG_STRAY/SHADOWS/NOISE (1), MD_DIAG_K (0 = auto), MD_DIAG_GTN (1: start from GT normals),
// MD_DIAG_ITERS (3), MD_DIAG_DIR (keep the session there).
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <tuple>
#include <algorithm>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/normals/normals_session.hpp"
#include "core/relight/render.hpp"
#include "core/session/session.hpp"
#include "core/sim/simulate.hpp"
#include "core/sim/render.hpp"
#include "core/sim/sample.hpp"
#include "core/svbrdf/fit.hpp"

using namespace md;
using namespace md::svbrdf;
namespace fs = std::filesystem;

namespace {
std::string env(const char* k, const std::string& d) {
  const char* v = std::getenv(k);
  return v ? std::string(v) : d;
}
int envi(const char* k, int d) { return std::stoi(env(k, std::to_string(d))); }
}  // namespace

int main() {
  const std::string preset = env("MD_DIAG_PRESET", "coin");
  const int size = envi("MD_DIAG_SIZE", 48);
  sim::SimOptions so;
  so.render.stray_light = envi("MD_DIAG_STRAY", 1) != 0;
  so.render.shadows = envi("MD_DIAG_SHADOWS", 1) != 0;
  so.sensor.noise = envi("MD_DIAG_NOISE", 1) != 0;
  so.drift.max_px = envi("MD_DIAG_DRIFT", 0);
  const std::string tag = preset + "_" + std::to_string(size) + "_" + std::to_string(so.render.stray_light) +
                          std::to_string(so.render.shadows) + std::to_string(so.sensor.noise) +
                          std::to_string(int(so.drift.max_px));
  const fs::path dir = env("MD_DIAG_DIR", "") != "" ? fs::path(env("MD_DIAG_DIR", "")) / tag
                                                    : fs::temp_directory_path() / ("md_diag_" + tag);
  if (!fs::exists(dir / "session.json") || !fs::exists(dir / "results" / "normals_sh.exr")) {
    fs::remove_all(dir);
    sim::simulateSession(dir, preset, size, 2, so);
    Session s0 = Session::open(dir);
    normals::computeSessionNormals(s0);
  }
  Session s = Session::open(dir);
  const cv::Mat gt = readExr(s.groundTruthDir() / "normals.exr");
  const cv::Mat sh = s.hasResult("normals_sh.exr") ? s.readResultExr("normals_sh") : s.readResultExr("normals_ps");
  const NormalError e0 = normalError(sh, gt);
  std::cout << tag << ": SH normals " << e0.mean_deg << " deg mean, " << e0.median_deg << " median\n";
  if (envi("MD_DIAG_RENDERCHECK", 0)) {
    // The session's images against the simulator's own noiseless render: components per material.
    const sim::Sample smp = sim::makeSample(preset, size, 2);
    sim::RenderOptions ro = so.render;
    const sim::Renderer full(smp, s.rig(), ro);
    ro.stray_light = false;
    const sim::Renderer direct(smp, s.rig(), ro);
    const cv::Mat ids = readImageAnyDepth(s.groundTruthDir() / "material_ids.png");
    auto src0 = openSessionSource(s);
    double so_[8] = {0}, sd_[8] = {0}, ss_[8] = {0}, dd_[8] = {0};
    for (int l = 0; l < src0->lightCount(); l += 5) {
      const cv::Mat obs = src0->read(l, cv::Rect(0, 0, size, size));
      const LightCondition* c = s.plan().find(src0->condition(l));
      const cv::Mat a = full.render(*c), b = direct.render(*c);
      for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
          const int m = ids.at<uint8_t>(y, x);
          const cv::Vec3f o = obs.at<cv::Vec3f>(y, x), fa = a.at<cv::Vec3f>(y, x), fb = b.at<cv::Vec3f>(y, x);
          so_[m] += o[0] + o[1] + o[2];
          sd_[m] += fb[0] + fb[1] + fb[2];
          ss_[m] += fa[0] + fa[1] + fa[2] - fb[0] - fb[1] - fb[2];
          for (int q = 0; q < 3; ++q) dd_[m] += (o[q] - fa[q]) * (o[q] - fa[q]);
        }
    }
    for (int m = 0; m < 8; ++m)
      if (so_[m] > 0)
        std::cout << "  material " << m << ": observed/rendered " << so_[m] / (sd_[m] + ss_[m]) << ", stray share "
                  << ss_[m] / (sd_[m] + ss_[m]) << ", rms(obs - render)/mean " << std::sqrt(dd_[m]) / so_[m] << "\n";
  }
  FitOptions opt;
  opt.K = envi("MD_DIAG_K", 0);
  opt.k_max = envi("MD_DIAG_KMAX", 5);
  opt.max_iterations = envi("MD_DIAG_ITERS", 3);
  opt.tile_px = 64;
  opt.basis_sample_pixels = envi("MD_DIAG_SAMPLE", 3000);
  opt.cv_sample_pixels = 800;
  opt.write_results = false;
  opt.stray_light = envi("MD_DIAG_STRAYMODEL", 0) != 0;
  opt.censor_saturated = envi("MD_DIAG_CENSOR", 1) != 0;
  opt.k_auto_mae = envi("MD_DIAG_KMAE", 1) != 0;
  opt.normal_prior_deg = std::stod(env("MD_DIAG_PRIOR", std::to_string(FitOptions{}.normal_prior_deg)));
  opt.refine_normals = envi("MD_DIAG_REFINE", 1) != 0;
  opt.saturation_dn_per_s = std::stod(env("MD_DIAG_SAT", "0"));
  opt.shadow_ratio = std::stod(env("MD_DIAG_SHADOW_RATIO", "0.2"));
  auto src = openSessionSource(s);
  {
    double mx = 0;
    long long nHigh = 0, n = 0;
    for (int l = 0; l < src->lightCount(); ++l) {
      const cv::Mat m = src->read(l, cv::Rect(0, 0, size, size));
      double a;
      cv::minMaxLoc(m.reshape(1), nullptr, &a);
      mx = std::max(mx, a);
      nHigh += cv::countNonZero(m.reshape(1) > 1.5e7);
      n += m.total() * 3;
    }
    std::cout << "  max observation " << mx << ", above 1.5e7: " << nHigh << " of " << n << "\n";
  }
  FitInput in;
  in.source = src.get();
  in.rig = &s.rig();
  in.initial_normals = envi("MD_DIAG_GTN", 0) ? gt : sh;
  if (opt.saturation_dn_per_s <= 0 && envi("MD_DIAG_AUTOSAT", 1)) in.saturation_per_light = sessionSaturationLevels(s, *src);
  const FitResult r = fitSvbrdf(in, opt);
  const NormalError e1 = normalError(r.svbrdf.normals, gt);
  std::cout << tag << ": fit normals " << e1.mean_deg << " deg mean, " << e1.median_deg << " median, p95 "
            << e1.p95_deg << "; K " << r.report.K << "\n";
  for (auto& [k, e] : r.report.k_cv) std::cout << "  K " << k << " cv " << e << "\n";
  for (const auto& it : r.report.iterations)
    std::cout << "  it " << it.iteration << " train " << it.train_rmse << " cv " << it.cv_rmse << " held "
              << it.heldout_rmse << " kept " << it.kept << " dn " << it.mean_normal_change_deg << "\n";
  std::cout << "  excluded shadow " << r.report.excluded_shadow << " sat " << r.report.excluded_saturated << "\n";
  for (const auto& b : r.svbrdf.bases)
    std::cout << "  basis diff " << b.diffuse_rgb.transpose() << " amb " << b.ambient_rgb.transpose() << " spec " << b.specular << " F "
              << b.fresnel_rgb.transpose() << " D0 " << b.ndf[0] << " D5 " << b.ndf[5] << " D20 " << b.ndf[20] << "\n";
  // Per light: RMSE of the fitted model (relight::render, the reference evalBasis), worst lights.
  {
    const Rig& rig = s.rig();
    const Eigen::Vector3d o = rig.camera.view.normalized();
    auto renderFit = [&](int led) { return relight::render(r.svbrdf, rig, relight::RenderLight::fromRig(rig, size_t(led))); };
    std::vector<std::tuple<double, int, double, double, double>> per;
    for (int l = 0; l < src->lightCount(); ++l) {
      const cv::Mat m = src->read(l, cv::Rect(0, 0, size, size));
      const int led = src->led(l);
      const cv::Mat pm = renderFit(led);
      double sse = 0, sig = 0, worst = 0;
      for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
          const cv::Vec3f pred = pm.at<cv::Vec3f>(y, x);
          const cv::Vec3f ov = m.at<cv::Vec3f>(y, x);
          for (int c = 0; c < 3; ++c) {
            const double d = ov[c] - pred[c];
            sse += d * d;
            sig += ov[c];
            worst = std::max(worst, std::abs(d));
          }
        }
      const Eigen::Vector3d d = rig.lightDirection(led, Eigen::Vector3d::Zero());
      per.emplace_back(std::sqrt(sse / (3.0 * size * size)), l, std::acos(d.z()) * 57.3, sig / (3.0 * size * size), worst);
    }
    std::sort(per.rbegin(), per.rend());
    {
      // The worst pixels of the worst light.
      const int l = std::get<1>(per[0]);
      const int led = src->led(l);
      const cv::Mat m = src->read(l, cv::Rect(0, 0, size, size));
      const cv::Mat idsm = readImageAnyDepth(s.groundTruthDir() / "material_ids.png");
      const cv::Mat pm = renderFit(led);
      std::vector<std::tuple<double, int, int, double, double, double, double>> px;
      for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
          const Eigen::Vector3d p = rig.pixelPosition_mm(x, y, 0);
          const cv::Vec3f nv = r.svbrdf.normals.at<cv::Vec3f>(y, x), gv = gt.at<cv::Vec3f>(y, x);
          const Eigen::Vector3d n(nv[0], nv[1], nv[2]), ng(gv[0], gv[1], gv[2]);
          const Eigen::Vector3d i = rig.lightDirection(led, p);
          const cv::Vec3f pred = pm.at<cv::Vec3f>(y, x);
          const cv::Vec3f ov = m.at<cv::Vec3f>(y, x);
          const Eigen::Vector3d h = (i + o).normalized();
          px.emplace_back(std::abs(ov[1] - pred[1]), x, y, ov[1], pred[1], std::acos(std::min(1.0, n.dot(h))) * 57.3,
                          std::acos(std::min(1.0, ng.dot(h))) * 57.3);
        }
      std::sort(px.rbegin(), px.rend());
      for (int j = 0; j < 6; ++j) {
        auto [e, x, y, ob, pr, th, thg] = px[j];
        std::cout << "    px (" << x << "," << y << ") mat " << int(idsm.at<uint8_t>(y, x)) << " obs G " << ob << " pred " << pr
                  << " theta_h fit " << th << " gt " << thg << "\n";
      }
    }
    const auto& held = r.report.heldout_conditions;
    for (int j = 0; j < 12; ++j) {
      auto [e, l, th, mean, worst] = per[j];
      const bool h = std::find(held.begin(), held.end(), src->condition(l)) != held.end();
      std::cout << "  light " << src->condition(l) << (h ? " (held)" : "") << " theta " << th << " rmse " << e
                << " mean " << mean << " worst " << worst << "\n";
    }
  }
  // Per material: the error of the fitted normals.
  const cv::Mat ids = readImageAnyDepth(s.groundTruthDir() / "material_ids.png");
  for (int m = 0; m < 8; ++m) {
    cv::Mat mask = ids == m;
    if (cv::countNonZero(mask) == 0) continue;
    const NormalError a = normalError(sh, gt, mask), b = normalError(r.svbrdf.normals, gt, mask);
    std::cout << "  material " << m << " (" << cv::countNonZero(mask) << " px): SH " << a.mean_deg << " -> fit "
              << b.mean_deg << "\n";
  }
}
