#pragma once
// A small DiLiGenT-layout capture for CLI tests: a Lambertian sphere cap (radius 0.9 of the
// half-width) on a flat floor, 40 px, 24 directional lights, 16-bit PNGs with filenames.txt,
// light_directions.txt, light_intensities.txt, mask.png and Normal_gt.png.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

namespace md::test {
namespace fs = std::filesystem;

inline void writeDiligentSphere(const fs::path& d) {
  fs::create_directories(d);
  const int N = 40;
  cv::Mat n(N, N, CV_32FC3);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const double x = (c + 0.5 - N / 2.0) / (0.45 * N), y = -(r + 0.5 - N / 2.0) / (0.45 * N);
      const double q = x * x + y * y;
      n.at<cv::Vec3f>(r, c) = q < 0.8 ? cv::Vec3f(float(x), float(y), float(std::sqrt(1 - q))) : cv::Vec3f(0, 0, 1);
    }
  std::ostringstream names, dirs, ints;
  for (int i = 0; i < 24; ++i) {
    const double th = (15.0 + 40.0 * (i % 3) / 2.0) * M_PI / 180.0, ph = 2 * M_PI * i / 24.0;
    const cv::Vec3d l(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
    cv::Mat img(N, N, CV_16UC3);
    for (int r = 0; r < N; ++r)
      for (int c = 0; c < N; ++c) {
        const cv::Vec3f v = n.at<cv::Vec3f>(r, c);
        const double s = std::max(0.0, v[0] * l[0] + v[1] * l[1] + v[2] * l[2]);
        // written in the file's BGR order: R 0.7, G 0.5, B 0.3
        img.at<cv::Vec3w>(r, c) = cv::Vec3w(cv::saturate_cast<ushort>(65535 * 0.3 * s), cv::saturate_cast<ushort>(65535 * 0.5 * s),
                                            cv::saturate_cast<ushort>(65535 * 0.7 * s));
      }
    char f[16];
    std::snprintf(f, sizeof f, "%03d.png", i + 1);
    cv::imwrite((d / f).string(), img);
    names << f << "\n";
    dirs << l[0] << " " << l[1] << " " << l[2] << "\n";
    ints << "1 1 1\n";
  }
  std::ofstream(d / "filenames.txt") << names.str();
  std::ofstream(d / "light_directions.txt") << dirs.str();
  std::ofstream(d / "light_intensities.txt") << ints.str();
  cv::imwrite((d / "mask.png").string(), cv::Mat(N, N, CV_8UC1, cv::Scalar(255)));
  cv::Mat nb(N, N, CV_16UC3);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const cv::Vec3f v = n.at<cv::Vec3f>(r, c);
      nb.at<cv::Vec3w>(r, c) = cv::Vec3w(cv::saturate_cast<ushort>(65535 * (v[2] + 1) / 2), cv::saturate_cast<ushort>(65535 * (v[1] + 1) / 2),
                                         cv::saturate_cast<ushort>(65535 * (v[0] + 1) / 2));
    }
  cv::imwrite((d / "Normal_gt.png").string(), nb);
}

}  // namespace md::test
