#pragma once
// The fit's options, declared once: one row per option of svbrdf::FitOptions with its CLI flag,
// its member in fit.json's `options` record, its type, limits, default (the FitOptions{} value),
// the studio dialog's group and label, and one line of help. `microdome fit` parses its flags and
// prints its option help from this table, fitOptionsToJson / fitOptionsFromJson write and read the
// record through it, and the studio's FitOptionsDialog builds its fields and keeps its settings
// from it.
#include <functional>
#include <string>
#include <vector>

#include "core/svbrdf/fit.hpp"

namespace md::svbrdf {

struct FitOptionDecl {
  enum class Type { Integer, Number, Flag, Choice };
  std::string cli;   // the flag without "--" ("" = not on the command line)
  std::string json;  // the member of fit.json's options, '/'-separated below it ("" = not recorded)
  Type type = Type::Number;
  double min = 0, max = 0;             // Integer, Number (inclusive unless open_max)
  bool open_min = false, open_max = false;  // the limit itself is not allowed
  std::vector<std::string> choices;    // Choice: the CLI's spellings (also the value text)
  std::vector<std::string> json_choices;  // Choice: fit.json's spellings, in the same order
  std::vector<std::string> choice_labels; // Choice: the dialog's words for them, in the same order
  std::string special;                 // Integer: a word the CLI and JSON also accept ("auto" for K = 0)
  std::string negation;                // Flag: a value-less CLI flag that sets it off ("no-normals")
  std::string negation_help;           // Flag: that flag's line in --help
  bool value_less = false;             // Flag: `--cli` alone sets it on (no value)
  std::string group;                   // the dialog's group ("" = not in the dialog)
  std::string label;                   // the dialog's label
  std::string unit;                    // shown after the value ("°", "%": the dialog shows 100 x)
  std::string help;                    // one line for --help and tooltips
  std::string placeholder;             // the value's name in --help ("N", "F", "D", ...)
  // Recorded only where this holds (the stray model's parameters, only where the model is on).
  std::function<bool(const FitOptions&)> recorded_if;
  std::function<std::string(const FitOptions&)> get;     // the value as text (the CLI's form)
  std::function<void(FitOptions&, const std::string&)> set;  // from text; InputError naming the option
};

// Every row, in the order of --help and the dialog.
const std::vector<FitOptionDecl>& fitOptionDecls();
// The row of a CLI flag or a JSON member name; nullptr when there is none.
const FitOptionDecl* fitOptionByCli(const std::string& cli);
const FitOptionDecl* fitOptionByJson(const std::string& json);

// The table's command-line names: every flag (`known`) and those that take no value (`value_less`:
// the negations and the value-less flags). A command adds its own beside them.
struct FitCliNames {
  std::vector<std::string> known, value_less;
};
FitCliNames fitCliNames();
// Sets every option whose flag `given(flag)` says was given, from `value(flag)`'s text.
void setFitOptionsFromCli(FitOptions& o, const std::function<bool(const std::string&)>& given,
                          const std::function<std::string(const std::string&)>& value);

// Sets the option of CLI flag `cli` from its text ("" for a value-less flag).
// InputError naming "--cli" with what it expects.
void setFitOptionFromCli(FitOptions& o, const std::string& cli, const std::string& value);
// Sets row d's option from its text (the CLI's form) after the row's checks; InputError(where,
// the option's name, ...) when the text is not one of its values.
void setFitOptionText(FitOptions& o, const FitOptionDecl& d, const std::string& text, const std::string& where = {});
// The options part of `microdome fit --help`, generated from the table.
std::string fitOptionsHelp();
// Checks every option against its row's limits, then the rules between options (InputError naming
// the first option out of them). FitOptions::validate calls it.
void validateFitOptions(const FitOptions& o);

}  // namespace md::svbrdf
