// The rig as session.json and calibrated rig files carry it (Rig::fromJson).
#include "core/rig/rig.hpp"
#include "fuzz/fuzz_target.hpp"

MD_FUZZ_TARGET(rig_json)(const uint8_t* data, size_t size) {
  return mdfuzz::guarded("rig_json", [&] {
    const auto file = mdfuzz::writeScratch("rig.json", {reinterpret_cast<const char*>(data), size});
    const md::Json j = md::readJsonFile(file);
    const md::Rig rig = md::Rig::fromJson(md::JsonRef(j, "rig.json"));
    (void)md::Rig::fromJson(md::JsonRef(rig.toJson(), "rig.json (written back)"));
  });
}
