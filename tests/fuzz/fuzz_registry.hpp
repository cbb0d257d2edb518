#pragma once
// The replay build's registry of fuzz targets by name (fuzz_target.hpp).
#include <map>
#include <string>

#include "fuzz/fuzz_target.hpp"

namespace mdfuzz {
std::map<std::string, Entry>& targets();
}
