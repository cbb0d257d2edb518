// `microdome fit S`: the SVBRDF fit of a session (core/svbrdf, docs/svbrdf-fit.md).
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "core/session/session.hpp"
#include "core/svbrdf/fit.hpp"
#include "core/svbrdf/fit_options.hpp"
#include "core/util/error.hpp"

namespace md::cli {
namespace {

std::string usageText() {
  return "usage: microdome fit SESSION [options]\n"
         "  Fits K basis BRDFs (tabulated monotone NDF, APS shadowing), per-pixel weights and normals to\n"
         "  the session's point-light HDR images (paper Section 4.2). Writes results/svbrdf/ (bases.json,\n"
         "  weights_<k>.exr, normals.exr, fit.json, heldout.json) and results/normals.exr at the end of\n"
         "  every kept iteration; Ctrl-C leaves the last completed iteration on disk (--resume continues).\n"
         "  --paper                 the paper's model and protocol alone: --stray-light off --cast-shadows off\n"
         "                          --shadow-ratio-horizon 0 --normal-prior-spread 0 --normal-prior-residual 0\n"
         "                          (the defaults add them; any of them can be given beside it)\n" +
         svbrdf::fitOptionsHelp() + "  --quiet                 no progress on stderr\n";
}

int runFit(const std::vector<std::string>& argv) {
  // The flags are the fit's option table's (core/svbrdf/fit_options.hpp) and two of the command's own.
  svbrdf::FitCliNames names = svbrdf::fitCliNames();
  names.value_less.insert(names.value_less.end(), {"quiet", "paper"});
  names.known.insert(names.known.end(), {"quiet", "paper"});
  const Args args(argv, names.value_less);
  args.allowOnly(names.known);
  if (args.positional().size() != 1) throw UsageError("expected one session folder");
  Session s = Session::open(args.positional()[0]);
  const SessionLock lock = s.lockForWriting("fit");  // a second writer is refused (exit 4)
  // A resume starts from the options the fit was started with (fit.json); a flag that changes the
  // result is refused there (fitSession names it). Without --k, a resume keeps the recorded K.
  svbrdf::FitOptions o = args.has("resume") ? svbrdf::recordedFitOptions(s) : svbrdf::FitOptions{};
  if (args.has("paper")) svbrdf::applyPaperSettings(o);  // the flags below still override it
  try {
    svbrdf::setFitOptionsFromCli(
        o, [&](const std::string& f) { return args.has(f); }, [&](const std::string& f) { return args.get(f); });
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

const Registrar reg({"fit", "fit the SVBRDF (basis BRDFs, weights, normals) of a session", usageText(), runFit});
}  // namespace
}  // namespace md::cli
