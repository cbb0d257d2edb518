// results/svbrdf/fit.json's `options`, as `fit --resume` reads them back (fitOptionsFromJson), checked
// as a fit would check them.
#include "core/svbrdf/fit.hpp"
#include "fuzz/fuzz_target.hpp"

MD_FUZZ_TARGET(fit_json)(const uint8_t* data, size_t size) {
  return mdfuzz::guarded("fit_json", [&] {
    const auto file = mdfuzz::writeScratch("fit.json", {reinterpret_cast<const char*>(data), size});
    const md::Json j = md::readJsonFile(file);
    const md::JsonRef root(j, "fit.json");
    root.requireObject();
    const md::svbrdf::FitOptions o = md::svbrdf::fitOptionsFromJson(root["options"].raw(), "fit.json");
    o.validate();
    (void)md::svbrdf::fitOptionsFromJson(md::svbrdf::fitOptionsToJson(o), "fit.json (written back)");
  });
}
