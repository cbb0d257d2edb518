// A capture plan (session.json's capture_plan) for a rig of up to 374 lights.
#include "core/session/capture_plan.hpp"
#include "fuzz/fuzz_target.hpp"

MD_FUZZ_TARGET(capture_plan)(const uint8_t* data, size_t size) {
  return mdfuzz::guarded("capture_plan", [&] {
    const auto file = mdfuzz::writeScratch("plan.json", {reinterpret_cast<const char*>(data), size});
    const md::Json j = md::readJsonFile(file);
    const md::CapturePlan p = md::CapturePlan::fromJson(md::JsonRef(j, "plan.json"), 374);
    (void)md::CapturePlan::fromJson(md::JsonRef(p.toJson(), "plan.json (written back)"), 374);
  });
}
