#pragma once
// The CLI's subcommand registry. Each subcommand lives in commands/cmd_<name>.cpp and registers
// itself with a static `md::cli::Registrar`. Exit codes (docs/cli.md):
//   0 success · 1 failure · 2 usage error · 3 bad input data · 4 I/O error (disk, permissions)
//   5 device error · 130 cancelled (Ctrl-C)
#include <functional>
#include <stdexcept>

#include "core/util/progress.hpp"
#include <map>
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

namespace md::cli {

enum Exit : int { kOk = 0, kFailure = 1, kUsage = 2, kBadInput = 3, kIo = 4, kDevice = 5, kCancelled = 130 };

struct Command {
  std::string name;     // "simulate", or "dome set" for a two-word command
  std::string summary;  // one line for `microdome --help`
  std::string usage;    // full help text for `microdome <name> --help`
  std::function<int(const std::vector<std::string>& args)> run;  // args after the command name
};

void registerCommand(Command c);
const std::map<std::string, Command>& commands();

struct Registrar {
  explicit Registrar(Command c) { registerCommand(std::move(c)); }
};

// A small option parser: --key value, --key=value, --flag; positional arguments kept in order.
class Args {
public:
  // `flags` are options that take no value.
  Args(const std::vector<std::string>& args, const std::vector<std::string>& flags = {});
  bool has(const std::string& key) const;
  std::string get(const std::string& key, const std::string& fallback = "") const;
  std::string require(const std::string& key) const;  // throws UsageError
  double number(const std::string& key, double fallback) const;
  long long integer(const std::string& key, long long fallback) const;
  // The value of --key, which must be one of `choices` (UsageError "--key expects a or b" otherwise).
  std::string oneOf(const std::string& key, const std::vector<std::string>& choices, const std::string& fallback) const;
  const std::vector<std::string>& positional() const { return positional_; }
  // Throws UsageError if an option not in `known` was given.
  void allowOnly(const std::vector<std::string>& known) const;
  // The value of --key as a pixel rectangle X,Y,W,H (X, Y >= 0; W, H >= min_size), or `fallback`
  // when it was not given. UsageError "--key expects X,Y,W,H ..." otherwise.
  cv::Rect rect(const std::string& key, const cv::Rect& fallback = {}, int min_size = 1) const;

private:
  std::map<std::string, std::string> opts_;
  std::vector<std::string> positional_;
};

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The token that Ctrl-C (SIGINT/SIGTERM) sets; long commands poll it.
md::CancelToken& interruptToken();

}  // namespace md::cli
