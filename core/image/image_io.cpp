#include "core/image/image_io.hpp"

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"

namespace md {
namespace fs = std::filesystem;

namespace {
// PNG, TIFF and JPEG are the formats read here, told by their first bytes. Anything else is refused
// before OpenCV sees it: imread tries every codec it was built with (DICOM's asserts on bad input).
bool isPngTiffOrJpeg(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char b[8] = {};
  in.read(reinterpret_cast<char*>(b), sizeof b);
  const auto n = in.gcount();
  const bool png = n >= 8 && b[0] == 0x89 && b[1] == 'P' && b[2] == 'N' && b[3] == 'G';
  const bool tiff = n >= 4 && ((b[0] == 'I' && b[1] == 'I' && b[2] == 42 && b[3] == 0) || (b[0] == 'M' && b[1] == 'M' && b[2] == 0 && b[3] == 42));
  const bool jpeg = n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF;
  return png || tiff || jpeg;
}
}  // namespace

cv::Mat readImageAnyDepth(const fs::path& path) {
  if (!fs::exists(path)) throw IoError(path.string(), {}, "file not found");
  if (!isPngTiffOrJpeg(path))
    throw InputError(path.string(), {}, "not a PNG, TIFF or JPEG image (corrupt, truncated or another format)");
  cv::Mat img;
  try {
    img = cv::imread(path.string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  } catch (const cv::Exception& e) {
    throw InputError(path.string(), {}, std::string("cannot decode image: ") + e.what());
  }
  if (img.empty()) throw InputError(path.string(), {}, "cannot decode image (corrupt, truncated or unknown format)");
  if (img.channels() == 3) cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
  else if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2RGB);
  return img;
}

namespace {
void writeEncoded(const fs::path& path, const cv::Mat& img, const char* ext) {
  cv::Mat bgr;  // a new buffer: never convert the caller's image in place
  if (img.channels() == 3) cv::cvtColor(img, bgr, cv::COLOR_RGB2BGR);
  else bgr = img;
  std::vector<uchar> buf;
  if (!cv::imencode(ext, bgr, buf)) throw IoError(path.string(), {}, "cannot encode image");
  writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}
}  // namespace

void writePng16(const fs::path& path, const cv::Mat& image16) {
  if (image16.depth() != CV_16U) throw InputError(path.string(), {}, "writePng16 needs a 16-bit image");
  writeEncoded(path, image16, ".png");
}

void writePng8(const fs::path& path, const cv::Mat& image8) {
  if (image8.depth() != CV_8U) throw InputError(path.string(), {}, "writePng8 needs an 8-bit image");
  writeEncoded(path, image8, ".png");
}

cv::Mat toPreview16(const cv::Mat& image, double lo, double hi) {
  cv::Mat out;
  const double scale = hi > lo ? 65535.0 / (hi - lo) : 0.0;
  image.convertTo(out, CV_16U, scale, -lo * scale);  // saturate_cast clamps
  return out;
}

}  // namespace md
