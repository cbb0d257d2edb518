// Our OpenEXR reader: the header, the whole image and a region.
#include <opencv2/core.hpp>

#include "core/image/exr_io.hpp"
#include "fuzz/fuzz_target.hpp"

MD_FUZZ_TARGET(exr)(const uint8_t* data, size_t size) {
  return mdfuzz::guarded("exr", [&] {
    const auto file = mdfuzz::writeScratch("image.exr", {reinterpret_cast<const char*>(data), size});
    const md::ExrHeaderInfo h = md::readExrHeader(file);
    (void)h;
    const cv::Mat m = md::readExr(file);
    if (m.cols >= 2 && m.rows >= 2) (void)md::readExr(file, cv::Rect(1, 1, m.cols - 1, m.rows - 1));
  });
}
