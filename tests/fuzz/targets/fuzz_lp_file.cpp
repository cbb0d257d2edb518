// An RTI .lp light file (import).
#include "core/importer/importer.hpp"
#include "fuzz/fuzz_target.hpp"

MD_FUZZ_TARGET(lp_file)(const uint8_t* data, size_t size) {
  return mdfuzz::guarded("lp_file", [&] {
    const auto file = mdfuzz::writeScratch("lp/capture.lp", {reinterpret_cast<const char*>(data), size});
    (void)md::importer::readLpFile(file, size % 2 == 1);
  });
}
