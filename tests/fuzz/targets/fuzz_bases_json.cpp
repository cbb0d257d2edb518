// results/svbrdf/bases.json (svbrdf::basesFromJson), and the edit lists applied to such bases.
#include "core/svbrdf/model.hpp"
#include "fuzz/fuzz_target.hpp"

MD_FUZZ_TARGET(bases_json)(const uint8_t* data, size_t size) {
  return mdfuzz::guarded("bases_json", [&] {
    const auto file = mdfuzz::writeScratch("bases.json", {reinterpret_cast<const char*>(data), size});
    const md::Json j = md::readJsonFile(file);
    const auto bases = md::svbrdf::basesFromJson(md::JsonRef(j, "bases.json"));
    (void)md::svbrdf::basesFromJson(md::JsonRef(md::svbrdf::basesToJson(bases), "bases.json (written back)"));
  });
}
