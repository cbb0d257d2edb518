#include "core/image/exr_io.hpp"

#include <ImfChannelList.h>
#include <ImfDoubleAttribute.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <half.h>

#include <cmath>
#include <cstdint>
#include <exception>
#include <fstream>
#include <thread>
#include <vector>

#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"

namespace md {
namespace fs = std::filesystem;

namespace {
void ensureThreads() {
  static const bool once = [] {
    Imf::setGlobalThreadCount(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    return true;
  }();
  (void)once;
}

// The largest image the readers accept: 2^26 pixels (8192x8192), as for imported images, and at most
// 65536 pixels a side (the rig's camera limit). A header declaring more is refused before any pixel
// buffer is made.
constexpr long long kMaxExrPixels = 1LL << 26;
constexpr long long kMaxExrSide = 65536;

// Walks the attributes of the file's (first) header as the OpenEXR layout defines them (name, type,
// 32-bit size, value) and refuses one whose declared size is negative or runs past the end of the
// file: the library would allocate what a damaged size says (a 2 GB string) before finding the file
// too short.
void checkHeaderSizes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string(), {}, "cannot open");
  in.seekg(0, std::ios::end);
  const long long fileSize = static_cast<long long>(in.tellg());
  in.seekg(8);  // magic number and version
  auto readName = [&](std::string& out) {
    out.clear();
    for (char c; in.get(c);) {
      if (c == '\0') return true;
      if (out.size() >= 255) return false;
      out.push_back(c);
    }
    return false;
  };
  for (int n = 0; n < 100000; ++n) {
    std::string name, type;
    if (!readName(name)) return;  // truncated or odd: left to the library's own errors
    if (name.empty()) return;     // the end of the header
    if (!readName(type)) return;
    unsigned char b[4];
    if (!in.read(reinterpret_cast<char*>(b), 4)) return;
    const int32_t size = static_cast<int32_t>(uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24);
    const long long at = static_cast<long long>(in.tellg());
    if (size < 0 || size > fileSize - at)
      throw InputError(path.string(), name,
                       "the header's attribute declares " + std::to_string(size) + " bytes of " + type + ", but the file has " +
                           std::to_string(fileSize - at) + " left: corrupt or truncated OpenEXR file");
    in.seekg(size, std::ios::cur);
  }
}

ExrHeaderInfo headerInfo(const Imf::Header& h, const fs::path& path) {
  ExrHeaderInfo info;
  const auto dw = h.dataWindow();
  const long long w = static_cast<long long>(dw.max.x) - dw.min.x + 1, hh = static_cast<long long>(dw.max.y) - dw.min.y + 1;
  if (w < 1 || hh < 1 || w > kMaxExrSide || hh > kMaxExrSide || w * hh > kMaxExrPixels)
    throw InputError(path.string(), "dataWindow",
                     "the header declares a " + std::to_string(w) + "x" + std::to_string(hh) +
                         " image; images must be 1..65536 pixels a side and at most 2^26 pixels (8192x8192)");
  info.width = static_cast<int>(w);
  info.height = static_cast<int>(hh);
  const auto& ch = h.channels();
  const bool rgb = ch.findChannel("R") && ch.findChannel("G") && ch.findChannel("B");
  info.channels = rgb ? 3 : (ch.findChannel("Y") ? 1 : 0);
  for (auto it = h.begin(); it != h.end(); ++it) {
    if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) info.strings[it.name()] = s->value();
    else if (auto* d = dynamic_cast<const Imf::DoubleAttribute*>(&it.attribute())) info.numbers[it.name()] = d->value();
    else if (auto* f = dynamic_cast<const Imf::FloatAttribute*>(&it.attribute())) info.numbers[it.name()] = f->value();
  }
  return info;
}
}  // namespace

void writeExr(const fs::path& path, const cv::Mat& image, const ExrWriteOptions& opt) {
  ensureThreads();
  if (image.empty()) throw InputError(path.string(), {}, "cannot write an empty image");
  if (image.depth() != CV_32F || (image.channels() != 1 && image.channels() != 3))
    throw InputError(path.string(), {}, "writeExr needs a CV_32FC1 or CV_32FC3 image");
  cv::Mat img = image.isContinuous() ? image : image.clone();
  const int nch = img.channels();
  const float* px = img.ptr<float>();
  const size_t n = img.total() * static_cast<size_t>(nch);
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(px[i])) {
      const size_t p = i / static_cast<size_t>(nch);
      throw InputError(path.string(), {},
                       "non-finite value at pixel (x " + std::to_string(p % img.cols) + ", y " +
                           std::to_string(p / img.cols) + ")");
    }
  }
  const Imf::PixelType type = opt.half ? Imf::HALF : Imf::FLOAT;
  // OpenEXR converts pixel types only when reading: a HALF file channel needs a HALF frame buffer.
  std::vector<half> halfBuf;
  double scale = 1.0;  // stored = value / scale
  if (opt.half && opt.scale_to_fit) {
    float mx = 0.0f;
    for (size_t i = 0; i < n; ++i) mx = std::max(mx, std::abs(px[i]));
    while (mx / scale > 32768.0) scale *= 2.0;
  }
  if (opt.half) {
    halfBuf.resize(n);
    const float inv = static_cast<float>(1.0 / scale);  // exact: a power of two
    for (size_t i = 0; i < n; ++i) {
      if (std::abs(px[i] * inv) > 65504.0f) {
        const size_t p = i / static_cast<size_t>(nch);
        throw InputError(path.string(), {},
                         "value " + std::to_string(px[i]) + " at pixel (x " + std::to_string(p % img.cols) + ", y " +
                             std::to_string(p / img.cols) + ") exceeds the half-float range (65504); write full floats");
      }
      halfBuf[i] = half(px[i] * inv);
    }
  }
  writeFileAtomicWith(path, [&](const fs::path& tmp) {
    try {
      Imf::Header header(img.cols, img.rows);
      header.compression() = Imf::ZIP_COMPRESSION;
      const char* names3[] = {"R", "G", "B"};
      for (int c = 0; c < nch; ++c) header.channels().insert(nch == 3 ? names3[c] : "Y", Imf::Channel(type));
      for (const auto& [k, v] : opt.strings) header.insert(k, Imf::StringAttribute(v));
      for (const auto& [k, v] : opt.numbers) header.insert(k, Imf::DoubleAttribute(v));
      if (scale != 1.0) header.insert(kExrScaleAttribute, Imf::DoubleAttribute(scale));
      Imf::FrameBuffer fb;
      const size_t es = opt.half ? sizeof(half) : sizeof(float);
      const size_t xs = es * static_cast<size_t>(nch);
      const size_t ys = xs * static_cast<size_t>(img.cols);
      char* base = opt.half ? reinterpret_cast<char*>(halfBuf.data()) : reinterpret_cast<char*>(const_cast<float*>(px));
      for (int c = 0; c < nch; ++c)
        fb.insert(nch == 3 ? names3[c] : "Y", Imf::Slice(type, base + es * static_cast<size_t>(c), xs, ys));
      Imf::OutputFile file(tmp.c_str(), header);
      file.setFrameBuffer(fb);
      file.writePixels(img.rows);
    } catch (const md::Error&) {
      throw;
    } catch (const std::exception& e) {
      throw IoError(path.string(), {}, std::string("cannot write OpenEXR: ") + e.what());
    }
  });
}

ExrHeaderInfo readExrHeader(const fs::path& path) {
  if (!fs::exists(path)) throw IoError(path.string(), {}, "file not found");
  try {
    checkHeaderSizes(path);
    Imf::InputFile file(path.c_str());
    return headerInfo(file.header(), path);
  } catch (const md::Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path.string(), {}, std::string("not a readable OpenEXR file: ") + e.what());
  }
}

cv::Mat readExr(const fs::path& path, std::optional<cv::Rect> roi, ExrHeaderInfo* headerOut) {
  ensureThreads();
  if (!fs::exists(path)) throw IoError(path.string(), {}, "file not found");
  try {
    checkHeaderSizes(path);
    Imf::InputFile file(path.c_str());
    const ExrHeaderInfo info = headerInfo(file.header(), path);
    if (headerOut) *headerOut = info;
    if (info.channels == 0) throw InputError(path.string(), {}, "OpenEXR file has neither R,G,B nor Y channels");
    const auto dw = file.header().dataWindow();
    const cv::Rect full(0, 0, info.width, info.height);
    const cv::Rect r = roi ? (*roi & full) : full;
    if (roi && r != *roi)
      throw InputError(path.string(), {}, "requested region lies outside the image (" + std::to_string(info.width) +
                                              "x" + std::to_string(info.height) + ")");
    const int nch = info.channels;
    // OpenEXR reads whole scanlines: read the rows of the region at full width, then crop.
    cv::Mat rows(r.height, info.width, CV_32FC(nch));
    const size_t xs = sizeof(float) * static_cast<size_t>(nch);
    const size_t ys = xs * static_cast<size_t>(info.width);
    // Base pointer such that pixel (dw.min.x + x, dw.min.y + r.y + y) lands at rows(y, x).
    char* base = reinterpret_cast<char*>(rows.ptr<float>()) -
                 static_cast<ptrdiff_t>(dw.min.x) * static_cast<ptrdiff_t>(xs) -
                 static_cast<ptrdiff_t>(dw.min.y + r.y) * static_cast<ptrdiff_t>(ys);
    Imf::FrameBuffer fb;
    const char* names3[] = {"R", "G", "B"};
    for (int c = 0; c < nch; ++c)
      fb.insert(nch == 3 ? names3[c] : "Y", Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y + r.y, dw.min.y + r.y + r.height - 1);
    double scale = 1.0;
    if (auto sc = info.numbers.find(kExrScaleAttribute); sc != info.numbers.end()) {
      if (!std::isfinite(sc->second) || sc->second <= 0.0)
        throw InputError(path.string(), kExrScaleAttribute, "scale must be a positive finite number");
      scale = sc->second;
    }
    cv::Mat out = (r.x == 0 && r.width == info.width) ? rows : rows(cv::Rect(r.x, 0, r.width, r.height)).clone();
    // A half channel holding +-65504, the largest half, is an overflowed or corrupt value (writeExr
    // scales or refuses what does not fit): refused like a non-finite one, never read as data.
    const Imf::Channel* ch = file.header().channels().findChannel(nch == 3 ? "R" : "Y");
    if (ch && ch->type == Imf::HALF) {
      for (int y = 0; y < out.rows; ++y) {
        const float* p = out.ptr<float>(y);
        for (int i = 0; i < out.cols * nch; ++i)
          if (std::abs(p[i]) >= 65504.0f)
            throw InputError(path.string(), {},
                             "value " + std::to_string(int(p[i])) + " (the half-float limit: overflowed or corrupt) at pixel (x " +
                                 std::to_string(r.x + i / nch) + ", y " + std::to_string(r.y + y) + ")");
      }
    }
    if (scale != 1.0) out *= scale;  // only the requested region
    return out;
  } catch (const md::Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path.string(), {}, std::string("corrupt or truncated OpenEXR file: ") + e.what());
  }
}

}  // namespace md
