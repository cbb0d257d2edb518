#include "core/svbrdf/fit_options.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include "core/util/error.hpp"
#include "core/util/translatable.hpp"

namespace md::svbrdf {

namespace {
using T = FitOptionDecl::Type;
constexpr double kMaxFitThreads = 256;  // each thread holds its own tile buffers
constexpr double kMaxSeed = 9007199254740992.0;  // 2^53: fit.json stores numbers as doubles

std::string numberText(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// The option's name as an error names it: its flag where it has one, else its record's member.
std::string optionName(const FitOptionDecl& d) { return d.cli.empty() ? d.json : "--" + d.cli; }

std::string limitsText(const FitOptionDecl& d) {
  if (d.max >= 1e300) return (d.open_min ? "> " : ">= ") + numberText(d.min);
  return (d.type == T::Integer ? numberText(d.min) + ".." + numberText(d.max)
                               : (d.open_min ? "(" : "[") + numberText(d.min) + ", " + numberText(d.max) + (d.open_max ? ")" : "]"));
}

bool withinLimits(const FitOptionDecl& d, double v) {
  if (!std::isfinite(v) || v < d.min || (d.open_min && v == d.min)) return false;
  return d.open_max ? v < d.max : v <= d.max;
}

std::string joined(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

// Parses `text` as the row's value; throws InputError(where, field, ...) when it is not one.
double parseNumber(const FitOptionDecl& d, const std::string& text, const std::string& where, const std::string& field) {
  double v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  const auto r = std::from_chars(b, e, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != e)
    throw InputError(where, field, "expects " + std::string(d.type == T::Integer ? "an integer" : "a number") + ", found '" + text + "'");
  if (d.type == T::Integer && v != std::floor(v)) throw InputError(where, field, "expects an integer, found '" + text + "'");
  if (!withinLimits(d, v)) throw InputError(where, field, "must be " + limitsText(d) + ", found " + text);
  return v;
}

// Row builders. Numbers and integers go through double (exact for every value the limits allow).
template <class M>
FitOptionDecl numeric(T type, std::string cli, std::string json, M FitOptions::*m, double lo, double hi, std::string help) {
  FitOptionDecl d;
  d.cli = std::move(cli);
  d.json = std::move(json);
  d.type = type;
  d.min = lo;
  d.max = hi;
  d.help = std::move(help);
  d.placeholder = type == T::Integer ? "N" : "F";
  d.get = [m, type](const FitOptions& o) {
    return type == T::Integer ? std::to_string(static_cast<long long>(o.*m)) : numberText(static_cast<double>(o.*m));
  };
  // the text reaches `set` checked (checkedValue): a number within the limits
  d.set = [m](FitOptions& o, const std::string& t) { o.*m = static_cast<M>(std::stod(t)); };
  return d;
}

FitOptionDecl integer(std::string cli, std::string json, int FitOptions::*m, double lo, double hi, std::string help) {
  return numeric(T::Integer, std::move(cli), std::move(json), m, lo, hi, std::move(help));
}
FitOptionDecl number(std::string cli, std::string json, double FitOptions::*m, double lo, double hi, std::string help) {
  return numeric(T::Number, std::move(cli), std::move(json), m, lo, hi, std::move(help));
}

FitOptionDecl flag(std::string cli, std::string json, bool FitOptions::*m, std::string help) {
  FitOptionDecl d;
  d.cli = std::move(cli);
  d.json = std::move(json);
  d.type = T::Flag;
  d.choices = {"on", "off"};
  d.help = std::move(help);
  d.get = [m](const FitOptions& o) { return std::string(o.*m ? "on" : "off"); };
  d.set = [m](FitOptions& o, const std::string& v) { o.*m = v == "on"; };
  return d;
}

// A choice of two spellings for a bool member: choices[0] = false, choices[1] = true.
FitOptionDecl boolChoice(std::string cli, std::string json, bool FitOptions::*m, std::vector<std::string> cliChoices,
                         std::vector<std::string> jsonChoices, std::string help) {
  FitOptionDecl d;
  d.cli = std::move(cli);
  d.json = std::move(json);
  d.type = T::Choice;
  d.choices = std::move(cliChoices);
  d.json_choices = std::move(jsonChoices);
  d.help = std::move(help);
  const std::string on = d.choices[1], off = d.choices[0];
  d.get = [m, on, off](const FitOptions& o) { return o.*m ? on : off; };
  d.set = [m, on](FitOptions& o, const std::string& v) { o.*m = v == on; };
  return d;
}

FitOptionDecl& inDialog(FitOptionDecl& d, const char* group, const char* label, std::string unit = {}) {
  d.group = group;
  d.label = label;
  d.unit = std::move(unit);
  return d;
}

std::vector<FitOptionDecl> makeDecls() {
  std::vector<FitOptionDecl> v;
  auto add = [&](FitOptionDecl d) -> FitOptionDecl& {
    v.push_back(std::move(d));
    return v.back();
  };
  {
    FitOptionDecl& d = add(integer("k", "K", &FitOptions::K, 1, 16,
                                   QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                                     "number of bases; auto: the smallest K whose 10-fold cross-validation error is "
                                                     "within 3 % of the best, plus a basis for a small material")));
    d.special = "auto";
    d.placeholder = "K|auto";
    d.get = [](const FitOptions& o) { return o.K == 0 ? std::string("auto") : std::to_string(o.K); };
    d.set = [](FitOptions& o, const std::string& t) { o.K = t == "auto" ? 0 : std::stoi(t); };
    inDialog(d, QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Bases"), QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Number of bases"));
  }
  inDialog(add(integer("k-max", "k_max", &FitOptions::k_max, 1, 16,
                       QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "largest K tried by --k auto"))),
           "Bases", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Largest K tried"));
  add(number("", "k_auto_tolerance", &FitOptions::k_auto_tolerance, 0, 1, "--k auto: the tolerance on the CV error"));
  add(boolChoice("", "k_auto_metric", &FitOptions::k_auto_mae, {"cv_rmse", "cv_mae"}, {"cv_rmse", "cv_mae"},
                 "--k auto compares CV mean absolute errors or RMSEs"));
  add(boolChoice("k-sweep", "k_sweep", &FitOptions::k_sweep_paper_model, {"same", "paper"}, {"same-as-fit", "paper-model"},
                 "--k auto chooses K with the paper's model (the extensions below are off for the choice) or with the fit's own "
                 "options"));
  inDialog(add(number("k-small", "k_small/share", &FitOptions::k_small_share, 0, 0.5,
                      QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                        "--k auto also looks for materials too small to move the global CV error: the poorly "
                                        "explained pixels, if at least this share of the sample, get a basis when it halves "
                                        "their error (0 = off)"))),
           "Bases", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Small materials from"))
      .open_max = true;
  add(number("", "k_small/factor", &FitOptions::k_small_factor, 1, 1e300, "small materials: relative error factor")).open_min = true;
  {
    FitOptionDecl& d = add(number("", "k_small/gain", &FitOptions::k_small_gain, 0, 1, "small materials: the error reduction required"));
    d.open_min = d.open_max = true;
  }
  inDialog(add(integer("max-iterations", "max_iterations", &FitOptions::max_iterations, 1, 1000,
                       QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                         "alternating iterations at most (the fit stops earlier when the CV error rises)"))),
           "Bases", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Iterations at most"));
  add(integer("tile", "tile_px", &FitOptions::tile_px, 8, 4096, "tile size for streaming, pixels"));
  {
    FitOptionDecl& d = add(integer("threads", "", &FitOptions::threads, 0, kMaxFitThreads, "worker threads (0 = all cores)"));
    (void)d;
  }
  {
    FitOptionDecl& d = inDialog(add(number("heldout-fraction", "heldout_fraction", &FitOptions::heldout_fraction, 0, 0.5,
                                           QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                                             "lights left out of the whole fit, for the held-out error figures"))),
                                QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Evaluation"),
                                QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Held-out lights"), "%");
    d.open_max = true;
  }
  {
    FitOptionDecl d;
    d.cli = "seed";
    d.json = "seed";
    d.type = T::Integer;
    d.min = 0;
    d.max = kMaxSeed;
    d.placeholder = "S";
    d.help = QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "random seed: held-out lights, folds, pixel samples");
    d.get = [](const FitOptions& o) { return std::to_string(o.seed); };
    d.set = [](FitOptions& o, const std::string& t) { o.seed = static_cast<std::uint64_t>(std::stod(t)); };
    inDialog(add(std::move(d)), "Evaluation", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Random seed"));
  }
  add(integer("", "cv_folds", &FitOptions::cv_folds, 2, 1000, "cross-validation folds"));
  add(integer("sample-pixels", "basis_sample_pixels", &FitOptions::basis_sample_pixels, 16, 1e9, "pixels in each basis update"));
  add(integer("", "cv_sample_pixels", &FitOptions::cv_sample_pixels, 1, 1e9, "pixels of the CV error"));
  {
    FitOptionDecl& d = inDialog(add(flag("", "refine_normals", &FitOptions::refine_normals,
                                         QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "refine the normals per pixel"))),
                                QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Normals"),
                                QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Refine the normals per pixel"));
    d.negation = "no-normals";
    d.negation_help = "keep the initial normals (no per-pixel refinement)";
  }
  add(integer("", "normal_iterations", &FitOptions::normal_iterations, 0, 1000, "Levenberg-Marquardt steps per pixel and iteration"));
  inDialog(add(number("normal-prior-deg", "normal_prior_deg", &FitOptions::normal_prior_deg, 0, 90,
                      QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                        "moving a normal this many degrees from its measured start costs the pixel's whole "
                                        "starting misfit (0 = no prior)"))),
           "Normals", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Prior width"), "°")
      .placeholder = "D";
  inDialog(add(number("normal-prior-spread", "normal_prior_spread", &FitOptions::normal_prior_spread, 0, 1e300,
                      QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                        "with the SH and PS maps: a pixel's prior width is at least this factor times the angle "
                                        "between the two maps there (0: the same width everywhere)"))),
           "Normals", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Prior spread (two maps)"));
  inDialog(add(number("normal-prior-residual", "normal_prior_residual_deg", &FitOptions::normal_prior_residual_deg, 0, 1e300,
                      QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                        "with the PS map alone: a pixel's prior width is at least this many degrees times the PS "
                                        "fit's relative residual there (0: the same width)"))),
           "Normals", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Prior from the PS residual"), "°")
      .placeholder = "D";
  {
    FitOptionDecl& d = inDialog(add(flag("", "fuse_ps_normals", &FitOptions::fuse_ps_normals,
                                         QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                                           "start from the per-pixel weighted mean of results/normals_sh.exr and "
                                                           "normals_ps.exr when both exist (off: the SH normals alone)"))),
                                "Normals", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Start from the SH and PS normals"));
    d.negation = "no-ps-normals";
    d.negation_help =
        "start from the SH normals alone (default: the per-pixel weighted mean of results/normals_sh.exr and normals_ps.exr "
        "when both exist)";
  }
  inDialog(add(number("sh-choice-margin", "sh_choice_margin", &FitOptions::sh_choice_margin, 0, 1,
                      QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                        "with both maps: a pixel's SH normal replaces the mean where it explains the data at "
                                        "least this fraction better (1 = never)"))),
           "Normals", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "SH choice margin"));
  add(number("", "ps_residual/0", &FitOptions::ps_residual_full, 0, 1e300, "the PS residual up to which PS has its full share"));
  add(number("", "ps_residual/1", &FitOptions::ps_residual_none, 0, 1e300, "the PS residual from which PS has no share"));
  inDialog(add(number("ps-share", "ps_share_max", &FitOptions::ps_share_max, 0, 1,
                      QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                        "with both maps: the PS normal's largest share of the mean, where its Lambertian "
                                        "residual is low (0 = SH alone)"))),
           "Normals", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "PS share at most"));
  add(number("", "observation_noise_rel", &FitOptions::observation_noise_rel, 0, 1, "relative noise of one observation")).open_max = true;
  inDialog(add(number("shadow-ratio", "shadow_ratio", &FitOptions::shadow_ratio, 0, 1,
                      QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                        "an observation below this fraction of its prediction is taken for a shadow and left out "
                                        "(0 = no such test)"))),
           QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Model"), QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Shadow ratio"))
      .open_max = true;
  inDialog(add(flag("cast-shadows", "cast_shadows", &FitOptions::cast_shadows,
                    QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "leave out the LEDs the relief of the fitted normals hides from each pixel"))),
           "Model", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Cast shadows"));
  add(number("", "cast_shadow_tol_um", &FitOptions::cast_shadow_tol_um, 0, 1e300, "cast shadows: height tolerance, um"));
  inDialog(add(number("shadow-ratio-horizon", "shadow_ratio_horizon_deg", &FitOptions::shadow_ratio_horizon_deg, 0, 45,
                      QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                        "with --cast-shadows on: the shadow-ratio test only for the LEDs less than this many "
                                        "degrees above the fitted relief's horizon (0: for all LEDs)"))),
           "Model", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Ratio test near the horizon"), "°")
      .placeholder = "D";
  add(number("", "noise_floor", &FitOptions::noise_floor, 0, 1e300, "DN/s below which observations are no shadow evidence"));
  add(number("saturation", "saturation_dn_per_s", &FitOptions::saturation_dn_per_s, 0, 1e300,
             "observations at or above this many DN per second are saturated (0: from each HDR image's shortest exposure and "
             "the camera; censored, not fitted exactly)"))
      .placeholder = "DN";
  add(flag("", "censor_saturated", &FitOptions::censor_saturated, "saturated observations are lower bounds"));
  add(number("", "min_light_spread_deg", &FitOptions::min_light_spread_deg, 0, 180, "the lights' least spread, degrees"));
  {
    FitOptionDecl d;
    d.cli = "stray-light";
    d.json = "stray_light_mode";
    d.type = T::Choice;
    d.choices = {"auto", "on", "off"};
    d.json_choices = d.choices;
    d.choice_labels = {QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "automatic (where it lowers the error)"),
                       QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "on"), QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "off")};
    d.help = QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                               "model the dome's stray light; auto: when it lowers the CV error on the sample by over 1 %");
    d.get = [](const FitOptions& o) { return std::string(o.stray_light ? "on" : o.stray_light_auto ? "auto" : "off"); };
    d.set = [](FitOptions& o, const std::string& t) {
      o.stray_light = t == "on";
      o.stray_light_auto = t == "auto";
    };
    inDialog(add(std::move(d)), "Model", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Stray light"));
  }
  inDialog(add(boolChoice("ndf", "ndf", &FitOptions::ndf_per_channel, {"mono", "rgb"}, {"monochrome", "per-channel"},
                          QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                            "one NDF per basis (the paper's model) or one per colour channel"))),
           "Model", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "NDF"))
      .choice_labels = {QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "one per basis (the paper)"),
                        QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "one per colour channel")};
  inDialog(add(boolChoice("fresnel", "fresnel", &FitOptions::fresnel_theta_d, {"constant", "theta-d"}, {"constant", "linear-in-cos-theta-d"},
                          QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl",
                                            "one constant Fresnel colour per basis (the paper's model) or that colour times "
                                            "1 + s (1 - cos theta_d), s fitted per basis"))),
           "Model", QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "Fresnel"))
      .choice_labels = {QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "one colour per basis (the paper)"),
                        QT_TRANSLATE_NOOP("md::svbrdf::FitOptionDecl", "rising with the angle between light and half vector")};
  {
    auto onlyWithStray = [](const FitOptions& o) { return o.stray_light; };
    add(number("", "stray_light/zenith", &FitOptions::stray_zenith, 0, 1, "stray light at the zenith, fraction")).open_max = true;
    v.back().recorded_if = onlyWithStray;
    add(number("", "stray_light/grazing", &FitOptions::stray_grazing, 0, 1, "stray light at grazing angles, fraction")).open_max = true;
    v.back().recorded_if = onlyWithStray;
  }
  {
    FitOptionDecl& d = add(flag("resume", "resume", &FitOptions::resume,
                                "continue an interrupted fit from its last completed iteration, with the options it was started "
                                "with (fit.json; only --threads, --tile and --max-iterations may differ)"));
    d.value_less = true;
  }
  return v;
}

// The text `raw` checked as a value of row d (InputError(where, field, ...) otherwise), in the form
// d.set reads.
std::string checkedValue(const FitOptionDecl& d, const std::string& raw, const std::string& where, const std::string& field) {
  if (!d.special.empty() && raw == d.special) return raw;
  switch (d.type) {
    case T::Integer:
    case T::Number:
      parseNumber(d, raw, where, field);
      return raw;
    case T::Flag:
      if (raw == "on" || raw == "off") return raw;
      throw InputError(where, field, "expects on or off, found '" + raw + "'");
    case T::Choice:
      for (const auto& c : d.choices)
        if (raw == c) return raw;
      throw InputError(where, field, "expects " + joined(d.choices, " or ") + ", found '" + raw + "'");
  }
  return raw;
}

// The members of a '/'-separated path below `j`: nullptr where one is missing; InputError where a
// member on the way is not an object or an array.
const Json* findPath(const Json& j, const std::string& path, const std::string& where) {
  const Json* cur = &j;
  std::string done = "options";
  std::istringstream parts(path);
  for (std::string key; std::getline(parts, key, '/');) {
    if (cur->is_array()) {
      const size_t i = std::stoul(key);
      if (i >= cur->size()) throw InputError(where, done, "expected " + std::to_string(i + 1) + " or more values, found " + cur->dump());
      cur = &(*cur)[i];
    } else if (cur->is_object()) {
      const auto it = cur->find(key);
      if (it == cur->end()) return nullptr;
      cur = &*it;
    } else {
      throw InputError(where, done, "expected an object or an array, found " + cur->dump());
    }
    done += "/" + key;
  }
  return cur;
}

}  // namespace

const std::vector<FitOptionDecl>& fitOptionDecls() {
  static const std::vector<FitOptionDecl> d = makeDecls();
  return d;
}

const FitOptionDecl* fitOptionByCli(const std::string& cli) {
  for (const auto& d : fitOptionDecls())
    if (!cli.empty() && (d.cli == cli || d.negation == cli)) return &d;
  return nullptr;
}

const FitOptionDecl* fitOptionByJson(const std::string& json) {
  for (const auto& d : fitOptionDecls())
    if (!json.empty() && d.json == json) return &d;
  return nullptr;
}

void setFitOptionFromCli(FitOptions& o, const std::string& cli, const std::string& value) {
  const FitOptionDecl* d = fitOptionByCli(cli);
  if (!d) throw InputError("", "--" + cli, "is not an option of the fit");
  if (!d->negation.empty() && cli == d->negation) {
    d->set(o, "off");
    return;
  }
  if (d->value_less) {
    d->set(o, "on");
    return;
  }
  d->set(o, checkedValue(*d, value, "", "--" + cli));
}

void setFitOptionText(FitOptions& o, const FitOptionDecl& d, const std::string& text, const std::string& where) {
  d.set(o, checkedValue(d, text, where, optionName(d)));
}

FitCliNames fitCliNames() {
  FitCliNames n;
  for (const auto& d : fitOptionDecls()) {
    if (!d.negation.empty()) {
      n.known.push_back(d.negation);
      n.value_less.push_back(d.negation);
    }
    if (d.cli.empty()) continue;
    n.known.push_back(d.cli);
    if (d.value_less) n.value_less.push_back(d.cli);
  }
  return n;
}

void setFitOptionsFromCli(FitOptions& o, const std::function<bool(const std::string&)>& given,
                          const std::function<std::string(const std::string&)>& value) {
  for (const auto& d : fitOptionDecls()) {
    if (!d.negation.empty() && given(d.negation)) setFitOptionFromCli(o, d.negation, "");
    if (!d.cli.empty() && given(d.cli)) setFitOptionFromCli(o, d.cli, value(d.cli));
  }
}

Json fitOptionsToJson(const FitOptions& o) {
  Json j = Json::object();
  for (const auto& d : fitOptionDecls()) {
    if (d.json.empty() || (d.recorded_if && !d.recorded_if(o))) continue;
    const std::string t = d.get(o);
    Json& v = j[Json::json_pointer("/" + d.json)];  // makes the objects and arrays on the way
    if (!d.special.empty() && t == d.special) {
      v = t;
      continue;
    }
    switch (d.type) {
      case T::Integer: v = std::stoll(t); break;
      case T::Number: v = std::stod(t); break;
      case T::Flag: v = t == "on"; break;
      case T::Choice:
        for (size_t i = 0; i < d.choices.size(); ++i)
          if (d.choices[i] == t) v = d.json_choices.empty() ? t : d.json_choices[i];
        break;
    }
  }
  return j;
}

FitOptions fitOptionsFromJson(const Json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "options", "expected an object");
  FitOptions o;
  for (const auto& d : fitOptionDecls()) {
    if (d.json.empty()) continue;
    const Json* v = findPath(j, d.json, where);
    if (!v) continue;  // a record of an older version: the default
    const std::string field = "options/" + d.json;
    std::string text;
    if (!d.special.empty() && v->is_string() && v->get<std::string>() == d.special) {
      text = d.special;
    } else {
      switch (d.type) {
        case T::Integer:
        case T::Number:
          if (!v->is_number()) throw InputError(where, field, "expected a number, found " + v->dump());
          text = numberText(v->get<double>());
          break;
        case T::Flag:
          if (!v->is_boolean()) throw InputError(where, field, "expected true or false, found " + v->dump());
          text = v->get<bool>() ? "on" : "off";
          break;
        case T::Choice: {
          const auto& names = d.json_choices.empty() ? d.choices : d.json_choices;
          for (size_t i = 0; i < names.size(); ++i)
            if (v->is_string() && v->get<std::string>() == names[i]) text = d.choices[i];
          if (text.empty()) throw InputError(where, field, "expected one of " + joined(names, ", ") + ", found " + v->dump());
          break;
        }
      }
    }
    d.set(o, checkedValue(d, text, where, field));
  }
  try {
    o.validate();
  } catch (const InputError& e) {
    throw InputError(where, "options", e.what());
  }
  return o;
}

void validateFitOptions(const FitOptions& o) {
  for (const auto& d : fitOptionDecls()) {
    if (d.type != T::Integer && d.type != T::Number) continue;
    const std::string t = d.get(o);
    if (!d.special.empty() && t == d.special) continue;
    if (!withinLimits(d, std::stod(t))) throw InputError("fit options", optionName(d), "must be " + limitsText(d) + ", found " + t);
  }
  auto bad = [](const std::string& f, const std::string& why) { throw InputError("fit options", f, why); };
  if (!(o.ps_residual_none > o.ps_residual_full)) bad("ps_residual", "the residual of no PS share must exceed that of its full share");
  if (!(o.stray_auto_margin >= 0 && o.stray_auto_margin < 0.5)) bad("stray_auto_margin", "must be in [0, 0.5)");
}

std::string fitOptionsHelp() {
  std::string out;
  for (const auto& d : fitOptionDecls()) {
    if (d.cli.empty() && d.negation.empty()) continue;
    std::string flag;
    if (!d.negation.empty()) {
      flag = "--" + d.negation;
    } else if (d.value_less) {
      flag = "--" + d.cli;
    } else if (d.type == T::Choice || d.type == T::Flag) {
      flag = "--" + d.cli + " " + joined(d.choices, "|");
    } else {
      flag = "--" + d.cli + " " + d.placeholder;
    }
    std::string help = d.help;
    if (!d.negation.empty()) help = d.negation_help;
    if (!d.value_less && d.negation.empty()) {
      FitOptions def;
      help += " (default " + d.get(def) + ")";
    }
    // wrap the help at 100 columns, continuation lines under the help's column
    const size_t col = 26;
    std::string line = "  " + flag;
    if (line.size() + 1 < col) {
      line += std::string(col - line.size(), ' ');
    } else {
      line += "\n" + std::string(col, ' ');
    }
    size_t width = col;
    std::istringstream words(help);
    bool first = true;
    for (std::string w; words >> w;) {
      if (!first && width + 1 + w.size() > 100) {
        line += "\n" + std::string(col, ' ');
        width = col;
      } else if (!first) {
        line += ' ';
        ++width;
      }
      line += w;
      width += w.size();
      first = false;
    }
    out += line + "\n";
  }
  return out;
}

}  // namespace md::svbrdf
