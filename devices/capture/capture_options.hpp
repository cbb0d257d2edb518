#pragma once
// The capture engine's options, declared once: name, type, default, limits and help. The CLI's
// flags and usage text, the JSON record in the journal and the history, and the studio's options
// form are all derived from this table.
#include <functional>
#include <string>
#include <vector>

#include "core/util/json_util.hpp"
#include "devices/capture/capture_engine.hpp"

namespace md::capture {

struct OptionSpec {
  enum class Type { Number, Integer, Flag };
  std::string name;  // the CLI flag without dashes and the JSON key: "max-exposures"
  Type type = Type::Number;
  double default_value = 0, minimum = 0, maximum = 0;
  std::string unit;  // "s", "ms", "us", "" (for labels)
  std::string help;  // one line
  std::function<double(const EngineOptions&)> get;
  std::function<void(EngineOptions&, double)> set;
};

const std::vector<OptionSpec>& engineOptionSpecs();
const OptionSpec* findEngineOption(const std::string& name);

// Sets one option from text (a flag from "1"/"0"); throws md::InputError naming the option and its
// limits when the value is not a number of the right type or lies outside them.
void setEngineOption(EngineOptions& o, const OptionSpec& spec, const std::string& text);

// Every option of the table: {"max-exposures": 4, ...}.
Json engineOptionsToJson(const EngineOptions& o);
// Members named in the table are read (and checked); others are refused, naming them.
EngineOptions engineOptionsFromJson(const Json& j, const std::string& where);

// "  --max-exposures N    adaptive exposure: ... (default 4, 1..12)" lines for the CLI's usage.
std::string engineOptionsUsage();

}  // namespace md::capture
