// md-indep-score SESSION CAPTURE [--evaluate EVALUATE.json]
// Scores a MicroDome session made from an independent render (CAPTURE, written by md-indep-render)
// against the renderer's own truth: per normal map (results/normals.exr, normals_ps.exr) the angular
// error over the mask (mean, median, p95, slope bias), per region of the renderer's material map and
// over its glossy regions; with --evaluate, the held-out and training PSNR of `microdome evaluate`.
// Prints one JSON object. Reads the session's EXR maps with core/image (not the renderer's code).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "core/image/exr_io.hpp"
#include "core/util/json_util.hpp"

namespace fs = std::filesystem;
using md::Json;

namespace {
struct Stats {
  std::vector<double> e;
  double bias = 0;
  long long nb = 0;
  Json json() const {
    Json j;
    if (e.empty()) return j;
    std::vector<double> v = e;
    std::sort(v.begin(), v.end());
    double m = 0;
    for (double x : v) m += x;
    j["mean_deg"] = m / double(v.size());
    j["median_deg"] = v[v.size() / 2];
    j["p95_deg"] = v[std::min(v.size() - 1, size_t(std::ceil(0.95 * double(v.size()))) - 1)];
    j["pixels"] = v.size();
    j["slope_bias_deg"] = nb ? bias / double(nb) : 0.0;
    return j;
  }
};
double angleDeg(const cv::Vec3d& a, const cv::Vec3d& b) {
  const cv::Vec3d c = a.cross(b);
  return std::atan2(std::sqrt(c.dot(c)), a.dot(b)) * 180 / M_PI;
}
double slopeDeg(const cv::Vec3d& n) { return std::atan2(std::hypot(n[0], n[1]), n[2]) * 180 / M_PI; }
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: md-indep-score SESSION CAPTURE [--evaluate EVALUATE.json]\n";
    return 2;
  }
  try {
    const fs::path S = argv[1], C = argv[2];
    const Json info = md::readJsonFile(C / "truth" / "render.json");
    const int W = info["width"], H = info["height"];
    cv::Mat truth(H, W, CV_64FC3);
    {
      std::ifstream f(C / "truth" / "Normal_gt.txt");
      for (int r = 0; r < H; ++r)
        for (int c = 0; c < W; ++c) {
          cv::Vec3d& n = truth.at<cv::Vec3d>(r, c);
          if (!(f >> n[0] >> n[1] >> n[2])) throw std::runtime_error("truth/Normal_gt.txt is short");
        }
    }
    const cv::Mat mask = cv::imread((C / "mask.png").string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat ids = cv::imread((C / "truth" / "material_ids.png").string(), cv::IMREAD_GRAYSCALE);
    if (mask.size() != truth.size() || ids.size() != truth.size()) throw std::runtime_error("mask or material map of another size");
    const Json& regions = info["regions"];
    Json out;
    out["sample"] = info["sample"];
    out["size"] = W;
    out["lights"] = info["lights"];
    out["saturated_fraction"] = info["saturated_fraction"];
    for (const char* name : {"normals", "normals_ps", "svbrdf/normals"}) {
      const fs::path p = S / "results" / (std::string(name) + ".exr");
      if (!fs::exists(p)) continue;
      const cv::Mat est = md::readExr(p);
      Stats all, glossy;
      std::vector<Stats> per(regions.size());
      for (int r = 0; r < H; ++r)
        for (int c = 0; c < W; ++c) {
          if (!mask.at<uchar>(r, c)) continue;
          const cv::Vec3f ef = est.at<cv::Vec3f>(r, c);
          cv::Vec3d e(ef[0], ef[1], ef[2]);
          const double l = std::sqrt(e.dot(e));
          const cv::Vec3d t = truth.at<cv::Vec3d>(r, c);
          const bool ok = std::isfinite(l) && l > 0;
          const double a = ok ? angleDeg(e / l, t) : 180.0;
          const int id = ids.at<uchar>(r, c);
          for (Stats* s : {&all, id < int(per.size()) ? &per[size_t(id)] : nullptr,
                           id < int(per.size()) && regions[size_t(id)]["glossy"].get<bool>() ? &glossy : nullptr}) {
            if (!s) continue;
            s->e.push_back(a);
            if (ok) {
              s->bias += slopeDeg(e / l) - slopeDeg(t);
              ++s->nb;
            }
          }
        }
      Json m = all.json();
      if (!glossy.e.empty()) m["glossy"] = glossy.json();
      Json rj = Json::array();
      for (size_t i = 0; i < per.size(); ++i) {
        if (per[i].e.empty()) continue;
        Json x = per[i].json();
        x["name"] = regions[i]["name"];
        x["glossy"] = regions[i]["glossy"];
        rj.push_back(x);
      }
      m["regions"] = rj;
      out[name] = m;
    }
    for (int i = 3; i + 1 < argc; ++i)
      if (std::string(argv[i]) == "--evaluate") {
        const Json ev = md::readJsonFile(argv[i + 1]);
        for (const char* set : {"train", "heldout"})
          if (ev.contains(set)) out[std::string(set) + "_psnr"] = ev[set]["psnr"];
      }
    std::cout << out.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "md-indep-score: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
