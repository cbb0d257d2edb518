#include "core/height/height_session.hpp"

#include <filesystem>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/session/result_commit.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::height {

cv::Mat readSessionMask(const Session& s) {
  const auto path = s.resultsDir() / "mask.png";
  if (!std::filesystem::exists(path)) return {};
  cv::Mat m = readImageAnyDepth(path);
  if (m.depth() != CV_8U) throw InputError(path.string(), "", "the mask must be an 8-bit PNG (255 = valid)");
  if (m.channels() != 1) {
    std::vector<cv::Mat> ch;
    cv::split(m, ch);
    m = ch[0];
  }
  const auto& cam = s.rig().camera;
  if (m.cols != cam.width || m.rows != cam.height)
    throw InputError(path.string(), "", "mask is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                                            ", the camera " + std::to_string(cam.width) + "x" + std::to_string(cam.height));
  return m;
}

IntegrateReport integrateSession(Session& s, const SessionIntegrateOptions& opt, const ProgressFn& progress,
                                 const CancelToken* cancel) {
  cv::Mat normals;
  std::string source;
  if (opt.from_ground_truth) {
    const auto p = s.groundTruthDir() / "normals.exr";
    if (!std::filesystem::exists(p)) throw InputError(p.string(), "", "the session has no ground-truth normals");
    normals = readExr(p);
    source = "ground_truth/normals.exr";
  } else {
    if (!s.hasResult("normals.exr"))
      throw InputError((s.resultsDir() / "normals.exr").string(), "", "no normals yet: run `microdome normals` first");
    normals = s.readResultExr("normals");
    source = "results/normals.exr";
  }
  if (normals.type() != CV_32FC3) throw InputError(source, "", "normals must have three channels (R,G,B = x,y,z)");
  IntegrateOptions io = opt.tuning;
  io.method = opt.method;
  io.pitch_um = s.rig().camera.pixel_pitch_um;
  io.mask = opt.use_mask ? readSessionMask(s) : cv::Mat();
  IntegrateReport rep;
  cv::Mat h = integrateNormals(normals, io, &rep, progress, cancel);
  if (rep.bad_normals > 0)
    log::warning("height", std::to_string(rep.bad_normals) + " normals in " + source + " were unusable (NaN or n_z <= 0) and integrated as flat");
  // The height map, its preview and the history entry land together or not at all.
  ResultCommit commit(s, "integrate");
  commit.writeExr("height_um", h, {{"microdome.source", source}, {"microdome.method", methodName(io.method)}});
  double lo = 0, hi = 0;
  if (io.mask.empty()) cv::minMaxLoc(h, &lo, &hi);
  else cv::minMaxLoc(h, &lo, &hi, nullptr, nullptr, io.mask);
  writePng16(commit.path("height_preview.png"), toPreview16(h, lo, hi > lo ? hi : lo + 1));
  commit.commit({{"method", methodName(io.method)},
                             {"source", source},
                             {"masked", !io.mask.empty()},
                             {"pitch_um", io.pitch_um},
                             {"relief_um", rep.relief_um},
                             {"iterations", rep.iterations},
                             {"cg_iterations", rep.cg_iterations},
                             {"bad_normals", rep.bad_normals},
                             {"seconds", rep.seconds},
                             {"preview_range_um", {lo, hi}}});
  return rep;
}

}  // namespace md::height
