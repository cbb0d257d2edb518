// The HTML report of a session: a self-contained folder (index.html and its PNG images) with the
// albedo, normals, a relit picture, the heights with a µm colour bar, the fit's figures, the
// calibration used and the session's history.
#include <cmath>
#include <iomanip>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/export/internal.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"
#include "microdome/version.hpp"

namespace md::exporting::detail {
namespace fs = std::filesystem;

namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string fmt(double v, int digits = 4) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

std::string figure(const std::string& file, const std::string& caption) {
  return "<figure><img src=\"" + file + "\" alt=\"" + esc(caption) + "\"><figcaption>" + esc(caption) +
         "</figcaption></figure>\n";
}

}  // namespace

void exportReport(const Session& s, const fs::path& out, const ExportOptions& o, ExportReport& rep,
                  const ProgressFn& progress) {
  makeFolder(out);
  auto step = [&](double f, const std::string& t) {
    if (progress) progress(f, "report: " + t);
  };
  auto write = [&](const std::string& name, const std::string& bytes) {
    writeFileAtomic(out / name, bytes);
    rep.files.push_back(out / name);
  };
  const bool hasFit = s.hasResult("svbrdf/bases.json") && basisCount(s) > 0;
  const bool hasHeights = s.hasResult("height_um.exr");
  const bool hasNormals = s.hasResult("normals.exr");
  if (!hasFit && !hasHeights && !hasNormals)
    missing(s, "normals.exr", "results to report", "normals");
  const double pitch = s.rig().camera.pixel_pitch_um;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>MicroDome report: "
    << esc(s.dir().filename().string()) << "</title>\n<style>body{font-family:sans-serif;margin:2em;max-width:70em}"
    << "figure{display:inline-block;margin:0 1em 1em 0;vertical-align:top}img{max-width:30em;image-rendering:pixelated;"
    << "border:1px solid #ccc}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 8px;text-align:left}"
    << "pre{background:#f6f6f6;padding:1em;overflow:auto;max-height:30em}</style></head><body>\n";
  h << "<h1>" << esc(s.dir().filename().string()) << "</h1>\n";
  h << "<p>Made by MicroDome " << kVersion << " from the session folder <code>" << esc(s.dir().string())
    << "</code>.</p>\n";
  // sample and rig
  h << "<h2>Sample and rig</h2>\n<table>\n";
  h << "<tr><th>image</th><td>" << s.rig().camera.width << " &times; " << s.rig().camera.height << " px</td></tr>\n";
  h << "<tr><th>pixel pitch</th><td>" << fmt(pitch) << " &micro;m (field " << fmt(pitch * s.rig().camera.width / 1000.0)
    << " &times; " << fmt(pitch * s.rig().camera.height / 1000.0) << " mm)</td></tr>\n";
  h << "<tr><th>lights</th><td>" << s.rig().lights.size() << "</td></tr>\n";
  h << "<tr><th>colour space</th><td>" << esc(s.colourSpace()) << "</td></tr>\n";
  if (s.sample().is_object() && !s.sample().empty())
    h << "<tr><th>sample</th><td><code>" << esc(s.sample().dump()) << "</code></td></tr>\n";
  h << "</table>\n";

  h << "<h2>Maps</h2>\n";
  step(0.1, "albedo");
  const cv::Size size(s.rig().camera.width, s.rig().camera.height);
  cv::Mat alb = albedo8(s, size);
  if (!alb.empty()) {
    write("albedo.png", pngBytes(alb));
    h << figure("albedo.png", std::string("Diffuse albedo (") + (hasFit ? "the fit" : "photometric stereo") +
                                  "), sRGB, scaled to its 99.5th percentile");
  }
  step(0.25, "normals");
  if (hasNormals) {
    const cv::Mat n = s.readResultExr("normals");
    cv::Mat n8;
    n.convertTo(n8, CV_8UC3, 127.5, 127.5);
    write("normals.png", pngBytes(n8));
    h << figure("normals.png", "Normals: RGB = (x, y, z + 1) / 2, stage frame (x right, y up)");
  }
  step(0.4, "relit");
  svbrdf::Svbrdf fit;
  if (hasFit) {
    fit = requireFit(s);
    write("relit.png", pngBytes(linearTo8(relitImage(s, fit, o.light_azimuth_deg, o.light_elevation_deg))));
    h << figure("relit.png", "Relit from the fit: a directional light at azimuth " + fmt(o.light_azimuth_deg) +
                                 " deg, elevation " + fmt(o.light_elevation_deg) + " deg");
  }
  step(0.6, "heights");
  if (hasHeights) {
    const cv::Mat hm = s.readResultExr("height_um");
    double lo = 0, hi = 0;
    cv::minMaxLoc(hm, &lo, &hi);
    cv::Mat g8, col, rgb;
    hm.convertTo(g8, CV_8U, hi > lo ? 255.0 / (hi - lo) : 0.0, hi > lo ? -lo * 255.0 / (hi - lo) : 0.0);
    cv::applyColorMap(g8, col, cv::COLORMAP_VIRIDIS);
    cv::cvtColor(col, rgb, cv::COLOR_BGR2RGB);
    write("height.png", pngBytes(rgb));
    cv::Mat bar(1, 256, CV_8U);
    for (int i = 0; i < 256; ++i) bar.at<uchar>(0, i) = uchar(i);
    cv::resize(bar, bar, cv::Size(256, 16), 0, 0, cv::INTER_NEAREST);
    cv::applyColorMap(bar, col, cv::COLORMAP_VIRIDIS);
    cv::cvtColor(col, rgb, cv::COLOR_BGR2RGB);
    write("height_colourbar.png", pngBytes(rgb));
    h << "<figure><img src=\"height.png\" alt=\"Heights\"><figcaption>Heights (&micro;m), relief range "
      << fmt(hi - lo) << " &micro;m<br><span class=\"bar\">" << fmt(lo) << " &micro;m "
      << "<img src=\"height_colourbar.png\" alt=\"colour bar\" style=\"width:16em;height:1em;vertical-align:middle\"> "
      << fmt(hi) << " &micro;m</span></figcaption></figure>\n";
  }
  step(0.8, "figures");
  h << "<h2>Fit</h2>\n";
  if (hasFit) {
    h << "<table><tr><th>basis</th><th>diffuse RGB</th><th>specular</th><th>Fresnel RGB</th></tr>\n";
    for (int k = 0; k < fit.K(); ++k) {
      const auto& b = fit.bases[size_t(k)];
      h << "<tr><td>" << esc(b.name) << "</td><td>" << fmt(b.diffuse_rgb[0]) << ", " << fmt(b.diffuse_rgb[1]) << ", "
        << fmt(b.diffuse_rgb[2]) << "</td><td>" << fmt(b.specular) << "</td><td>" << fmt(b.fresnel_rgb[0]) << ", "
        << fmt(b.fresnel_rgb[1]) << ", " << fmt(b.fresnel_rgb[2]) << "</td></tr>\n";
    }
    h << "</table>\n";
    if (s.hasResult("svbrdf/fit.json")) {
      const Json f = s.readResultJson("svbrdf/fit");
      h << "<table>\n<tr><th>K</th><td>" << f.value("K", fit.K()) << "</td></tr>\n";
      if (f.contains("k_selection") && f["k_selection"].is_array())
        for (const auto& kc : f["k_selection"])
          h << "<tr><th>CV error at K = " << kc.value("K", 0) << "</th><td>" << fmt(kc.value("cv_error", 0.0))
            << "</td></tr>\n";
      if (f.contains("iterations") && f["iterations"].is_array() && !f["iterations"].empty()) {
        const Json* last = &f["iterations"].back();
        for (const auto& it : f["iterations"])
          if (it.value("kept", false)) last = &it;
        h << "<tr><th>training RMSE</th><td>" << fmt(last->value("train_rmse", 0.0)) << "</td></tr>\n"
          << "<tr><th>cross-validation RMSE</th><td>" << fmt(last->value("cv_rmse", 0.0)) << "</td></tr>\n"
          << "<tr><th>held-out RMSE</th><td>" << fmt(last->value("heldout_rmse", 0.0)) << "</td></tr>\n"
          << "<tr><th>iterations</th><td>" << f["iterations"].size() << "</td></tr>\n";
      }
      if (f.contains("heldout_conditions") && f["heldout_conditions"].is_array())
        h << "<tr><th>held-out lights</th><td>" << f["heldout_conditions"].size() << "</td></tr>\n";
      if (f.contains("stopped_because")) h << "<tr><th>stopped because</th><td>" << esc(f["stopped_because"].dump()) << "</td></tr>\n";
      if (f.contains("seconds_total")) h << "<tr><th>time</th><td>" << fmt(f.value("seconds_total", 0.0)) << " s</td></tr>\n";
      h << "</table>\n";
    }
  } else {
    h << "<p>No fit yet: run <code>microdome fit " << esc(s.dir().string()) << "</code>.</p>\n";
  }
  h << "<h2>Calibration</h2>\n";
  if (s.calibration().is_object() && !s.calibration().empty())
    h << "<pre>" << esc(s.calibration().dump(2)) << "</pre>\n";
  else
    h << "<p>No calibration applied: the rig file's nominal geometry was used.</p>\n";
  h << "<h2>History</h2>\n<table><tr><th>time (UTC)</th><th>step</th><th>version</th><th>parameters</th></tr>\n";
  for (const auto& e : s.history())
    h << "<tr><td>" << esc(e.time_utc) << "</td><td>" << esc(e.step) << "</td><td>" << esc(e.program_version)
      << "</td><td><code>" << esc(e.parameters.dump()) << "</code></td></tr>\n";
  h << "</table>\n</body></html>\n";
  write("index.html", h.str());  // last
  step(1.0, "done");
}

}  // namespace md::exporting::detail
