// Lambertian photometric stereo's speed (core/normals/ps.hpp) on data of a DiLiGenT-sized capture:
// 96 directional lights over the upper hemisphere, 612 x 512 px, a Lambertian sphere-and-plane
// scene rendered in memory (no file reading). scripts/bench-peers times NumPy's least-squares
// solve of the same problem beside it.
//   microdome bench 'PhotometricStereo'
// Arg 0: the plain Lambertian least squares (no light selection, no refits, no glossy test: what the
// NumPy solve computes); 1: the defaults (dark/bright selection, three robust refits, glossy test).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "core/normals/ps.hpp"

namespace {

constexpr int kW = 612, kH = 512, kLights = 96;

struct Scene {
  md::Rig rig;
  std::vector<int> leds;
  std::vector<std::string> conditions;
  std::vector<cv::Mat> images;  // CV_32FC3 per light
};

const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    sc.rig.light_model = md::LightModel::Directional;
    sc.rig.camera.width = kW;
    sc.rig.camera.height = kH;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    for (int l = 0; l < kLights; ++l) {
      // spread over the hemisphere up to 60 degrees from the zenith (a golden-angle spiral)
      const double z = 1.0 - (1.0 - std::cos(M_PI / 3)) * (l + 0.5) / kLights;
      const double phi = l * 2.399963229728653, r = std::sqrt(1 - z * z);
      md::Light L;
      L.id = l;
      L.direction = Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
      sc.rig.lights.push_back(L);
      sc.leds.push_back(l);
      sc.conditions.push_back("L" + std::to_string(l));
    }
    cv::Mat n(kH, kW, CV_32FC3);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const double dx = (x - kW / 2.0) / 200.0, dy = (kH / 2.0 - y) / 200.0, rr = dx * dx + dy * dy;
        const Eigen::Vector3d nv = rr < 1 ? Eigen::Vector3d(dx, dy, std::sqrt(1 - rr)) : Eigen::Vector3d(0.1, 0.05, 1).normalized();
        n.at<cv::Vec3f>(y, x) = cv::Vec3f(float(nv.x()), float(nv.y()), float(nv.z()));
      }
    for (int l = 0; l < kLights; ++l) {
      const Eigen::Vector3f d = sc.rig.lights[size_t(l)].direction.cast<float>();
      cv::Mat img(kH, kW, CV_32FC3);
      for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
          const cv::Vec3f& v = n.at<cv::Vec3f>(y, x);
          const float s = std::max(0.f, v[0] * d.x() + v[1] * d.y() + v[2] * d.z());
          img.at<cv::Vec3f>(y, x) = cv::Vec3f(0.6f * s, 0.5f * s, 0.4f * s);
        }
      sc.images.push_back(img);
    }
    return sc;
  }();
  return s;
}

void BM_PhotometricStereo(benchmark::State& st) {
  const Scene& sc = scene();
  md::normals::PsOptions o;
  if (st.range(0) == 0) {
    o.dark_fraction = 0;
    o.bright_fraction = 0;
    o.refits = 0;
    o.glossy_residual = 0;
  }
  o.tile_rows = kH;
  const auto read = [&](const std::string& c, const cv::Rect& roi) { return sc.images[size_t(std::stoi(c.substr(1)))](roi); };
  for (auto _ : st) {
    const md::normals::PsResult r = md::normals::photometricStereo(sc.rig, sc.leds, sc.conditions, read, cv::Size(kW, kH), o);
    benchmark::DoNotOptimize(r.normals.data);
  }
  st.SetLabel(st.range(0) == 0 ? "plain least squares" : "defaults (robust)");
  st.counters["pixels"] = double(kW) * kH;
  st.counters["lights"] = kLights;
}
BENCHMARK(BM_PhotometricStereo)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
