// An edit list (render --edit FILE) applied to a small two-basis SVBRDF.
#include "core/relight/edits.hpp"
#include "core/svbrdf/model.hpp"
#include "fuzz/fuzz_target.hpp"

MD_FUZZ_TARGET(edit_list)(const uint8_t* data, size_t size) {
  return mdfuzz::guarded("edit_list", [&] {
    const auto file = mdfuzz::writeScratch("edits/edit.json", {reinterpret_cast<const char*>(data), size});
    md::svbrdf::Svbrdf sv;
    sv.bases.resize(2);
    for (auto& b : sv.bases) {
      b.diffuse_rgb = {0.3, 0.3, 0.3};
      b.specular = 0.2;
      b.ndf.fill(1.0);
    }
    sv.weights = cv::Mat(4, 4, CV_32FC2, cv::Scalar(0.5f, 0.5f));
    sv.normals = cv::Mat(4, 4, CV_32FC3, cv::Scalar(0.0f, 0.0f, 1.0f));
    md::relight::applyEditFile(sv, file);
  });
}
