// PNG/TIFF frames: our 16-bit reader and the importer's linearising reader (header checked first).
#include <opencv2/core.hpp>

#include "core/image/image_io.hpp"
#include "core/importer/importer.hpp"
#include "fuzz/fuzz_target.hpp"

MD_FUZZ_TARGET(image_frame)(const uint8_t* data, size_t size) {
  return mdfuzz::guarded("image_frame", [&] {
    const bool tiff = size >= 2 && (data[0] == 'I' || data[0] == 'M');
    const auto file = mdfuzz::writeScratch(tiff ? "frame.tiff" : "frame.png", {reinterpret_cast<const char*>(data), size});
    std::string transfer;
    double saturated = 0;
    (void)md::importer::readLinearImage(file, false, 0.98, &transfer, &saturated);
    (void)md::readImageAnyDepth(file);
  });
}
