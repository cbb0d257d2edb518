#pragma once
// OpenEXR reading and writing (through the OpenEXR library) for linear HDR images and result maps.
// Images in memory are cv::Mat of CV_32FC1 or CV_32FC3 (channel order R, G, B, like the file;
// note that this is *not* OpenCV's usual BGR order: all of core/ uses RGB).
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace md {

struct ExrHeaderInfo {
  int width = 0;
  int height = 0;
  int channels = 0;                            // 1 (Y) or 3 (R, G, B)
  std::map<std::string, std::string> strings;  // string attributes
  std::map<std::string, double> numbers;       // float/double attributes
};

struct ExrWriteOptions {
  bool half = true;                            // HALF pixels (else FLOAT)
  std::map<std::string, std::string> strings;  // extra string attributes (e.g. "microdome.light")
  std::map<std::string, double> numbers;       // extra numeric attributes (stored as double)
  // With `half`: when the image's largest magnitude is beyond 32768, store the values divided by a
  // power of two and record it as the attribute "microdome.scale"; readExr multiplies it back, so
  // callers see the original values. Halves keep 11 significant bits at any power-of-two scale.
  bool scale_to_fit = false;
};

// Writes a CV_32FC1 (channel "Y") or CV_32FC3 (channels "R","G","B") image atomically, ZIP
// compression. Non-finite values are refused with an InputError naming the first bad pixel.
// Attribute name of the power-of-two factor that readExr applies to the stored values.
inline constexpr const char* kExrScaleAttribute = "microdome.scale";
void writeExr(const std::filesystem::path& path, const cv::Mat& image, const ExrWriteOptions& opt = {});

// Reads the header only (size, channels, attributes). Throws InputError for a corrupt or foreign file.
ExrHeaderInfo readExrHeader(const std::filesystem::path& path);

// Reads the image, or only the rows/cols of `roi` (in pixel coordinates of the data window).
// Returns CV_32FC1 or CV_32FC3. Throws InputError naming the file for truncated or corrupt data.
cv::Mat readExr(const std::filesystem::path& path, std::optional<cv::Rect> roi = std::nullopt,
                ExrHeaderInfo* header = nullptr);

}  // namespace md
