#pragma once
// The live view's display conversion: one raw camera frame (md::dev::Frame, any PixelFormat) to
// an 8-bit picture for the screen, with a histogram per channel, the share of clipped pixels and
// two focus measures of a region. Pure and thread-safe; the live view runs it on a worker thread.
//
// The display is linear: code * 255 / max code, rounded (what the camera measured, so exposure and
// clipping can be judged). When the frame is drawn smaller than its size, it is decimated first by
// an integer step (ConvertOptions::display_width/height), so the work follows the screen's pixels,
// not the sensor's:
//   - mono and RGB formats: every step-th sample of every step-th row;
//   - Bayer formats at step >= 2: one 2x2 cell per displayed pixel (R, mean of the two G, B),
//     without demosaicing; at step 1 the mosaic is scaled to 8 bits and demosaiced by OpenCV
//     (bilinear, cv::cvtColor on 8-bit samples, which is several times faster than on 16-bit).
// A pixel is clipped when one of the samples it is made from is at the format's maximum code (or
// above it). The focus measures are computed on the grey of the region at the sensor's
// resolution (Bayer: one grey value per 2x2 cell), whatever the display step.
//
// Header-only (inline), so that `microdome bench` (the CLI links core and devices only) can time
// the same code the widget runs. Depends on OpenCV core and imgproc and devices/api/frame.hpp.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/util/error.hpp"
#include "devices/api/frame.hpp"

namespace md::widgets {

struct ConvertOptions {
  // The size, in device pixels, at which the whole frame is drawn; the frame is decimated by the
  // largest integer step that keeps the picture at least this large. 0 = full resolution.
  int display_width = 0;
  int display_height = 0;
  // Paints clipped pixels in kClippedColour (they are counted either way).
  bool clipped_overlay = false;
  // Computes the focus measures (Tenengrad and variance of the Laplacian) of focus_roi.
  bool focus = true;
  // Frame pixels; an empty rectangle means the central quarter (half the width and half the
  // height, centred). Clipped to the frame.
  cv::Rect focus_roi;
};

struct FocusMeasures {
  double tenengrad = 0.0;           // mean of |Sobel gradient|^2 (3x3) of the grey in [0, 1]
  double laplacian_variance = 0.0;  // variance of the 3x3 Laplacian of the grey in [0, 1]
};

struct LiveImage {
  // The picture, CV_8UC4 with bytes B, G, R, 255 (QImage::Format_RGB32 on little-endian machines).
  cv::Mat bgra;
  int step = 1;  // frame pixels per picture pixel, in x and y
  int frame_width = 0;
  int frame_height = 0;
  md::dev::PixelFormat format = md::dev::PixelFormat::Mono8;
  // Histogram channels: 1 (mono: histogram[0]) or 3 (histogram[0..2] = R, G, B).
  int channels = 1;
  // Per channel, 256 bins of the displayed 8-bit value; each picture pixel counts once per channel,
  // so every channel's bins sum to sampled_pixels.
  std::array<std::array<std::uint64_t, 256>, 3> histogram{};
  std::uint64_t sampled_pixels = 0;  // picture pixels (bgra.rows * bgra.cols)
  std::uint64_t clipped_pixels = 0;  // picture pixels made from a sample at the maximum code
  double clipped_fraction = 0.0;     // clipped_pixels / sampled_pixels
  FocusMeasures focus;
  cv::Rect focus_roi;  // the region measured (frame pixels); empty when not measured

  bool empty() const { return bgra.empty(); }
};

class LiveFrameConverter {
public:
  // B, G, R of the clipped-pixel overlay (magenta).
  static constexpr std::array<std::uint8_t, 3> kClippedColour{255, 0, 255};

  // Throws md::InputError for an empty frame or data whose type does not match the format
  // (e.g. Mono12 in an 8-bit matrix).
  static LiveImage convert(const md::dev::Frame& frame, const ConvertOptions& options = {});

  // The decimation step convert() uses for a frame of this size.
  static int decimationStep(int frame_width, int frame_height, const ConvertOptions& options);

  // The region convert() measures: options.focus_roi clipped to the frame, or the central quarter.
  static cv::Rect focusRegion(int frame_width, int frame_height, const cv::Rect& requested);

  // The focus measures of `roi` (frame pixels, clipped to the frame; regions under 3x3 grey
  // pixels give zeros). Same checks as convert().
  static FocusMeasures focusMeasures(const md::dev::Frame& frame, const cv::Rect& roi);

  // The 8-bit display value of each code of a format with `bits` significant bits:
  // round(min(code, max) * 255 / max), with max = 2^bits - 1. 65536 entries.
  static const std::vector<std::uint8_t>& displayTable(int bits);
};

// ------------------------------------------------------------------------------------------------
// Implementation.

namespace live_detail {

inline int expectedType(md::dev::PixelFormat f) {
  using md::dev::PixelFormat;
  const bool eight = md::dev::pixelFormatBits(f) == 8;
  if (f == PixelFormat::RGB8 || f == PixelFormat::RGB12) return eight ? CV_8UC3 : CV_16UC3;
  return eight ? CV_8UC1 : CV_16UC1;
}

inline void checkFrame(const md::dev::Frame& frame) {
  const std::string fmt = md::dev::pixelFormatName(frame.format);
  if (frame.data.empty()) throw md::InputError("live view", fmt, "empty frame");
  if (frame.data.type() != expectedType(frame.format))
    throw md::InputError("live view", fmt, "the frame's sample type does not match its pixel format");
  if (frame.data.dims != 2) throw md::InputError("live view", fmt, "the frame is not a 2-D image");
}

// Where R, the two G and B sit in a 2x2 Bayer cell (index = 2 * row + col).
struct BayerCell {
  int r, g1, g2, b;
};
inline BayerCell bayerCell(md::dev::PixelFormat f) {
  const std::string n = md::dev::pixelFormatName(f);
  const std::string tile = n.substr(5, 2);
  if (tile == "RG") return {0, 1, 2, 3};
  if (tile == "GR") return {1, 0, 3, 2};
  if (tile == "GB") return {2, 0, 3, 1};
  return {3, 1, 2, 0};  // BG
}

// cv::cvtColor code from a PFNC Bayer pattern to BGRA (OpenCV names the tile starting at (1, 1)).
inline int bayerToBgraCode(md::dev::PixelFormat f) {
  const std::string n = md::dev::pixelFormatName(f);
  const std::string tile = n.substr(5, 2);
  if (tile == "RG") return cv::COLOR_BayerBG2BGRA;
  if (tile == "GR") return cv::COLOR_BayerGB2BGRA;
  if (tile == "GB") return cv::COLOR_BayerGR2BGRA;
  return cv::COLOR_BayerRG2BGRA;
}

struct Accumulator {
  std::array<std::array<std::uint64_t, 256>, 3> histogram{};
  std::uint64_t clipped = 0;
};

// Runs body(row_begin, row_end, accumulator) over the rows in parallel stripes and merges the
// stripes' histograms and clipped counts into `total`.
template <class Body>
void forRows(int rows, Accumulator& total, const Body& body) {
  std::mutex m;
  const double stripes = std::max(1.0, std::min(16.0, rows / 32.0));
  cv::parallel_for_(
      cv::Range(0, rows),
      [&](const cv::Range& range) {
        Accumulator local;
        body(range.start, range.end, local);
        std::lock_guard lock(m);
        for (size_t c = 0; c < 3; ++c)
          for (size_t i = 0; i < 256; ++i) total.histogram[c][i] += local.histogram[c][i];
        total.clipped += local.clipped;
      },
      stripes);
}

inline void putPixel(std::uint8_t* dst, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  dst[0] = b;
  dst[1] = g;
  dst[2] = r;
  dst[3] = 255;
}

inline void putClipped(std::uint8_t* dst) {
  dst[0] = LiveFrameConverter::kClippedColour[0];
  dst[1] = LiveFrameConverter::kClippedColour[1];
  dst[2] = LiveFrameConverter::kClippedColour[2];
  dst[3] = 255;
}

template <class T>
void convertMono(const cv::Mat& src, int step, std::uint32_t max_code, const std::uint8_t* lut, bool overlay,
                 cv::Mat& out, Accumulator& acc) {
  forRows(out.rows, acc, [&](int y0, int y1, Accumulator& a) {
    auto& h = a.histogram[0];
    for (int y = y0; y < y1; ++y) {
      const T* s = src.ptr<T>(y * step);
      std::uint8_t* d = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < out.cols; ++x, s += step, d += 4) {
        const std::uint32_t v = *s;
        const std::uint8_t g = lut[v];
        ++h[g];
        if (v >= max_code) {
          ++a.clipped;
          if (overlay) {
            putClipped(d);
            continue;
          }
        }
        putPixel(d, g, g, g);
      }
    }
  });
}

template <class T>
void convertRgb(const cv::Mat& src, int step, std::uint32_t max_code, const std::uint8_t* lut, bool overlay,
                cv::Mat& out, Accumulator& acc) {
  forRows(out.rows, acc, [&](int y0, int y1, Accumulator& a) {
    for (int y = y0; y < y1; ++y) {
      const T* s = src.ptr<T>(y * step);
      std::uint8_t* d = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < out.cols; ++x, s += 3 * step, d += 4) {
        const std::uint32_t r = s[0], g = s[1], b = s[2];
        const std::uint8_t dr = lut[r], dg = lut[g], db = lut[b];
        ++a.histogram[0][dr];
        ++a.histogram[1][dg];
        ++a.histogram[2][db];
        if (r >= max_code || g >= max_code || b >= max_code) {
          ++a.clipped;
          if (overlay) {
            putClipped(d);
            continue;
          }
        }
        putPixel(d, dr, dg, db);
      }
    }
  });
}

// One picture pixel per 2x2 cell at (step * y, step * x) rounded down to even coordinates.
template <class T>
void convertBayerCells(const cv::Mat& src, int step, BayerCell cell, std::uint32_t max_code, const std::uint8_t* lut,
                       bool overlay, cv::Mat& out, Accumulator& acc) {
  forRows(out.rows, acc, [&](int y0, int y1, Accumulator& a) {
    for (int y = y0; y < y1; ++y) {
      const int sy = (y * step) & ~1;
      const T* row[2] = {src.ptr<T>(sy), src.ptr<T>(sy + 1)};
      std::uint8_t* d = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < out.cols; ++x, d += 4) {
        const int sx = (x * step) & ~1;
        const std::uint32_t q[4] = {row[0][sx], row[0][sx + 1], row[1][sx], row[1][sx + 1]};
        const std::uint32_t r = q[cell.r], b = q[cell.b];
        const std::uint32_t g1 = q[cell.g1], g2 = q[cell.g2];
        const std::uint32_t g = (std::min(g1, max_code) + std::min(g2, max_code) + 1) / 2;
        const std::uint8_t dr = lut[r], dg = lut[g], db = lut[b];
        ++a.histogram[0][dr];
        ++a.histogram[1][dg];
        ++a.histogram[2][db];
        if (r >= max_code || g1 >= max_code || g2 >= max_code || b >= max_code) {
          ++a.clipped;
          if (overlay) {
            putClipped(d);
            continue;
          }
        }
        putPixel(d, dr, dg, db);
      }
    }
  });
}

// Step 1: the whole mosaic scaled to 8 bits, demosaiced by OpenCV, then counted and overlaid.
inline void convertBayerFull(const cv::Mat& src, md::dev::PixelFormat format, std::uint32_t max_code, bool overlay,
                             cv::Mat& out, Accumulator& acc) {
  cv::Mat mosaic8;
  if (src.depth() == CV_8U) mosaic8 = src;
  else src.convertTo(mosaic8, CV_8U, 255.0 / static_cast<double>(max_code));  // same rounding as the table
  cv::cvtColor(mosaic8, out, bayerToBgraCode(format));
  const bool eight = src.depth() == CV_8U;
  forRows(out.rows, acc, [&](int y0, int y1, Accumulator& a) {
    for (int y = y0; y < y1; ++y) {
      std::uint8_t* d = out.ptr<std::uint8_t>(y);
      const std::uint8_t* s8 = eight ? src.ptr<std::uint8_t>(y) : nullptr;
      const std::uint16_t* s16 = eight ? nullptr : src.ptr<std::uint16_t>(y);
      for (int x = 0; x < out.cols; ++x, d += 4) {
        ++a.histogram[0][d[2]];
        ++a.histogram[1][d[1]];
        ++a.histogram[2][d[0]];
        const std::uint32_t v = eight ? s8[x] : s16[x];
        if (v >= max_code) {
          ++a.clipped;
          if (overlay) putClipped(d);
        }
      }
    }
  });
}

}  // namespace live_detail

inline const std::vector<std::uint8_t>& LiveFrameConverter::displayTable(int bits) {
  auto make = [](int b) {
    std::vector<std::uint8_t> t(65536);
    const double max = static_cast<double>((1u << b) - 1u);
    for (std::size_t c = 0; c < t.size(); ++c)
      t[c] = static_cast<std::uint8_t>(std::lround(std::min(static_cast<double>(c), max) * 255.0 / max));
    return t;
  };
  static const std::vector<std::uint8_t> t8 = make(8), t12 = make(12), t16 = make(16);
  if (bits <= 8) return t8;
  if (bits <= 12) return t12;
  return t16;
}

inline int LiveFrameConverter::decimationStep(int frame_width, int frame_height, const ConvertOptions& o) {
  if (o.display_width <= 0 || o.display_height <= 0 || frame_width <= 0 || frame_height <= 0) return 1;
  const int sx = frame_width / o.display_width;
  const int sy = frame_height / o.display_height;
  return std::max(1, std::min(sx, sy));
}

inline cv::Rect LiveFrameConverter::focusRegion(int w, int h, const cv::Rect& requested) {
  const cv::Rect frame(0, 0, std::max(0, w), std::max(0, h));
  if (requested.area() > 0) return requested & frame;
  return cv::Rect(w / 4, h / 4, w / 2, h / 2) & frame;
}

inline FocusMeasures LiveFrameConverter::focusMeasures(const md::dev::Frame& frame, const cv::Rect& requested) {
  live_detail::checkFrame(frame);
  cv::Rect roi = requested & cv::Rect(0, 0, frame.width(), frame.height());
  const double scale = 1.0 / md::dev::pixelFormatMaxCode(frame.format);
  cv::Mat grey;
  if (md::dev::pixelFormatIsBayer(frame.format)) {
    roi.x &= ~1;
    roi.y &= ~1;
    roi.width &= ~1;
    roi.height &= ~1;
    if (roi.width < 6 || roi.height < 6) return {};
    cv::Mat f;
    frame.data(roi).convertTo(f, CV_32F, scale);
    cv::resize(f, grey, cv::Size(roi.width / 2, roi.height / 2), 0, 0, cv::INTER_AREA);  // 2x2 cell means
  } else {
    if (roi.width < 3 || roi.height < 3) return {};
    if (frame.data.channels() == 3) {
      cv::Mat g;
      cv::cvtColor(frame.data(roi), g, cv::COLOR_RGB2GRAY);
      g.convertTo(grey, CV_32F, scale);
    } else {
      frame.data(roi).convertTo(grey, CV_32F, scale);
    }
  }
  cv::Mat gx, gy, lap;
  cv::Sobel(grey, gx, CV_32F, 1, 0, 3);
  cv::Sobel(grey, gy, CV_32F, 0, 1, 3);
  cv::Laplacian(grey, lap, CV_32F, 1);
  const double n = static_cast<double>(grey.total());
  FocusMeasures m;
  m.tenengrad = (cv::norm(gx, cv::NORM_L2SQR) + cv::norm(gy, cv::NORM_L2SQR)) / n;
  cv::Scalar mean, sd;
  cv::meanStdDev(lap, mean, sd);
  m.laplacian_variance = sd[0] * sd[0];
  return m;
}

inline LiveImage LiveFrameConverter::convert(const md::dev::Frame& frame, const ConvertOptions& o) {
  using namespace live_detail;
  checkFrame(frame);
  const md::dev::PixelFormat f = frame.format;
  const cv::Mat& src = frame.data;
  LiveImage out;
  out.format = f;
  out.frame_width = src.cols;
  out.frame_height = src.rows;
  out.step = decimationStep(src.cols, src.rows, o);
  const bool bayer = md::dev::pixelFormatIsBayer(f);
  if (bayer && (src.cols < 2 || src.rows < 2)) throw md::InputError("live view", md::dev::pixelFormatName(f), "a Bayer frame needs at least 2x2 pixels");
  out.channels = md::dev::pixelFormatIsColor(f) ? 3 : 1;
  const auto max_code = static_cast<std::uint32_t>(md::dev::pixelFormatMaxCode(f));
  const std::uint8_t* lut = displayTable(md::dev::pixelFormatBits(f)).data();
  const bool eight = src.depth() == CV_8U;
  Accumulator acc;
  if (bayer && out.step == 1) {
    convertBayerFull(src, f, max_code, o.clipped_overlay, out.bgra, acc);
  } else {
    out.bgra.create(src.rows / out.step, src.cols / out.step, CV_8UC4);
    if (bayer) {
      const BayerCell cell = bayerCell(f);
      if (eight) convertBayerCells<std::uint8_t>(src, out.step, cell, max_code, lut, o.clipped_overlay, out.bgra, acc);
      else convertBayerCells<std::uint16_t>(src, out.step, cell, max_code, lut, o.clipped_overlay, out.bgra, acc);
    } else if (out.channels == 3) {
      if (eight) convertRgb<std::uint8_t>(src, out.step, max_code, lut, o.clipped_overlay, out.bgra, acc);
      else convertRgb<std::uint16_t>(src, out.step, max_code, lut, o.clipped_overlay, out.bgra, acc);
    } else {
      if (eight) convertMono<std::uint8_t>(src, out.step, max_code, lut, o.clipped_overlay, out.bgra, acc);
      else convertMono<std::uint16_t>(src, out.step, max_code, lut, o.clipped_overlay, out.bgra, acc);
    }
  }
  out.histogram = acc.histogram;
  out.sampled_pixels = static_cast<std::uint64_t>(out.bgra.rows) * static_cast<std::uint64_t>(out.bgra.cols);
  out.clipped_pixels = acc.clipped;
  out.clipped_fraction = out.sampled_pixels > 0 ? static_cast<double>(acc.clipped) / static_cast<double>(out.sampled_pixels) : 0.0;
  if (o.focus) {
    out.focus_roi = focusRegion(src.cols, src.rows, o.focus_roi);
    out.focus = focusMeasures(frame, out.focus_roi);
  }
  return out;
}

}  // namespace md::widgets
