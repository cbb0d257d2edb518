// Every fuzz target's seed corpus (tests/fuzz/<target>/) through its entry function, in the
// ordinary build: each input is refused with an md::Error or loads; nothing else escapes.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include "fuzz/fuzz_registry.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<std::string> declaredTargets() {
  std::vector<std::string> out;
  std::stringstream in(MICRODOME_FUZZ_TARGETS);
  for (std::string t; std::getline(in, t, ',');) out.push_back(t);
  return out;
}

}  // namespace

class FuzzReplay : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzReplay, SeedCorpusIsRefusedCleanlyOrLoads) {
  const std::string name = GetParam();
  const auto it = mdfuzz::targets().find(name);
  ASSERT_NE(it, mdfuzz::targets().end()) << "no entry function registered for " << name;
  const fs::path dir = fs::path(MICRODOME_SOURCE_DIR) / "tests" / "fuzz" / name;
  ASSERT_TRUE(fs::is_directory(dir)) << "no seed corpus " << dir;
  int seeds = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream f(e.path(), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(f)), {});
    try {
      it->second(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    } catch (const mdfuzz::Failure& fail) {
      ADD_FAILURE() << e.path().filename().string() << ": " << fail.what;
    }
    ++seeds;
  }
  EXPECT_GE(seeds, 2) << "a seed corpus needs a good input and a bad one at least";
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzReplay, ::testing::ValuesIn(declaredTargets()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

TEST(FuzzReplayRegistry, EveryEntryIsDeclared) {
  const auto declared = declaredTargets();
  for (const auto& [name, entry] : mdfuzz::targets())
    EXPECT_NE(std::find(declared.begin(), declared.end(), name), declared.end()) << name << " is not in tests/fuzz/CMakeLists.txt";
}
