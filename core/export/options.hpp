#pragma once
// The export options, declared once: `microdome export` parses its flags from this table and the
// studio's Export dialog builds its fields from it (name, type, default, limits, the formats that
// use each option, help).
#include <string>
#include <vector>

#include "core/export/export.hpp"

namespace md::exporting {

struct OptionDecl {
  enum class Type { Choice, Integer, Number };
  std::string name;  // the CLI flag without "--" and the dialog field's key
  Type type = Type::Integer;
  std::string default_value;
  double min = 0, max = 0;           // Integer, Number
  std::vector<std::string> choices;  // Choice
  std::vector<Format> formats;       // the formats that use it (empty: every format)
  std::string label;                 // a short label for a dialog field
  std::string help;                  // one line for --help and tooltips
  bool required = false;             // must be given (for the formats that use it)
};

// Every option but the output path, "format" first.
const std::vector<OptionDecl>& optionDecls();
const OptionDecl& optionDecl(const std::string& name);  // InputError for an unknown name
bool optionApplies(const OptionDecl& d, Format f);
// Sets option `name` from its text. InputError naming "--name" with the expected type or limits.
void setOption(ExportOptions& o, const std::string& name, const std::string& value);
// The option's current value as text (the form setOption reads).
std::string optionValue(const ExportOptions& o, const std::string& name);
// Checks every option against its limits (InputError naming the first one that is out of them).
void validateOptions(const ExportOptions& o);
// The options' part of `microdome export --help`, generated from the table.
std::string optionsHelp();

}  // namespace md::exporting
