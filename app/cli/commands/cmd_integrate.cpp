// `microdome integrate S [--method dct|bni] [--from ground-truth]`: heights from normals
// (results/height_um.exr + results/height_preview.png). Also the "height" evaluator.
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "core/height/height_session.hpp"
#include "core/image/exr_io.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"
#include "evaluate_registry.hpp"

namespace md::cli {
namespace {

int runIntegrate(const std::vector<std::string>& argv) {
  const Args args(argv, {"no-mask", "quiet"});
  args.allowOnly({"method", "from", "no-mask", "quiet", "bni-k", "bni-iterations", "cg-iterations"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one session folder");
  Session s = Session::open(args.positional()[0]);
  const SessionLock lock = s.lockForWriting("integrate");  // a second writer is refused (exit 4)
  height::SessionIntegrateOptions o;
  o.method = height::parseMethod(args.get("method", "dct"));
  const std::string from = args.get("from", "results");
  if (from == "ground-truth") o.from_ground_truth = true;
  else if (from != "results") throw UsageError("--from expects results or ground-truth");
  o.use_mask = !args.has("no-mask");
  o.tuning.bni_k = args.number("bni-k", o.tuning.bni_k);
  o.tuning.bni_iterations = int(args.integer("bni-iterations", o.tuning.bni_iterations));
  o.tuning.cg_iterations = int(args.integer("cg-iterations", o.tuning.cg_iterations));
  const auto rep = height::integrateSession(s, o, args.has("quiet") ? ProgressFn{} : stderrProgress("integrate"),
                                            &interruptToken());
  std::cout << "heights (" << height::methodName(o.method) << ", from " << (o.from_ground_truth ? "ground truth" : "results")
            << ") in " << std::fixed << std::setprecision(2) << rep.seconds << " s: relief " << rep.relief_um
            << " um -> results/height_um.exr, results/height_preview.png\n";
  if (o.method == height::Method::Bni)
    std::cout << "  " << rep.iterations << " re-weighting rounds, " << rep.cg_iterations << " CG iterations\n";
  if (rep.bad_normals > 0) std::cout << "  " << rep.bad_normals << " unusable normals integrated as flat\n";
  return kOk;
}

const Registrar reg({"integrate", "integrate normals to a height field in um",
                     "usage: microdome integrate SESSION [--method dct|bni] [--from results|ground-truth]\n"
                     "  dct (default): exact least-squares (Neumann) integration by a fast Poisson solver.\n"
                     "  bni: bilateral normal integration, keeps depth discontinuities (slower).\n"
                     "  Integrates results/normals.exr (or ground_truth/normals.exr with --from ground-truth)\n"
                     "  inside results/mask.png when present; writes results/height_um.exr (um) and a 16-bit\n"
                     "  preview results/height_preview.png (min..max of the relief).\n"
                     "  --no-mask             ignore results/mask.png\n"
                     "  --bni-k K             bni: sigmoid sharpness, 1/px^2 (10)\n"
                     "  --bni-iterations N    bni: re-weighting rounds (20)\n"
                     "  --cg-iterations N     bni: CG iterations per round (3)\n"
                     "  --quiet               no progress on stderr",
                     runIntegrate});

const EvaluatorRegistrar evalReg({"height", 31, [](const Session& s, const Args&) -> Json {
  const auto gtPath = s.groundTruthDir() / "height_um.exr";
  if (!s.hasResult("height_um.exr") || !std::filesystem::exists(gtPath)) return nullptr;
  const cv::Mat h = s.readResultExr("height_um");
  const cv::Mat gt = readExr(gtPath);
  if (h.size() != gt.size() || h.channels() != 1 || gt.channels() != 1)
    throw InputError(gtPath.string(), "", "height maps differ in size or channels");
  const cv::Mat mask = height::readSessionMask(s);
  const auto e = height::heightError(h, gt, mask);
  Json j{{"rms_um", e.rms_um},        {"relief_um", e.relief_um}, {"rms_percent", e.rms_percent},
         {"offset_um", e.offset_um},  {"pixels", e.pixels},       {"target_percent", 1.0}};
  // Which normals were integrated (the last "integrate" history entry); a field of the wrong type
  // is named by its file and JSON pointer.
  const JsonRef hist = JsonRef(s.document(), (s.dir() / "session.json").string())["history"];
  for (size_t i = hist.size(); i-- > 0;)
    if (hist[i]["step"].str() == "integrate") {
      j["source"] = hist[i]["parameters"].strOr("source", "");
      j["method"] = hist[i]["parameters"].strOr("method", "");
      break;
    }
  return j;
}});

}  // namespace
}  // namespace md::cli
