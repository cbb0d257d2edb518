// `microdome hdr S`: merges the raw exposure brackets in frames/ into one linear HDR image per light
// condition in hdr/ (docs/hdr-and-registration.md). Resumable: conditions with an HDR image are skipped.
// --deconvolve PSF.json then deconvolves them with the PSF of `microdome calibrate mtf`
// (docs/calibration.md).
#include <iostream>

#include "command.hpp"
#include "core/calibration/hdr_deconvolution.hpp"
#include "core/hdr/hdr_merge.hpp"
#include "core/session/session.hpp"

namespace md::cli {
namespace {

int runHdr(const std::vector<std::string>& argv) {
  const Args args(argv, {"strict-exposures", "no-exposure-check", "quiet"});
  args.allowOnly({"saturation", "min-signal", "gain", "read-noise", "black", "bit-depth", "exposure-tolerance",
                  "strict-exposures", "no-exposure-check", "quiet", "deconvolve", "rl-iterations", "rl-tv"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one session folder");
  if (!args.has("deconvolve") && (args.has("rl-iterations") || args.has("rl-tv")))
    throw UsageError("--rl-iterations and --rl-tv go with --deconvolve PSF.json");
  // The deconvolution's options are checked before anything is merged.
  calibration::DeconvolutionOptions deconv;
  std::string psfFile;
  if (args.has("deconvolve")) {
    psfFile = args.require("deconvolve");
    deconv.iterations = int(args.integer("rl-iterations", deconv.iterations));
    deconv.tv_weight = args.number("rl-tv", deconv.tv_weight);
    if (deconv.iterations < 1 || deconv.iterations > 1000) throw UsageError("--rl-iterations expects 1 to 1000");
    if (!(deconv.tv_weight >= 0 && deconv.tv_weight < 0.25)) throw UsageError("--rl-tv expects a number in [0, 0.25)");
    deconv.sigma_px = calibration::readPsfSigmaFile(psfFile);
  }
  Session s = Session::open(args.positional()[0]);
  const SessionLock lock = s.lockForWriting("hdr");  // a second writer is refused (exit 4)
  hdr::MergeOptions opt;
  opt.sensor = hdr::sensorFromSession(s);
  opt.sensor.bit_depth = int(args.integer("bit-depth", opt.sensor.bit_depth));
  opt.sensor.gain_e_per_dn = args.number("gain", opt.sensor.gain_e_per_dn);
  opt.sensor.read_noise_dn = args.number("read-noise", opt.sensor.read_noise_dn);
  opt.sensor.black_level_dn = args.number("black", opt.sensor.black_level_dn);
  opt.saturation_fraction = args.number("saturation", opt.saturation_fraction);
  opt.min_signal_dn = args.number("min-signal", opt.min_signal_dn);
  opt.exposure_tolerance = args.number("exposure-tolerance", opt.exposure_tolerance);
  opt.check_exposures = !args.has("no-exposure-check");
  opt.exposure_mismatch_is_error = args.has("strict-exposures");
  const auto st = hdr::mergeSessionWithStats(s, opt, args.has("quiet") ? ProgressFn{} : stderrProgress("hdr"), &interruptToken());
  std::cout << "merged " << st.merged << " condition(s), " << st.skipped_existing << " already merged, "
            << st.skipped_no_frames << " without frames; " << st.warnings.size() << " warning(s)\n";
  if (!psfFile.empty()) {
    const auto d = calibration::deconvolveSessionHdr(s, deconv, psfFile, args.has("quiet") ? ProgressFn{} : stderrProgress("deconvolve"),
                                                     &interruptToken());
    std::cout << "deconvolved " << d.deconvolved << " image(s) (PSF sigma R " << deconv.sigma_px[0] << ", G " << deconv.sigma_px[1]
              << ", B " << deconv.sigma_px[2] << " px, " << deconv.iterations << " iterations, TV " << deconv.tv_weight << "), "
              << d.already << " already deconvolved, " << d.skipped_dark << " dark left as merged\n";
  }
  return kOk;
}

const Registrar reg({"hdr", "merge raw exposure brackets (frames/) into linear HDR images (hdr/)",
                     "usage: microdome hdr SESSION [options]\n"
                     "  Noise-aware merge (inverse-variance weights from the sensor model), saturated and dark pixels\n"
                     "  excluded, dark-frame subtraction from the plan's dark condition, exposure ratios checked.\n"
                     "  The sensor model comes from session.json devices.camera; options override it:\n"
                     "  --bit-depth N          raw bit depth (12)\n"
                     "  --gain E               electrons per DN (1)\n"
                     "  --read-noise DN        read noise sigma in DN (2)\n"
                     "  --black DN             black level when there is no dark frame (0)\n"
                     "  --saturation F         raw >= F x full scale is saturated (0.98)\n"
                     "  --min-signal DN        dark-subtracted signal below this is too dark (4)\n"
                     "  --exposure-tolerance F relative tolerance of the exposure-ratio check (0.05)\n"
                     "  --strict-exposures     a declared exposure the data contradict is an error (default: warning)\n"
                     "  --no-exposure-check    skip the exposure-ratio check\n"
                     "  --deconvolve PSF.json  then deconvolve every HDR image but the dark one with the Gaussian PSF per\n"
                     "                         channel in PSF.json (the report of `calibrate mtf --json`, or a calibration\n"
                     "                         file's resolution section): Richardson-Lucy with total-variation\n"
                     "                         regularisation, in place, recorded in each image and the history\n"
                     "  --rl-iterations N      Richardson-Lucy iterations (30)\n"
                     "  --rl-tv L              total-variation weight; 0 = plain Richardson-Lucy (0.005)\n"
                     "  --quiet                no progress on stderr\n"
                     "  Exit 3: a PSF file without a PSF, or images already deconvolved with other settings.",
                     runHdr});
}  // namespace
}  // namespace md::cli
