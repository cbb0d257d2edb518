// `microdome render S --light x,y,z ...`: relights the fitted SVBRDF of a session (core/relight),
// optionally after material edits (docs/evaluation.md, "Edit files").
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "command.hpp"
#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/relight/edits.hpp"
#include "core/relight/render.hpp"
#include "core/session/session.hpp"
#include "core/svbrdf/model.hpp"
#include "core/util/error.hpp"

namespace md::cli {
namespace {

const char* kUsageText =
    "usage: microdome render SESSION (--light X,Y,Z | --led N) --out IMAGE.exr [options]\n"
    "  --light X,Y,Z      point light position in the stage frame (mm); with --directional, a\n"
    "                     direction toward the light (any length)\n"
    "  --directional      treat --light as a direction (distant light, no falloff)\n"
    "  --led N            use LED N of the session's rig (position, intensity)\n"
    "  --intensity R,G,B  light intensity (default 1,1,1 = a nominal LED at the rig's reference\n"
    "                     distance; the fitted bases carry the session's radiometric scale)\n"
    "  --view X,Y,Z       view direction toward the camera, orthographic (default the rig's, 0,0,1)\n"
    "  --edit FILE        apply the material edits of FILE first (JSON, see docs/evaluation.md)\n"
    "  --tile NxM         tile the maps N columns by M rows, mirrored (object-scale renders)\n"
    "  --no-mirror        with --tile: repeat the tiles instead of mirroring them\n"
    "  --downsample F     average F x F pixel blocks after rendering (supersampled object-scale view)\n"
    "  --out IMAGE.exr    the linear render (float RGB OpenEXR)\n"
    "  --png FILE.png     also a tone-mapped 8-bit preview (99.5th percentile to white, sRGB gamma)\n";

// True when `file` lies in the folder `dir` (or below it), after resolving links and "..".
bool isInside(const std::filesystem::path& file, const std::filesystem::path& dir) {
  const auto f = std::filesystem::weakly_canonical(std::filesystem::absolute(file));
  const auto d = std::filesystem::weakly_canonical(std::filesystem::absolute(dir));
  return std::mismatch(d.begin(), d.end(), f.begin(), f.end()).first == d.end();
}

Eigen::Vector3d parseVec3(const std::string& opt, const std::string& s) {
  std::stringstream ss(s);
  std::string tok;
  std::vector<double> v;
  while (std::getline(ss, tok, ',')) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (tok.empty() || *end != '\0' || !std::isfinite(x)) throw UsageError("--" + opt + " expects three numbers X,Y,Z, got '" + s + "'");
    v.push_back(x);
  }
  if (v.size() != 3) throw UsageError("--" + opt + " expects three numbers X,Y,Z, got '" + s + "'");
  return {v[0], v[1], v[2]};
}

std::pair<int, int> parseTile(const std::string& s) {
  const auto x = s.find_first_of("xX");
  if (x == std::string::npos) throw UsageError("--tile expects NxM, e.g. 3x2, got '" + s + "'");
  char* e1 = nullptr;
  char* e2 = nullptr;
  const std::string a = s.substr(0, x), b = s.substr(x + 1);
  const long n = std::strtol(a.c_str(), &e1, 10), m = std::strtol(b.c_str(), &e2, 10);
  if (a.empty() || b.empty() || *e1 || *e2 || n < 1 || m < 1 || n > 64 || m > 64)
    throw UsageError("--tile expects NxM with 1 <= N, M <= 64, got '" + s + "'");
  return {static_cast<int>(n), static_cast<int>(m)};
}

cv::Mat toneMap8(const cv::Mat& img) {
  std::vector<float> v;
  v.reserve(img.total() * 3);
  const float* p = img.ptr<float>();
  for (size_t i = 0; i < img.total() * 3; ++i)
    if (std::isfinite(p[i]) && p[i] > 0) v.push_back(p[i]);
  float white = 1.0f;
  if (!v.empty()) {
    const size_t k = static_cast<size_t>(0.995 * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    white = std::max(v[k], 1e-20f);
  }
  cv::Mat out(img.size(), CV_8UC3);
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) {
      const cv::Vec3f x = img.at<cv::Vec3f>(r, c);
      cv::Vec3b& o = out.at<cv::Vec3b>(r, c);
      for (int k = 0; k < 3; ++k) {
        double t = std::clamp(static_cast<double>(x[k]) / white, 0.0, 1.0);
        t = t <= 0.0031308 ? 12.92 * t : 1.055 * std::pow(t, 1 / 2.4) - 0.055;  // sRGB
        o[k] = static_cast<uchar>(std::lround(255 * t));
      }
    }
  return out;
}

int runRender(const std::vector<std::string>& argv) {
  const Args args(argv, {"directional", "no-mirror"});
  args.allowOnly({"light", "directional", "led", "intensity", "view", "edit", "tile", "no-mirror", "downsample", "out", "png"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one session folder");
  const std::string out = args.require("out");
  {
    // --out is always OpenEXR; a preview in another format is --png's job.
    std::string ext = std::filesystem::path(out).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext != ".exr")
      throw UsageError("--out writes a float OpenEXR and must end in .exr, got '" + out + "' (--png FILE.png writes a preview)");
  }
  if (args.has("png")) {
    std::string ext = std::filesystem::path(args.get("png")).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext != ".png") throw UsageError("--png writes an 8-bit PNG and must end in .png, got '" + args.get("png") + "'");
  }
  if (args.has("light") == args.has("led")) throw UsageError("give exactly one of --light X,Y,Z and --led N");
  const Session s = Session::open(args.positional()[0], Session::Mode::ReadOnly);
  // An output inside the session (results/renders/...) is a write into it: held like any writer's.
  SessionLock lock;
  for (const std::string& file : {out, args.get("png", "")})
    if (!file.empty() && !lock.held() && isInside(std::filesystem::path(file), s.dir())) lock = SessionLock::acquire(s.dir(), "render");
  if (!std::filesystem::exists(s.resultsDir() / "svbrdf" / "bases.json"))
    throw InputError(s.dir().string(), "results/svbrdf/bases.json", "the session has no fitted SVBRDF (run `microdome fit` first)");
  svbrdf::Svbrdf sv = svbrdf::loadSvbrdf(s);

  relight::RenderLight light;
  if (args.has("led")) {
    const long long n = args.integer("led", -1);
    if (n < 0 || n >= static_cast<long long>(s.rig().lights.size()))
      throw UsageError("--led must be 0.." + std::to_string(s.rig().lights.size() - 1));
    light = relight::RenderLight::fromRig(s.rig(), static_cast<size_t>(n));
  } else {
    const Eigen::Vector3d v = parseVec3("light", args.get("light"));
    light.reference_distance_mm = s.rig().reference_distance_mm;
    if (args.has("directional")) {
      light.kind = relight::RenderLight::Kind::Directional;
      light.direction = v;
    } else {
      light.position_mm = v;
    }
  }
  if (args.has("intensity")) light.intensity_rgb = parseVec3("intensity", args.get("intensity"));
  light.validate("--light");

  relight::RenderOptions ro;
  ro.view = args.has("view") ? parseVec3("view", args.get("view")) : s.rig().camera.view;
  if (ro.view.norm() < 1e-12 || ro.view.normalized().z() <= 0) throw UsageError("--view must point above the stage (z > 0)");

  if (args.has("edit")) relight::applyEditFile(sv, args.get("edit"));
  if (args.has("tile")) {
    const auto [n, m] = parseTile(args.get("tile"));
    sv = relight::tile(sv, n, m, !args.has("no-mirror"));
  }
  cv::Mat img = relight::render(sv, s.rig(), light, ro);
  const long long ds = args.integer("downsample", 1);
  if (ds < 1 || ds > 64) throw UsageError("--downsample must be 1..64");
  if (ds > 1) {
    cv::Mat small;
    cv::resize(img, small, cv::Size(std::max(1, img.cols / static_cast<int>(ds)), std::max(1, img.rows / static_cast<int>(ds))), 0, 0,
               cv::INTER_AREA);
    img = small;
  }
  ExrWriteOptions wo;
  wo.half = false;
  wo.strings["microdome.session"] = s.dir().string();
  wo.strings["microdome.light"] = light.kind == relight::RenderLight::Kind::Point ? "point" : "directional";
  wo.strings["microdome.colour_space"] = s.colourSpace();
  if (const auto m = s.colourMatrix(); !m.empty()) wo.strings["microdome.colour_matrix"] = Json(m).dump();
  writeExr(out, img, wo);
  if (args.has("png")) writePng8(args.get("png"), toneMap8(img));
  std::cerr << "render: " << img.cols << "x" << img.rows << " px, " << sv.K() << " bases -> " << out << "\n";
  std::cout << out << "\n";
  return kOk;
}

const Registrar reg({"render", "relight the fitted SVBRDF (any light, view, material edits, tiling)", kUsageText, runRender});

}  // namespace
}  // namespace md::cli
