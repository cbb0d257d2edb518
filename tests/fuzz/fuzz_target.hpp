#pragma once
// One fuzz target: an entry function fed arbitrary bytes. Built two ways (tests/fuzz/CMakeLists.txt):
//  - MICRODOME_FUZZ (clang, -fsanitize=fuzzer,address): the entry is the target's
//    LLVMFuzzerTestOneInput, one executable per target (scripts/fuzz runs them);
//  - the ordinary build: every entry registers itself by name, and test_fuzz_replay runs each
//    target's seed corpus (tests/fuzz/<target>/) through it.
// A loader may refuse its input only with an md::Error (InputError, IoError: the file, field and
// reason) or, for a path the file system refuses, a filesystem_error naming it; any other exception
// is a bug and is reported like a crash (mdfuzz::fail).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace mdfuzz {

using Entry = int (*)(const uint8_t* data, size_t size);

// A scratch folder of this process (removed at exit), for loaders that read files.
const std::filesystem::path& scratch();
// Writes `bytes` to scratch()/name and returns the path.
std::filesystem::path writeScratch(const std::string& name, std::string_view bytes);

// An unexpected outcome: aborts under libFuzzer (a crash it records), throws Failure in the replay.
[[noreturn]] void fail(const std::string& target, const std::string& what);

struct Failure {
  std::string what;
};

// Runs `body` and sorts its outcome: md::Error is a refusal (fine), anything else fails.
template <class F>
int guarded(const char* target, F&& body);

#ifndef MICRODOME_FUZZ_BUILD
bool registerTarget(const char* name, Entry entry);
#endif

}  // namespace mdfuzz

#include "core/util/error.hpp"

namespace mdfuzz {
template <class F>
int guarded(const char* target, F&& body) {
  try {
    body();
  } catch (const md::Error&) {
    // refused with a named reason: what a loader should do with bad input
  } catch (const std::filesystem::filesystem_error&) {
    // a path the file system refuses (a component too long): named with its path, and exit 4 in the CLI
  } catch (const Failure&) {
    throw;
  } catch (const std::exception& e) {
    fail(target, std::string("an exception that is not an md::Error escaped: ") + e.what());
  } catch (...) {
    fail(target, "an exception of unknown type escaped");
  }
  return 0;
}
}  // namespace mdfuzz

#ifdef MICRODOME_FUZZ_BUILD
#define MD_FUZZ_TARGET(name)                                                                   \
  static int mdFuzzEntry_##name(const uint8_t* data, size_t size);                             \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {                    \
    return mdFuzzEntry_##name(data, size);                                                     \
  }                                                                                            \
  static int mdFuzzEntry_##name
#else
#define MD_FUZZ_TARGET(name)                                                                   \
  static int mdFuzzEntry_##name(const uint8_t* data, size_t size);                             \
  [[maybe_unused]] static const bool mdFuzzRegistered_##name =                                 \
      mdfuzz::registerTarget(#name, mdFuzzEntry_##name);                                       \
  static int mdFuzzEntry_##name
#endif
