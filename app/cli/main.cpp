// microdome: the headless CLI. Everything the studio does can be done from here.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "command.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"
#include "devices/api/device.hpp"
#include "microdome/version.hpp"

namespace {

void onSignal(int) { md::cli::interruptToken().cancel(); }

void printHelp() {
  std::cout << "microdome " << md::kVersion << " - microscale reflectance and normals (headless)\n\n"
            << "usage: microdome <command> [options]      microdome <command> --help\n\ncommands:\n";
  for (const auto& [name, c] : md::cli::commands()) {
    std::string pad(name.size() < 18 ? 18 - name.size() : 1, ' ');
    std::cout << "  " << name << pad << c.summary << "\n";
  }
  std::cout << "\nexit codes: 0 ok, 1 failure, 2 usage, 3 bad input, 4 I/O, 5 device, 130 cancelled\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  md::log::addSink([](md::log::Level l, const std::string& module, const std::string& msg) {
    std::fprintf(stderr, "%s: %s: %s\n", md::log::levelName(l), module.c_str(), msg.c_str());
  });
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    printHelp();
    return args.empty() ? md::cli::kUsage : md::cli::kOk;
  }
  if (args[0] == "--version") {
    std::cout << "microdome " << md::kVersion << "\n";
    return 0;
  }
  if (args[0] == "-v" || args[0] == "--verbose") {
    md::log::setThreshold(md::log::Level::Debug);
    args.erase(args.begin());
    if (args.empty()) {
      printHelp();
      return md::cli::kUsage;
    }
  }
  // Two-word commands ("dome set") take precedence over one-word ones.
  const auto& cmds = md::cli::commands();
  const md::cli::Command* cmd = nullptr;
  size_t used = 0;
  if (args.size() >= 2 && cmds.count(args[0] + " " + args[1])) {
    cmd = &cmds.at(args[0] + " " + args[1]);
    used = 2;
  } else if (cmds.count(args[0])) {
    cmd = &cmds.at(args[0]);
    used = 1;
  }
  if (!cmd) {
    std::string group;
    for (const auto& [name, c] : cmds)
      if (name.rfind(args[0] + " ", 0) == 0) group += "  " + name + "    " + c.summary + "\n";
    if (!group.empty()) {
      std::cerr << "microdome " << args[0] << ": choose a subcommand:\n" << group;
      return md::cli::kUsage;
    }
    std::cerr << "microdome: unknown command '" << args[0] << "' (see microdome --help)\n";
    return md::cli::kUsage;
  }
  std::vector<std::string> rest(args.begin() + static_cast<long>(used), args.end());
  for (const auto& a : rest)
    if (a == "--help" || a == "-h") {
      std::cout << cmd->usage << "\n";
      return md::cli::kOk;
    }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  try {
    return cmd->run(rest);
  } catch (const md::cli::UsageError& e) {
    std::cerr << "microdome " << cmd->name << ": " << e.what() << "\n" << cmd->usage << "\n";
    return md::cli::kUsage;
  } catch (const md::Cancelled&) {
    std::cerr << "microdome " << cmd->name << ": cancelled\n";
    return md::cli::kCancelled;
  } catch (const md::InputError& e) {
    std::cerr << "microdome " << cmd->name << ": error: " << e.what() << "\n";
    return md::cli::kBadInput;
  } catch (const md::IoError& e) {
    std::cerr << "microdome " << cmd->name << ": error: " << e.what() << "\n";
    return md::cli::kIo;
  } catch (const std::filesystem::filesystem_error& e) {
    // the file system refused a path (too long, not permitted, ...): an I/O error naming the path
    std::cerr << "microdome " << cmd->name << ": error: " << e.path1().string() << ": " << e.code().message() << "\n";
    return md::cli::kIo;
  } catch (const md::dev::DeviceFailure& e) {
    // every command's device failure: exit 5, the device, operation and reason with its kind
    std::cerr << "microdome " << cmd->name << ": device error: " << e.what() << " ["
              << md::dev::deviceErrorKindName(e.error().kind) << "]\n";
    return md::cli::kDevice;
  } catch (const std::exception& e) {
    std::cerr << "microdome " << cmd->name << ": error: " << e.what() << "\n";
    return md::cli::kFailure;
  }
}
