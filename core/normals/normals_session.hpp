#pragma once
// `microdome normals S [--method sh|ps]`: the session-level step. Reads the (registered) HDR images
// through md::reg::ImageSource, writes results/normals_sh.exr or results/normals_ps.exr (+
// albedo_ps.exr), copies the result to results/normals.exr (the current best normals) and appends a
// history entry "normals".
#include <functional>
#include <optional>
#include <string>

#include "core/normals/ps.hpp"
#include "core/normals/sh_normals.hpp"
#include "core/session/session.hpp"

namespace md::normals {

enum class Method { Sh, Ps };
const char* methodName(Method m);
Method parseMethod(const std::string& s);  // "sh" | "ps"; InputError otherwise

// Where the SH fit's cast-shadow visibility comes from (docs/normals-and-heights.md): the relief
// integrated from the Lambertian photometric-stereo normals of the point-light images (default;
// falls back to FromSh without enough point lights), from a first SH pass, or none (no shadows).
enum class ShShadows { None, FromPs, FromSh };
const char* shadowsName(ShShadows s);
ShShadows parseShadows(const std::string& s);  // "none" | "ps" | "sh"; InputError otherwise

struct SessionNormalsOptions {
  std::optional<Method> method;  // default: sh when the plan has SH patterns with HDR images, else ps
  ShOptions sh;
  ShShadows sh_shadows = ShShadows::FromPs;
  PsOptions ps;
  bool write_current = true;     // also write results/normals.exr
};

struct SessionNormalsReport {
  Method method = Method::Sh;
  double seconds = 0;
  Json summary = Json::object();  // what went into the history entry
};

SessionNormalsReport computeSessionNormals(Session& s, const SessionNormalsOptions& opt = {},
                                           const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

// Evaluator member "normals": angular error of results/normals.exr (and of normals_sh / normals_ps,
// when present) against ground_truth/normals.exr, over results/mask.png when present. Null when the
// session has no ground truth or no normals. `more` (optional) adds members to each map's entry:
// it receives the map, the ground truth and the mask (empty: every pixel), and the object it
// returns is merged in (the CLI adds the error by ground-truth material this way).
using NormalsEvaluationExtra = std::function<Json(const cv::Mat& normals, const cv::Mat& truth, const cv::Mat& mask)>;
Json evaluateSessionNormals(const Session& s, const NormalsEvaluationExtra& more = {});

}  // namespace md::normals
