// `microdome fit S`: the SVBRDF fit of a session (core/svbrdf, docs/svbrdf-fit.md).
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "core/session/session.hpp"
#include "core/svbrdf/fit.hpp"
#include "core/util/error.hpp"

namespace md::cli {
namespace {

const char* kUsageText =
    "usage: microdome fit SESSION [options]\n"
    "  Fits K basis BRDFs (tabulated monotone NDF, APS shadowing), per-pixel weights and normals to\n"
    "  the session's point-light HDR images (paper Section 4.2). Writes results/svbrdf/ (bases.json,\n"
    "  weights_<k>.exr, normals.exr, fit.json, heldout.json) and results/normals.exr at the end of\n"
    "  every kept iteration; Ctrl-C leaves the last completed iteration on disk (--resume continues).\n"
    "  --k K | --k auto        number of bases (default auto: 10-fold cross-validation, K = 1..--k-max)\n"
    "  --k-max N               largest K tried by --k auto (default 6)\n"
    "  --paper                 the paper's model and protocol alone: --stray-light off --cast-shadows off\n"
    "                          --shadow-ratio-horizon 0 --normal-prior-spread 0 --normal-prior-residual 0\n"
    "                          (the defaults add them; docs/benchmarks.md; any of them can be given beside it)\n"
    "  --k-sweep paper|same    --k auto chooses K with the paper's model (default: the options below\n"
    "                          that extend it are off for the choice) or with the fit's own options\n"
    "  --k-small F             --k auto also looks for materials too small to move the global CV\n"
    "                          error: the poorly explained pixels, if at least F of the sample, get a\n"
    "                          basis when it halves their error (default 0.002; 0 = off)\n"
    "  --max-iterations N      alternating iterations (default 6; stops when the CV error rises)\n"
    "  --tile PX               tile size for streaming (default 128)\n"
    "  --threads N             worker threads (default: all cores)\n"
    "  --heldout-fraction F    lights left out of the whole fit for evaluation (default 0.1)\n"
    "  --seed S                random seed: held-out lights, folds, pixel samples (default 1)\n"
    "  --sample-pixels N       pixels in each basis update (default 30000)\n"
    "  --no-normals            keep the initial normals (no per-pixel refinement)\n"
    "  --saturation DN         observations at or above DN per second are saturated (default: from each\n"
    "                          HDR image's shortest exposure and the camera; censored, not fitted exactly)\n"
    "  --stray-light on|off|auto  model the dome's stray light; auto: when it lowers the CV error on\n"
    "                          the sample by over 1 % (default auto; docs/svbrdf-fit.md)\n"
    "  --cast-shadows on|off   leave out the LEDs the relief of the fitted normals hides from each pixel\n"
    "                          (default on)\n"
    "  --shadow-ratio F        an observation below F times its prediction is taken for a shadow and\n"
    "                          left out (default: see docs/svbrdf-fit.md; 0 = no such test)\n"
    "  --shadow-ratio-horizon D  with --cast-shadows on: that test only for the LEDs less than D degrees\n"
    "                          above the fitted relief's horizon (default 10; 0: for all LEDs)\n"
    "  --ndf mono|rgb          one NDF per basis (the paper's model, default) or one per colour channel\n"
    "  --fresnel constant|theta-d  one constant Fresnel colour per basis (the paper's model, default) or\n"
    "                          that colour times 1 + s (1 - cos theta_d), s fitted per basis\n"
    "  --normal-prior-deg D    moving a normal by D degrees from its measured start costs the pixel's\n"
    "                          whole starting misfit (default 1; 0 = no prior)\n"
    "  --normal-prior-spread F with the SH and PS maps: a pixel's prior width is at least F times the\n"
    "                          angle between the two maps there (default 3; 0: the same width everywhere)\n"
    "  --normal-prior-residual D  with the PS map alone: a pixel's prior width is at least D degrees\n"
    "                          times the PS fit's relative residual there (default 90; 0: the same width)\n"
    "  --no-ps-normals         start from the SH normals alone (default: the per-pixel weighted mean\n"
    "                          of results/normals_sh.exr and normals_ps.exr when both exist)\n"
    "  --ps-share F            with both maps: the PS normal's largest share of that mean, where its\n"
    "                          Lambertian residual is low (default 0.9; 0 = SH alone)\n"
    "  --sh-choice-margin F    with both maps: a pixel's SH normal replaces the mean where it explains\n"
    "                          the data at least the fraction F better (default 0.2; 1 = never)\n"
    "  --resume                continue an interrupted fit from its last completed iteration, with the\n"
    "                          options it was started with (fit.json; only --threads, --tile and\n"
    "                          --max-iterations may differ)\n"
    "  --quiet                 no progress on stderr\n";

int runFit(const std::vector<std::string>& argv) {
  const Args args(argv, {"no-normals", "no-ps-normals", "resume", "quiet", "paper"});
  args.allowOnly({"k", "k-max", "max-iterations", "tile", "threads", "heldout-fraction", "seed", "sample-pixels",
                  "no-normals", "no-ps-normals", "ps-share", "sh-choice-margin", "saturation", "stray-light", "ndf", "fresnel",
                  "normal-prior-deg", "normal-prior-spread", "normal-prior-residual", "k-sweep", "k-small", "cast-shadows", "shadow-ratio", "shadow-ratio-horizon", "resume", "quiet", "paper"});
  if (args.positional().size() != 1) throw UsageError("expected one session folder");
  Session s = Session::open(args.positional()[0]);
  const SessionLock lock = s.lockForWriting("fit");  // a second writer is refused (exit 4)
  // A resume starts from the options the fit was started with (fit.json); a flag that changes the
  // result is refused there (fitSession names it).
  svbrdf::FitOptions o = args.has("resume") ? svbrdf::recordedFitOptions(s) : svbrdf::FitOptions{};
  if (args.has("paper")) svbrdf::applyPaperSettings(o);  // the flags below still override it
  // Without --k, a resume keeps the recorded K (o.K); --k auto or a number replaces it.
  if (args.has("k")) {
    if (args.get("k") == "auto") {
      o.K = 0;
    } else {
      const long long kv = args.integer("k", 0);
      if (kv < 1 || kv > 16) throw UsageError("--k expects 1..16 or 'auto'");
      o.K = int(kv);
    }
  }
  o.k_max = int(args.integer("k-max", o.k_max));
  o.max_iterations = int(args.integer("max-iterations", o.max_iterations));
  o.tile_px = int(args.integer("tile", o.tile_px));
  o.threads = int(args.integer("threads", 0));
  o.heldout_fraction = args.number("heldout-fraction", o.heldout_fraction);
  const long long seed = args.integer("seed", static_cast<long long>(o.seed));
  if (seed < 0) throw UsageError("--seed must be >= 0");
  o.seed = static_cast<std::uint64_t>(seed);
  o.basis_sample_pixels = int(args.integer("sample-pixels", o.basis_sample_pixels));
  o.refine_normals = o.refine_normals && !args.has("no-normals");
  o.saturation_dn_per_s = args.number("saturation", o.saturation_dn_per_s);
  {
    const std::string stray = args.oneOf("stray-light", {"on", "off", "auto"}, o.stray_light ? "on" : o.stray_light_auto ? "auto" : "off");
    o.stray_light = stray == "on";
    o.stray_light_auto = stray == "auto";
  }
  o.cast_shadows = args.oneOf("cast-shadows", {"on", "off"}, o.cast_shadows ? "on" : "off") == "on";
  o.shadow_ratio = args.number("shadow-ratio", o.shadow_ratio);
  o.shadow_ratio_horizon_deg = args.number("shadow-ratio-horizon", o.shadow_ratio_horizon_deg);
  o.ndf_per_channel = args.oneOf("ndf", {"mono", "rgb"}, o.ndf_per_channel ? "rgb" : "mono") == "rgb";
  o.fresnel_theta_d = args.oneOf("fresnel", {"constant", "theta-d"}, o.fresnel_theta_d ? "theta-d" : "constant") == "theta-d";
  o.normal_prior_deg = args.number("normal-prior-deg", o.normal_prior_deg);
  o.normal_prior_spread = args.number("normal-prior-spread", o.normal_prior_spread);
  o.normal_prior_residual_deg = args.number("normal-prior-residual", o.normal_prior_residual_deg);
  o.k_small_share = args.number("k-small", o.k_small_share);
  o.k_sweep_paper_model = args.oneOf("k-sweep", {"paper", "same"}, o.k_sweep_paper_model ? "paper" : "same") == "paper";
  o.fuse_ps_normals = o.fuse_ps_normals && !args.has("no-ps-normals");
  o.sh_choice_margin = args.number("sh-choice-margin", o.sh_choice_margin);
  o.ps_share_max = args.number("ps-share", o.ps_share_max);
  o.resume = args.has("resume");
  try {
    o.validate();
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
  // The fit's log messages reach stderr through the CLI's own log sink (main.cpp).
  const svbrdf::FitResult r =
      svbrdf::fitSession(s, o, args.has("quiet") ? ProgressFn{} : stderrProgress("fit "), &interruptToken());
  const auto& rep = r.report;
  // A resumed fit counts the interrupted run's iterations too, and fit.json adds up its time.
  const double total = o.resume ? s.readResultJson("svbrdf/fit").value("seconds_total", rep.seconds_total) : rep.seconds_total;
  std::cerr << "fit: K = " << rep.K << ", " << rep.iterations.size() << " iterations in " << std::fixed
            << std::setprecision(1) << total << " s (";
  if (o.resume) std::cerr << rep.seconds_total << " s in this run, ";
  std::cerr << std::setprecision(2) << rep.pixel_lights_per_second / 1e6 << " M pixel-lights/s); " << rep.stopped_because << "\n";
  for (const auto& it : rep.iterations)
    std::cerr << "  iteration " << it.iteration << ": train RMSE " << std::setprecision(5) << it.train_rmse
              << ", CV RMSE " << it.cv_rmse << " (MAE " << it.cv_mae << "), held-out RMSE " << it.heldout_rmse << (it.kept ? "" : " (discarded)")
              << "\n";
  for (const auto& w : rep.warnings) std::cerr << "fit: warning: " << w << "\n";
  std::cout << (s.resultsDir() / "svbrdf").string() << "\n";
  return kOk;
}

const Registrar reg({"fit", "fit the SVBRDF (basis BRDFs, weights, normals) of a session", kUsageText, runFit});
}  // namespace
}  // namespace md::cli
