#include "devices/capture/capture_options.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/util/error.hpp"

namespace md::capture {

namespace {
using T = OptionSpec::Type;

template <class M>
OptionSpec number(std::string name, T type, double def, double lo, double hi, std::string unit, std::string help, M member) {
  OptionSpec s;
  s.name = std::move(name);
  s.type = type;
  s.default_value = def;
  s.minimum = lo;
  s.maximum = hi;
  s.unit = std::move(unit);
  s.help = std::move(help);
  s.get = [member](const EngineOptions& o) { return double(member(const_cast<EngineOptions&>(o))); };
  s.set = [member, type](EngineOptions& o, double v) {
    auto& ref = member(o);
    using R = std::remove_reference_t<decltype(ref)>;
    if constexpr (std::is_same_v<R, bool>) ref = v != 0;
    else if constexpr (std::is_integral_v<R>) ref = R(std::llround(v));
    else ref = R(v);
    (void)type;
  };
  return s;
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

const std::vector<OptionSpec>& engineOptionSpecs() {
  static const std::vector<OptionSpec> specs = [] {
    const EngineOptions d;
    std::vector<OptionSpec> v;
    OptionSpec fixed = number("fixed-exposures", T::Flag, 0, 0, 1, "", "take the plan's brackets as they are (no adaptive exposure)",
                              [](EngineOptions& o) -> bool& { return o.exposure.enabled; });
    fixed.get = [](const EngineOptions& o) { return o.exposure.enabled ? 0.0 : 1.0; };
    fixed.set = [](EngineOptions& o, double x) { o.exposure.enabled = x == 0; };
    v.push_back(fixed);
    v.push_back(number("max-exposures", T::Integer, d.exposure.max_exposures, 1, 12, "", "adaptive exposure: exposures per condition at most",
                       [](EngineOptions& o) -> int& { return o.exposure.max_exposures; }));
    v.push_back(number("target-snr", T::Number, d.exposure.target_snr, 1, 1000, "", "adaptive exposure: the SNR the dim lit parts reach",
                       [](EngineOptions& o) -> double& { return o.exposure.target_snr; }));
    v.push_back(number("dark-quantile", T::Number, d.exposure.dark_quantile, 0.001, 0.5, "", "adaptive exposure: the quantile of the lit pixels that is 'dim'",
                       [](EngineOptions& o) -> double& { return o.exposure.dark_quantile; }));
    v.push_back(number("headroom", T::Number, d.exposure.headroom, 0.2, 0.99, "", "adaptive exposure: the brightest pixel's share of full scale in the shortest",
                       [](EngineOptions& o) -> double& { return o.exposure.headroom; }));
    v.push_back(number("step-ratio", T::Number, d.exposure.step_ratio, 1.5, 64, "", "adaptive exposure: neighbouring exposures differ by at most this",
                       [](EngineOptions& o) -> double& { return o.exposure.step_ratio; }));
    v.push_back(number("max-exposure-us", T::Number, d.exposure.max_exposure_us, 1, 6e7, "us", "adaptive exposure: never longer",
                       [](EngineOptions& o) -> double& { return o.exposure.max_exposure_us; }));
    v.push_back(number("max-previews", T::Integer, d.exposure.max_previews, 1, 20, "", "adaptive exposure: metering frames per condition at most",
                       [](EngineOptions& o) -> int& { return o.exposure.max_previews; }));
    v.push_back(number("focus-planes", T::Integer, d.focus.max_planes, 0, 9, "",
                       "tall samples: each lit condition at up to N Z planes an all-on focus stack says the sample needs, each pixel from its in-focus plane (0: off)",
                       [](EngineOptions& o) -> int& { return o.focus.max_planes; }));
    v.push_back(number("focus-range-um", T::Number, d.focus.range_um, 1, 5000, "um", "tall samples: the all-on focus stack spans the start Z +- this",
                       [](EngineOptions& o) -> double& { return o.focus.range_um; }));
    v.push_back(number("depth-of-field-um", T::Number, d.focus.depth_of_field_um, 0, 10000, "um",
                       "tall samples: the rig's depth of field; planes lie at most this far apart (0: the simulated scene's, else 50)",
                       [](EngineOptions& o) -> double& { return o.focus.depth_of_field_um; }));
    v.push_back(number("dome-settle-ms", T::Number, d.dome_settle_ms, 0, 60000, "ms", "extra wait after the dome confirms, before the exposure",
                       [](EngineOptions& o) -> double& { return o.dome_settle_ms; }));
    v.push_back(number("merge-queue", T::Integer, d.merge_queue, 1, 64, "", "conditions waiting for the HDR merge at most (then the camera waits)",
                       [](EngineOptions& o) -> int& { return o.merge_queue; }));
    v.push_back(number("reconnect-timeout-s", T::Number, d.faults.reconnect_timeout_s, 0, 86400, "s", "a lost camera is reopened for this long, then the capture pauses",
                       [](EngineOptions& o) -> double& { return o.faults.reconnect_timeout_s; }));
    v.push_back(number("dome-retries", T::Integer, d.faults.dome_retries, 0, 100, "", "a dome NAK or timeout is retried this often, then the capture pauses",
                       [](EngineOptions& o) -> int& { return o.faults.dome_retries; }));
    v.push_back(number("retry-interval-s", T::Number, d.faults.retry_interval_s, 0.01, 3600, "s", "a paused capture retries the fault this often",
                       [](EngineOptions& o) -> double& { return o.faults.retry_interval_s; }));
    v.push_back(number("fault-wait-s", T::Number, d.faults.fault_wait_s, -1, 1e6, "s", "a paused capture retries for this long, then stops resumably (-1: forever)",
                       [](EngineOptions& o) -> double& { return o.faults.fault_wait_s; }));
    return v;
  }();
  return specs;
}

const OptionSpec* findEngineOption(const std::string& name) {
  for (const auto& s : engineOptionSpecs())
    if (s.name == name) return &s;
  return nullptr;
}

void setEngineOption(EngineOptions& o, const OptionSpec& spec, const std::string& text) {
  double v = 1.0;
  if (spec.type != T::Flag || !text.empty()) {
    char* end = nullptr;
    v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v))
      throw InputError("capture options", spec.name, "expects a number, got '" + text + "'");
  }
  if (spec.type == T::Integer && v != std::round(v))
    throw InputError("capture options", spec.name, "expects a whole number, got '" + text + "'");
  if (v < spec.minimum || v > spec.maximum)
    throw InputError("capture options", spec.name, "must be " + fmt(spec.minimum) + " .. " + fmt(spec.maximum) + ", got " + fmt(v));
  spec.set(o, v);
}

Json engineOptionsToJson(const EngineOptions& o) {
  Json j = Json::object();
  for (const auto& s : engineOptionSpecs()) {
    const double v = s.get(o);
    if (s.type == T::Flag) j[s.name] = v != 0;
    else if (s.type == T::Integer) j[s.name] = static_cast<long long>(std::llround(v));
    else j[s.name] = v;
  }
  return j;
}

EngineOptions engineOptionsFromJson(const Json& j, const std::string& where) {
  EngineOptions o;
  if (!j.is_object()) throw InputError(where, {}, "capture options must be a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const OptionSpec* s = findEngineOption(it.key());
    if (!s) throw InputError(where, it.key(), "no such capture option");
    if (s->type == T::Flag) {
      if (!it->is_boolean()) throw InputError(where, it.key(), "must be true or false");
      s->set(o, it->get<bool>() ? 1.0 : 0.0);
    } else {
      if (!it->is_number()) throw InputError(where, it.key(), "must be a number");
      setEngineOption(o, *s, fmt(it->get<double>()));
    }
  }
  return o;
}

std::string engineOptionsUsage() {
  std::ostringstream out;
  for (const auto& s : engineOptionSpecs()) {
    std::string flag = "  --" + s.name + (s.type == T::Flag ? "" : s.type == T::Integer ? " N" : " X");
    if (flag.size() < 24) flag.resize(24, ' ');
    else flag += " ";
    out << flag << s.help;
    if (s.type != T::Flag) out << " (default " << fmt(s.default_value) << (s.unit.empty() ? "" : " " + s.unit) << "; " << fmt(s.minimum) << " .. " << fmt(s.maximum) << ")";
    out << "\n";
  }
  return out.str();
}

}  // namespace md::capture
