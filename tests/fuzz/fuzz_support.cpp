#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <stdexcept>

#include "fuzz/fuzz_target.hpp"
#ifndef MICRODOME_FUZZ_BUILD
#include "fuzz/fuzz_registry.hpp"
#endif

namespace mdfuzz {

namespace {
struct Scratch {
  std::filesystem::path dir;
  Scratch() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "md_fuzz_XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    dir = tmpl;
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};
}  // namespace

const std::filesystem::path& scratch() {
  static Scratch s;
  return s.dir;
}

std::filesystem::path writeScratch(const std::string& name, std::string_view bytes) {
  const auto p = scratch() / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return p;
}

void fail(const std::string& target, const std::string& what) {
#ifdef MICRODOME_FUZZ_BUILD
  std::fprintf(stderr, "fuzz target %s: %s\n", target.c_str(), what.c_str());
  std::abort();
#else
  throw Failure{target + ": " + what};
#endif
}

#ifndef MICRODOME_FUZZ_BUILD
std::map<std::string, Entry>& targets() {
  static std::map<std::string, Entry> t;
  return t;
}

bool registerTarget(const char* name, Entry entry) {
  targets()[name] = entry;
  return true;
}
#endif

}  // namespace mdfuzz
