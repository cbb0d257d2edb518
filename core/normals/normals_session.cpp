#include "core/normals/normals_session.hpp"

#include "core/calibration/white_target.hpp"

#include <chrono>
#include <filesystem>

#include "core/height/height.hpp"
#include "core/height/height_session.hpp"
#include "core/image/exr_io.hpp"
#include "core/registration/registration.hpp"
#include "core/session/result_commit.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::normals {

const char* methodName(Method m) { return m == Method::Sh ? "sh" : "ps"; }

Method parseMethod(const std::string& s) {
  if (s == "sh") return Method::Sh;
  if (s == "ps") return Method::Ps;
  throw InputError("normals", "method", "expected \"sh\" or \"ps\", got \"" + s + "\"");
}

const char* shadowsName(ShShadows s) { return s == ShShadows::None ? "none" : s == ShShadows::FromPs ? "ps" : "sh"; }

ShShadows parseShadows(const std::string& s) {
  if (s == "none") return ShShadows::None;
  if (s == "ps") return ShShadows::FromPs;
  if (s == "sh") return ShShadows::FromSh;
  throw InputError("normals", "shadows", "expected \"none\", \"ps\" or \"sh\", got \"" + s + "\"");
}

namespace {
bool shAvailable(const Session& s) {
  if (!sh::planHasSh(s.plan(), s.rig())) return false;
  for (const auto& c : s.plan().conditions)
    if (c.kind == ConditionKind::Pattern && sh::parsePattern(c.pattern, c.id) && !s.hasHdr(c.id)) return false;
  return true;
}

Json stats(const AngularStats& a) {
  return {{"mean_deg", a.mean_deg}, {"median_deg", a.median_deg}, {"p95_deg", a.p95_deg}, {"pixels", a.pixels}};
}
}  // namespace

SessionNormalsReport computeSessionNormals(Session& s, const SessionNormalsOptions& opt, const ProgressFn& progress,
                                           const CancelToken* cancel) {
  const auto t0 = std::chrono::steady_clock::now();
  const Rig& rig = s.rig();
  const cv::Size size(rig.camera.width, rig.camera.height);
  const auto source = calibration::calibratedImageSource(s);  // registered, and divided by the calibrated flat field
  const ImageReader read = [&](const std::string& id, const cv::Rect& roi) { return source->read(id, roi); };
  SessionNormalsReport rep;
  rep.method = opt.method ? *opt.method : (shAvailable(s) ? Method::Sh : Method::Ps);
  Json summary{{"method", methodName(rep.method)}, {"registered", source->registered()}};
  // The point-light conditions with HDR images.
  std::vector<int> leds;
  std::vector<std::string> ids;
  long long missing = 0;
  for (const auto* c : s.plan().ofKind(ConditionKind::Point)) {
    if (!s.hasHdr(c->id)) { ++missing; continue; }
    leds.push_back(c->led);
    ids.push_back(c->id);
  }
  cv::Mat normals;
  // The maps and the history entry land together or not at all (a full disk leaves the old ones).
  ResultCommit commit(s, "normals");
  if (rep.method == Method::Sh) {
    if (!sh::planHasSh(s.plan(), rig))
      throw InputError((s.dir() / "session.json").string(), "plan", "the capture plan has no complete set of SH patterns; use --method ps");
    for (const auto& f : sh::planFunctions(s.plan(), rig, opt.sh.max_band))
      for (const auto& id : {f.pos_id, f.neg_id})
        if (!id.empty() && !s.hasHdr(id))
          throw InputError(s.hdrPath(id).string(), "", "the SH pattern image is missing (run `microdome hdr` first)");
    // Cast shadows: the relief for the visibility of each LED (docs/normals-and-heights.md).
    ShShadows shadows = opt.sh_shadows;
    if (shadows == ShShadows::FromPs && static_cast<int>(ids.size()) < opt.ps.min_lights) {
      summary["shadows_note"] = "too few point-light images for photometric stereo (" + std::to_string(ids.size()) +
                                "); the relief comes from a first SH pass";
      shadows = ShShadows::FromSh;
    }
    cv::Mat height_um;
    const auto ts = std::chrono::steady_clock::now();
    const double share = shadows == ShShadows::None ? 0.0 : 0.5;
    auto sub = [&](double a, double b) -> ProgressFn {
      if (!progress) return {};
      return [&progress, a, b](double f, const std::string& m) { progress(a + (b - a) * f, m); };
    };
    if (shadows != ShShadows::None) {
      cv::Mat first;
      if (shadows == ShShadows::FromPs) {
        // The photometric-stereo normals are kept as well: the SVBRDF fit uses them beside the SH
        // normals (a second candidate for its prior, docs/svbrdf-fit.md).
        // They stay Lambertian (no lobe centres on glossy pixels): the SH normals follow the
        // highlights, and the fit weighs the PS map by its residual (docs/normals-and-heights.md).
        PsOptions pso = opt.ps;
        pso.glossy_residual = 0;
        PsResult pr = photometricStereo(rig, leds, ids, read, size, pso, cv::Mat(), sub(0, share), cancel);
        first = pr.normals;
        commit.writeExr("normals_ps", pr.normals, {{"microdome.method", "ps"}});
        commit.writeExr("albedo_ps", pr.albedo, {{"microdome.method", "ps"}});
        commit.writeExr("residual_ps", pr.residual, {{"microdome.method", "ps"}});
        summary["ps_normals_written"] = true;
      } else first = shNormals(rig, s.plan(), read, size, opt.sh, sub(0, share), cancel).normals;
      height::IntegrateOptions io;
      io.pitch_um = rig.camera.pixel_pitch_um;
      height_um = height::integrateNormals(first, io);
      summary["shadow_relief_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
    }
    summary["shadows"] = shadowsName(shadows);
    ShResult r = shNormals(rig, s.plan(), read, size, opt.sh, sub(share, 1.0), cancel, height_um);
    normals = r.normals;
    commit.writeExr("normals_sh", normals, {{"microdome.method", "sh"}});
    summary["hole_pixels"] = r.hole_pixels;
    summary["ring_refits"] = r.ring_refits;
    summary["outliers_replaced"] = r.outliers_replaced;
    summary["failed_pixels"] = r.failed;
    summary["median_alpha"] = cv::mean(r.alpha)[0];
    summary["warnings"] = r.warnings;
    summary["lm_iterations"] = opt.sh.lm_iterations;
    summary["hole_correction"] = opt.sh.hole_correction;
  } else {
    if (missing > 0)
      log::warning("normals", std::to_string(missing) + " point-light conditions have no HDR image; photometric stereo uses the other " +
                                  std::to_string(ids.size()));
    if (static_cast<int>(ids.size()) < opt.ps.min_lights)
      throw InputError((s.dir() / "hdr").string(), "", "photometric stereo needs at least " + std::to_string(opt.ps.min_lights) +
                                                           " point-light HDR images, found " + std::to_string(ids.size()));
    PsResult r = photometricStereo(rig, leds, ids, read, size, opt.ps, cv::Mat(), progress, cancel);
    normals = r.normals;
    commit.writeExr("normals_ps", normals, {{"microdome.method", "ps"}});
    commit.writeExr("albedo_ps", r.albedo, {{"microdome.method", "ps"}});
    commit.writeExr("residual_ps", r.residual, {{"microdome.method", "ps"}});
    summary["lights"] = ids.size();
    summary["missing_lights"] = missing;
    summary["failed_pixels"] = r.failed;
    summary["near_field_passes"] = opt.ps.near_field_passes;
    summary["dark_fraction"] = opt.ps.dark_fraction;
    summary["bright_fraction"] = opt.ps.bright_fraction;
    summary["glossy_residual"] = opt.ps.glossy_residual;
    summary["glossy_pixels"] = r.glossy;
  }
  if (opt.write_current) commit.writeExr("normals", normals, {{"microdome.method", methodName(rep.method)}});
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary["seconds"] = rep.seconds;
  rep.summary = summary;
  commit.commit(summary);
  return rep;
}

Json evaluateSessionNormals(const Session& s, const NormalsEvaluationExtra& more) {
  const auto gtPath = s.groundTruthDir() / "normals.exr";
  if (!std::filesystem::exists(gtPath)) return nullptr;
  const cv::Mat gt = readExr(gtPath);
  const cv::Mat mask = height::readSessionMask(s);
  Json out = Json::object();
  bool any = false;
  for (const auto& [name, key] : {std::pair{"normals", ""}, std::pair{"normals_sh", "sh"}, std::pair{"normals_ps", "ps"}}) {
    if (!s.hasResult(std::string(name) + ".exr")) continue;
    const cv::Mat n = s.readResultExr(name);
    if (n.size() != gt.size() || n.type() != CV_32FC3)
      throw InputError((s.resultsDir() / (std::string(name) + ".exr")).string(), "", "normal map differs from the ground truth in size or channels");
    Json j = stats(angularError(n, gt, mask));
    if (more) j.update(more(n, gt, mask));
    if (std::string(key).empty()) {
      for (auto it = j.begin(); it != j.end(); ++it) out[it.key()] = *it;
      out["source"] = "results/normals.exr";
    } else {
      out[key] = j;
    }
    any = true;
  }
  if (!any) return nullptr;
  return out;
}

}  // namespace md::normals
