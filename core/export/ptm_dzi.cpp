// The PTM export (an LRGB polynomial texture map fitted to the fit relit over a hemisphere of
// directional lights) and the DeepZoom tile pyramid.
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/export/internal.hpp"
#include "core/export/ptm.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"

namespace md::exporting::detail {
namespace fs = std::filesystem;

void exportPtm(const Session& s, const fs::path& out, const ExportOptions& o, ExportReport& rep,
               const ProgressFn& progress, const CancelToken* cancel) {
  checkWritable(out);
  const svbrdf::Svbrdf fit = requireFit(s);
  const auto lights = rti::hemisphereLights(o.ptm_lights);
  double exposure = 1;
  rti::Ptm p = rti::fitLrgbPtm(fit, s.rig(), lights, &exposure, [&](int done, int total) {
    if (cancel) cancel->check();
    if (progress) progress(double(done) / total, "PTM: light " + std::to_string(done) + " of " + std::to_string(total));
  });
  rti::writePtm(out, p);
  rep.files.push_back(out);
  Json lj = Json::array();
  for (const auto& l : lights) lj.push_back({l[0], l[1], l[2]});
  const Json side{{"format", "microdome-export"},
                  {"version", 1},
                  {"file", out.filename().string()},
                  {"file_format", "PTM_1.2, PTM_FORMAT_LRGB"},
                  {"session", s.dir().string()},
                  {"pixel_pitch_um", s.rig().camera.pixel_pitch_um},
                  {"fitted_to", "the SVBRDF fit relit under the directional lights below (stage frame)"},
                  {"values", "linear (no sRGB curve): shown value = exposure x rendered DN/s"},
                  {"exposure", exposure},
                  {"lights", lj}};
  const fs::path sp = out.string() + ".json";
  writeFileAtomic(sp, side.dump(2) + "\n");
  rep.files.push_back(sp);
}

void exportDzi(const Session& s, const fs::path& out, const ExportOptions& o, ExportReport& rep) {
  if (out.extension() != ".dzi") throw InputError(out.string(), "--out", "a DeepZoom export is named NAME.dzi (its tiles go to NAME_files/)");
  checkWritable(out);
  cv::Mat img;
  if (o.image == "relit") {
    const auto fit = requireFit(s);
    img = linearTo8(relitImage(s, fit, o.light_azimuth_deg, o.light_elevation_deg));
  } else {
    img = albedo8(s, cv::Size(s.rig().camera.width, s.rig().camera.height));
    if (img.empty()) {
      cv::Mat alb = loadMap(s, MapKind::Albedo).image;  // names the step to run
      if (alb.channels() == 1) cv::cvtColor(alb, alb, cv::COLOR_GRAY2RGB);
      img = linearTo8(alb);
    }
  }
  const fs::path files = fs::path(out).replace_extension("").string() + "_files";
  std::error_code ec;
  if (fs::exists(files, ec)) {
    if (!fs::exists(out, ec))
      throw IoError(files.string(), "", "exists but is not the tile folder of " + out.filename().string() + ": not replaced");
    fs::remove_all(files, ec);
  }
  makeFolder(files);
  const int W = img.cols, H = img.rows, ts = o.tile_size, ov = o.overlap;
  const int maxLevel = int(std::ceil(std::log2(double(std::max(W, H)))));
  const std::string ext = o.tile_format == "jpg" ? ".jpg" : ".png";
  const std::vector<int> params = ext == ".jpg" ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, 90} : std::vector<int>{};
  size_t tiles = 0;
  for (int level = maxLevel; level >= 0; --level) {
    const double f = std::ldexp(1.0, maxLevel - level);
    const int w = std::max(1, int(std::ceil(W / f))), h = std::max(1, int(std::ceil(H / f)));
    cv::Mat li;
    if (w == W && h == H) li = img;
    else cv::resize(img, li, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    cv::Mat bgr;
    cv::cvtColor(li, bgr, cv::COLOR_RGB2BGR);
    const fs::path dir = files / std::to_string(level);
    makeFolder(dir);
    const int cols = (w + ts - 1) / ts, rows = (h + ts - 1) / ts;
    for (int col = 0; col < cols; ++col)
      for (int row = 0; row < rows; ++row) {
        const int x0 = std::max(0, col * ts - ov), y0 = std::max(0, row * ts - ov);
        const int x1 = std::min(w, (col + 1) * ts + ov), y1 = std::min(h, (row + 1) * ts + ov);
        std::vector<uchar> buf;
        if (!cv::imencode(ext, bgr(cv::Rect(x0, y0, x1 - x0, y1 - y0)), buf, params))
          throw IoError(dir.string(), "", "cannot encode a tile");
        writeFileAtomic(dir / (std::to_string(col) + "_" + std::to_string(row) + ext),
                        std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
        ++tiles;
      }
  }
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<Image xmlns=\"http://schemas.microsoft.com/deepzoom/2008\" Format=\"" << ext.substr(1) << "\" Overlap=\"" << ov
    << "\" TileSize=\"" << ts << "\">\n  <Size Width=\"" << W << "\" Height=\"" << H << "\"/>\n</Image>\n";
  writeFileAtomic(out, x.str());  // last: its presence marks a complete pyramid
  rep.files.push_back(out);
  rep.files.push_back(files);
  rep.messages.push_back("dzi: " + std::to_string(maxLevel + 1) + " levels, " + std::to_string(tiles) + " tiles in " +
                         files.string());
}

}  // namespace md::exporting::detail
