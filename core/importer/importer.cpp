#include "core/importer/importer.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/rig/rig.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::importer {
namespace fs = std::filesystem;

namespace {

std::string fmt(double v, int prec = 4) {
  std::ostringstream s;
  s << std::setprecision(prec) << v;
  return s.str();
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

bool isImageFile(const fs::path& p) {
  static const std::set<std::string> exts{".png", ".tif", ".tiff", ".jpg", ".jpeg", ".exr"};
  return exts.count(lower(p.extension().string())) > 0;
}

struct Line {
  int number = 0;  // 1-based
  std::vector<std::string> tokens;
};

// Non-empty, non-comment lines of a text file with their line numbers.
std::vector<Line> readLines(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw IoError(file.string(), {}, "cannot open file");
  std::vector<Line> out;
  std::string s;
  int n = 0;
  while (std::getline(in, s)) {
    ++n;
    if (!s.empty() && s.back() == '\r') s.pop_back();
    std::istringstream ss(s);
    Line l;
    l.number = n;
    std::string t;
    while (ss >> t) l.tokens.push_back(t);
    if (l.tokens.empty() || l.tokens[0][0] == '#') continue;
    out.push_back(std::move(l));
  }
  return out;
}

std::string at(const fs::path& file, int line) { return file.string() + ":" + std::to_string(line); }

double parseNumber(const std::string& tok, const fs::path& file, int line, const std::string& field) {
  const char* b = tok.c_str();
  char* e = nullptr;
  const double v = std::strtod(b, &e);
  if (e == b || *e != '\0') throw InputError(at(file, line), field, "\"" + tok + "\" is not a number");
  if (!std::isfinite(v)) throw InputError(at(file, line), field, "value \"" + tok + "\" is not finite");
  return v;
}

Eigen::Vector3d parseDirection(const std::vector<std::string>& t, size_t first, const fs::path& file, int line,
                               bool flipY) {
  Eigen::Vector3d d(parseNumber(t[first], file, line, "x"), parseNumber(t[first + 1], file, line, "y"),
                    parseNumber(t[first + 2], file, line, "z"));
  if (flipY) d.y() = -d.y();
  const double n = d.norm();
  if (!(n > 1e-9)) throw InputError(at(file, line), "direction", "zero-length light vector");
  d /= n;
  if (d.z() <= 0)
    throw InputError(at(file, line), "direction",
                     "light below the sample plane (z = " + fmt(d.z()) + " after normalising; z points toward the camera)");
  return d;
}

// Resolves a listed image name: as given (relative to the listing's folder), else its base name there
// (RTI files often carry absolute Windows paths from the capturing machine).
fs::path resolveImage(const std::string& name, const fs::path& folder) {
  fs::path p(name);
  if (p.is_relative()) p = folder / p;
  if (fs::exists(p)) return p;
  std::string base = name;
  const size_t cut = base.find_last_of("/\\");
  if (cut != std::string::npos) base = base.substr(cut + 1);
  const fs::path q = folder / base;
  if (fs::exists(q)) return q;
  return p;  // missing: reported by the caller with the line
}

cv::Mat toRgb(const cv::Mat& m) {
  if (m.channels() == 3) return m;
  cv::Mat out;
  cv::merge(std::vector<cv::Mat>{m, m, m}, out);
  return out;
}

}  // namespace

const char* layoutName(Layout l) {
  switch (l) {
    case Layout::Lp: return "lp";
    case Layout::Diligent: return "diligent";
    default: return "auto";
  }
}

Layout parseLayout(const std::string& name) {
  const std::string n = lower(name);
  if (n == "lp" || n == "rti") return Layout::Lp;
  if (n == "diligent") return Layout::Diligent;
  if (n == "auto" || n.empty()) return Layout::Auto;
  throw InputError("--layout", "layout", "unknown layout \"" + name + "\" (expected lp, diligent or auto)");
}

void ImportOptions::validate() const {
  // A pixel on the sample between 1 nm and 10 mm: beyond that the field's geometry overflows later.
  if (!(pitch_um >= 1e-3 && pitch_um <= 1e4))
    throw InputError("import options", "pitch_um", "must be 0.001..10000 µm per pixel, got " + fmt(pitch_um));
  if (!(saturation_fraction > 0 && saturation_fraction <= 1))
    throw InputError("import options", "saturation_fraction", "must be in (0, 1]");
}

double srgbToLinear(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

std::vector<LightEntry> readLpFile(const fs::path& lpFile, bool flipY) {
  if (!fs::exists(lpFile)) throw IoError(lpFile.string(), {}, "file not found");
  const std::vector<Line> lines = readLines(lpFile);
  if (lines.empty()) throw InputError(lpFile.string(), {}, "empty light-position file");
  const Line& head = lines.front();
  if (head.tokens.size() != 1) throw InputError(at(lpFile, head.number), "count", "first line must hold only the number of images");
  const double cnt = parseNumber(head.tokens[0], lpFile, head.number, "count");
  if (cnt < 1 || cnt != std::floor(cnt) || cnt > 100000)
    throw InputError(at(lpFile, head.number), "count", "the number of images must be a positive integer, found " + head.tokens[0]);
  const size_t count = size_t(cnt);
  const size_t entries = lines.size() - 1;
  if (entries != count)
    throw InputError(at(lpFile, head.number), "count",
                     "the file declares " + std::to_string(count) + " images but lists " + std::to_string(entries) +
                         " (light count does not match)");
  std::vector<LightEntry> out;
  std::set<std::string> seen;
  for (size_t i = 1; i < lines.size(); ++i) {
    const Line& l = lines[i];
    if (l.tokens.size() < 4)
      throw InputError(at(lpFile, l.number), "entry", "expected `filename x y z`, found " + std::to_string(l.tokens.size()) + " fields");
    // The file name may contain spaces: the last three fields are the vector.
    std::string name = l.tokens[0];
    for (size_t k = 1; k + 3 < l.tokens.size(); ++k) name += " " + l.tokens[k];
    LightEntry e;
    e.direction = parseDirection(l.tokens, l.tokens.size() - 3, lpFile, l.number, flipY);
    e.file = resolveImage(name, lpFile.parent_path());
    e.source = at(lpFile, l.number);
    if (!seen.insert(e.file.lexically_normal().string()).second)
      throw InputError(e.source, "filename", "image \"" + name + "\" is listed twice");
    out.push_back(e);
  }
  return out;
}

std::vector<LightEntry> readDiligentLights(const fs::path& dir, bool flipY) {
  const fs::path names = dir / "filenames.txt", dirs = dir / "light_directions.txt", ints = dir / "light_intensities.txt";
  for (const auto& p : {names, dirs, ints})
    if (!fs::exists(p)) throw IoError(p.string(), {}, "missing: a DiLiGenT folder needs filenames.txt, light_directions.txt and light_intensities.txt");
  const auto n = readLines(names), d = readLines(dirs), in = readLines(ints);
  if (n.size() != d.size() || n.size() != in.size())
    throw InputError(dir.string(), "light count",
                     "filenames.txt lists " + std::to_string(n.size()) + " images, light_directions.txt " + std::to_string(d.size()) +
                         " lights and light_intensities.txt " + std::to_string(in.size()) + " intensities: they must agree");
  if (n.empty()) throw InputError(names.string(), {}, "no images listed");
  std::vector<LightEntry> out;
  std::set<std::string> seen;
  for (size_t i = 0; i < n.size(); ++i) {
    if (n[i].tokens.size() != 1) throw InputError(at(names, n[i].number), "filename", "expected one file name per line");
    if (d[i].tokens.size() != 3)
      throw InputError(at(dirs, d[i].number), "direction", "expected 3 numbers, found " + std::to_string(d[i].tokens.size()));
    if (in[i].tokens.size() != 3)
      throw InputError(at(ints, in[i].number), "intensity", "expected 3 numbers (r g b), found " + std::to_string(in[i].tokens.size()));
    LightEntry e;
    e.direction = parseDirection(d[i].tokens, 0, dirs, d[i].number, flipY);
    for (int c = 0; c < 3; ++c) {
      e.intensity_rgb[c] = parseNumber(in[i].tokens[size_t(c)], ints, in[i].number, "intensity");
      if (e.intensity_rgb[c] < 0) throw InputError(at(ints, in[i].number), "intensity", "intensities must be >= 0");
    }
    if (e.intensity_rgb.maxCoeff() <= 0) throw InputError(at(ints, in[i].number), "intensity", "all-zero light intensity");
    e.file = resolveImage(n[i].tokens[0], dir);
    e.source = at(names, n[i].number);
    if (!seen.insert(e.file.lexically_normal().string()).second)
      throw InputError(e.source, "filename", "image \"" + n[i].tokens[0] + "\" is listed twice");
    out.push_back(e);
  }
  return out;
}

Layout detectLayout(const fs::path& dir) {
  if (fs::is_regular_file(dir) && lower(dir.extension().string()) == ".lp") return Layout::Lp;
  if (!fs::is_directory(dir)) throw IoError(dir.string(), {}, "not a folder (or .lp file)");
  if (fs::exists(dir / "filenames.txt") && fs::exists(dir / "light_directions.txt")) return Layout::Diligent;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && lower(e.path().extension().string()) == ".lp") return Layout::Lp;
  throw InputError(dir.string(), "layout",
                   "neither an RTI .lp file nor a DiLiGenT folder (filenames.txt + light_directions.txt) found here");
}

// The largest image an import decodes, in pixels (8192 x 8192): a PNG of a few megabytes can
// declare 30000 x 30000 pixels and take tens of gigabytes to decode.
constexpr long long kMaxImportPixels = 1LL << 26;

// Reads the width and height a PNG or JPEG file declares in its header, without decoding it.
// Returns false for other formats or a header it cannot read (the decoder reports those).
bool declaredSize(const fs::path& file, long long* width, long long* height) {
  std::ifstream in(file, std::ios::binary);
  unsigned char h[24] = {};
  if (!in.read(reinterpret_cast<char*>(h), 24)) return false;
  auto be32 = [&](int i) {
    return (static_cast<long long>(h[i]) << 24) | (static_cast<long long>(h[i + 1]) << 16) | (static_cast<long long>(h[i + 2]) << 8) | h[i + 3];
  };
  if (h[0] == 0x89 && h[1] == 'P' && h[2] == 'N' && h[3] == 'G' && std::equal(h + 12, h + 16, "IHDR")) {
    *width = be32(16);
    *height = be32(20);
    return true;
  }
  if (h[0] == 0xFF && h[1] == 0xD8) {  // JPEG: walk the markers to the first start of frame
    in.seekg(2);
    for (int guard = 0; guard < 1000; ++guard) {
      unsigned char m[4];
      if (!in.read(reinterpret_cast<char*>(m), 4) || m[0] != 0xFF) return false;
      const int len = (m[2] << 8) | m[3];
      const bool sof = m[1] >= 0xC0 && m[1] <= 0xCF && m[1] != 0xC4 && m[1] != 0xC8 && m[1] != 0xCC;
      if (sof) {
        unsigned char f[5];
        if (!in.read(reinterpret_cast<char*>(f), 5)) return false;
        *height = (f[1] << 8) | f[2];
        *width = (f[3] << 8) | f[4];
        return true;
      }
      if (len < 2) return false;
      in.seekg(len - 2, std::ios::cur);
    }
  }
  return false;
}

// Refuses an image whose header declares more than kMaxImportPixels, before it is decoded.
void checkDeclaredSize(const fs::path& file) {
  long long w = 0, h = 0;
  if (!declaredSize(file, &w, &h)) return;
  if (w <= 0 || h <= 0 || w * h > kMaxImportPixels)
    throw InputError(file.string(), "size",
                     "the header declares " + std::to_string(w) + "x" + std::to_string(h) + " pixels, beyond the import's limit of " +
                         std::to_string(kMaxImportPixels) + " pixels (8192x8192); not decoded");
}

cv::Mat readLinearImage(const fs::path& file, bool expect16, double satFraction, std::string* transfer, double* saturated) {
  if (!fs::exists(file)) throw IoError(file.string(), {}, "image not found");
  checkDeclaredSize(file);
  cv::Mat raw, out;
  std::string tr;
  double full = 0;
  if (lower(file.extension().string()) == ".exr") {
    raw = readExr(file);
    out = toRgb(raw);
    tr = "linear float (OpenEXR)";
  } else {
    raw = readImageAnyDepth(file);
    if (raw.depth() == CV_8U) {
      if (expect16)
        throw InputError(file.string(), "bit depth", "8-bit image where 16-bit data was promised (" +
                                                         std::string(raw.channels() == 1 ? "mono" : "colour") + ")");
      cv::Mat lut(1, 256, CV_32F);
      for (int i = 0; i < 256; ++i) lut.at<float>(i) = float(srgbToLinear(i / 255.0));
      cv::Mat f;
      cv::LUT(raw, lut, f);
      out = toRgb(f);
      tr = "sRGB 8-bit";
      full = 255;
    } else if (raw.depth() == CV_16U) {
      cv::Mat f;
      raw.convertTo(f, CV_32F, 1.0 / 65535.0);
      out = toRgb(f);
      tr = "linear 16-bit";
      full = 65535;
    } else if (raw.depth() == CV_32F) {
      out = toRgb(raw);
      tr = "linear float";
    } else {
      throw InputError(file.string(), "bit depth", "unsupported pixel type (expected 8/16-bit integer or float)");
    }
  }
  for (int i = 0; i < out.rows; ++i) {
    const float* p = out.ptr<float>(i);
    for (int k = 0; k < out.cols * 3; ++k)
      if (!std::isfinite(p[k]))
        throw InputError(file.string(), {}, "non-finite value at pixel (x " + std::to_string(k / 3) + ", y " + std::to_string(i) + ")");
  }
  if (saturated) {
    *saturated = 0;
    if (full > 0) {
      cv::Mat m = raw.channels() == 1 ? raw : raw.reshape(1, int(raw.total()));
      cv::Mat mx;
      if (raw.channels() == 1) mx = raw.reshape(1, int(raw.total()));
      else cv::reduce(m, mx, 1, cv::REDUCE_MAX);
      mx.convertTo(mx, CV_64F);
      *saturated = double(cv::countNonZero(mx >= satFraction * full)) / double(raw.total());
    }
  }
  if (transfer) *transfer = tr;
  return out;
}

ImportReport importCapture(const fs::path& dirIn, const fs::path& out, const ImportOptions& opt, const ProgressFn& progress,
                           const CancelToken* cancel) {
  opt.validate();
  ImportReport rep;
  rep.layout = opt.layout == Layout::Auto ? detectLayout(dirIn) : opt.layout;
  if (fs::exists(out)) throw InputError(out.string(), {}, "output folder already exists; refusing to overwrite it");

  // ---- the listing ----
  fs::path folder = dirIn, listing;
  std::vector<LightEntry> lights;
  bool expect16 = opt.expect_16bit;
  if (rep.layout == Layout::Lp) {
    if (fs::is_regular_file(dirIn)) {
      listing = dirIn;
      folder = dirIn.parent_path();
    } else {
      std::vector<fs::path> lps;
      for (const auto& e : fs::directory_iterator(dirIn))
        if (e.is_regular_file() && lower(e.path().extension().string()) == ".lp") lps.push_back(e.path());
      if (lps.empty()) throw InputError(dirIn.string(), "layout", "no .lp file in this folder");
      if (lps.size() > 1) throw InputError(dirIn.string(), "layout", "several .lp files here; pass the one to import as DIR");
      listing = lps.front();
    }
    lights = readLpFile(listing, opt.flip_y);
  } else {
    if (!fs::is_directory(dirIn)) throw IoError(dirIn.string(), {}, "a DiLiGenT import needs a folder");
    lights = readDiligentLights(dirIn, opt.flip_y);
    listing = dirIn / "filenames.txt";
    expect16 = true;  // DiLiGenT's images are 16-bit PNG
  }
  // Missing images: refused before anything is written.
  for (const auto& l : lights)
    if (!fs::exists(l.file)) throw InputError(l.source, "filename", "listed image " + l.file.string() + " does not exist");
  // Extra images: reported and ignored.
  {
    std::set<std::string> listed;
    for (const auto& l : lights) listed.insert(fs::weakly_canonical(l.file).string());
    for (const char* known : {"mask.png", "Normal_gt.png"}) listed.insert(fs::weakly_canonical(folder / known).string());
    for (const auto& e : fs::directory_iterator(folder))
      if (e.is_regular_file() && isImageFile(e.path()) && !listed.count(fs::weakly_canonical(e.path()).string()))
        rep.warnings.push_back("extra image not listed in " + listing.filename().string() + ": " + e.path().filename().string() +
                               " (ignored)");
  }

  // ---- build the session in a temporary sibling folder ----
  const fs::path absOut = fs::absolute(out);
  const fs::path tmp = absOut.parent_path() / ("." + absOut.filename().string() + ".importing-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(tmp, ec);
  // A killed import leaves its temporary folder behind: one whose process is gone is removed (an
  // import still running, in this or another process, keeps its own).
  {
    const std::string prefix = "." + absOut.filename().string() + ".importing-";
    for (const auto& e : fs::directory_iterator(absOut.parent_path(), ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(prefix, 0) != 0 || !e.is_directory()) continue;
      const std::string digits = name.substr(prefix.size());
      if (digits.empty() || digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) continue;
      const pid_t pid = static_cast<pid_t>(std::stol(digits));
      if (pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH) {
        std::error_code e2;
        fs::remove_all(e.path(), e2);
        log::info("import", "removed " + e.path().string() + ", left by an import that was killed");
      }
    }
  }
  struct Cleanup {
    fs::path p;
    bool armed = true;
    ~Cleanup() {
      if (armed) {
        std::error_code e;
        fs::remove_all(p, e);
      }
    }
  } cleanup{tmp};

  std::map<std::string, int> transfers;
  std::string firstFile;
  cv::Size size;
  cv::Mat first;
  double firstSat = 0;
  std::string firstTr;
  {
    first = readLinearImage(lights[0].file, expect16, opt.saturation_fraction, &firstTr, &firstSat);
    size = first.size();
    firstFile = lights[0].file.string();
  }
  Rig rig;
  rig.name = "imported (" + std::string(layoutName(rep.layout)) + ")";
  rig.light_model = LightModel::Directional;
  rig.camera.width = size.width;
  rig.camera.height = size.height;
  rig.camera.pixel_pitch_um = opt.pitch_um;
  rig.camera.bit_depth = 16;
  CapturePlan plan;
  for (size_t i = 0; i < lights.size(); ++i) {
    Light L;
    L.id = int(i);
    L.direction = lights[i].direction;
    L.position_mm = lights[i].direction * 1000.0;  // informative only (directional model)
    L.intensity_rgb = lights[i].intensity_rgb;
    rig.lights.push_back(L);
    LightCondition c;
    c.id = pointConditionId(int(i));
    c.kind = ConditionKind::Point;
    c.led = int(i);
    c.time_s = double(i);
    plan.conditions.push_back(c);
  }
  const std::string name = opt.name.empty() ? fs::absolute(folder).lexically_normal().filename().string() : opt.name;
  Json sample = {{"name", name.empty() ? "imported" : name},
                 {"source", fs::absolute(dirIn).lexically_normal().string()},
                 {"layout", layoutName(rep.layout)},
                 {"imported", true}};
  std::optional<Session> sess;
  sess.emplace(Session::create(tmp, rig, plan, sample));
  Session& s = *sess;

  std::vector<LightCondition> written;
  for (size_t i = 0; i < lights.size(); ++i) {
    if (cancel) cancel->check();
    if (progress) progress(double(i) / double(lights.size() + 1), "importing " + lights[i].file.filename().string());
    std::string tr;
    double sat = 0;
    cv::Mat img = i == 0 ? first : readLinearImage(lights[i].file, expect16, opt.saturation_fraction, &tr, &sat);
    if (i == 0) sat = firstSat, tr = firstTr;
    if (img.size() != size)
      throw InputError(lights[i].file.string(), "size",
                       "image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) + " but " + firstFile + " is " +
                           std::to_string(size.width) + "x" + std::to_string(size.height) + " (images of different sizes)");
    ++transfers[tr];
    if (sat >= 0.999) {
      const std::string m = lights[i].file.filename().string() + " (" + lights[i].source + "): all pixels saturated; image left out";
      rep.dropped.push_back(m);
      log::warning("import", m);
      continue;
    }
    if (sat > 0.05)
      rep.warnings.push_back(lights[i].file.filename().string() + ": " + fmt(100 * sat, 3) + " % of pixels saturated");
    double mx = 0;
    cv::Mat flat = img.reshape(1);
    cv::minMaxLoc(flat, nullptr, &mx);
    cv::Mat nz = flat > 0;
    double minPos = mx;
    if (cv::countNonZero(nz) > 0) cv::minMaxLoc(flat, &minPos, nullptr, nullptr, nullptr, nz);
    HdrInfo info;
    info.condition = plan.conditions[i].id;
    info.time_s = plan.conditions[i].time_s;
    info.dynamic_range_db = (mx > 0 && minPos > 0) ? 20 * std::log10(mx / minPos) : 0;
    info.invalid_fraction = sat;
    s.writeHdr(info, img, /*half=*/false);
    written.push_back(plan.conditions[i]);
  }
  if (written.empty()) throw InputError(listing.string(), {}, "no usable image: every listed image is saturated");
  if (written.size() != plan.conditions.size()) {
    CapturePlan p2 = plan;
    p2.conditions = written;
    s.setPlan(p2);
  }
  if (transfers.count("sRGB 8-bit"))
    rep.warnings.push_back(std::to_string(transfers["sRGB 8-bit"]) +
                           " 8-bit image(s) decoded with the sRGB transfer curve (assumed display-encoded)");

  // ---- mask ----
  const fs::path maskFile = folder / "mask.png";
  if (fs::exists(maskFile)) {
    checkDeclaredSize(maskFile);
    cv::Mat m = readImageAnyDepth(maskFile);
    if (m.size() != size)
      throw InputError(maskFile.string(), "size",
                       "mask is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + " but the images are " +
                           std::to_string(size.width) + "x" + std::to_string(size.height));
    if (m.channels() > 1) {
      std::vector<cv::Mat> ch;
      cv::split(m, ch);
      m = ch[0];
    }
    cv::Mat m8 = m > 0;  // 255 where valid
    if (cv::countNonZero(m8) == 0)
      throw InputError(maskFile.string(), "pixels", "the mask is all black: it leaves no pixel to process");
    writePng8(s.resultsDir() / "mask.png", m8);
    rep.mask = true;
  }

  // ---- ground-truth normals (DiLiGenT) ----
  if (rep.layout == Layout::Diligent) {
    const fs::path txt = folder / "Normal_gt.txt", png = folder / "Normal_gt.png";
    cv::Mat n;
    std::string src;
    if (fs::exists(txt)) {
      std::ifstream in(txt);
      n.create(size, CV_32FC3);
      float* p = n.ptr<float>();
      const size_t need = size_t(size.area()) * 3;
      size_t k = 0;
      bool more = false;
      std::string line, tok;
      for (int lineNo = 1; std::getline(in, line); ++lineNo) {
        std::istringstream ls(line);
        while (ls >> tok) {
          if (k == need) {
            more = true;
            break;
          }
          const double v = parseNumber(tok, txt, lineNo, "normal of pixel " + std::to_string(k / 3));
          p[k++] = float(v);
        }
        if (more) break;
      }
      if (k != need || more)
        throw InputError(txt.string(), {}, "expected " + std::to_string(need) + " numbers (3 per pixel, row-major), found " +
                                               (k != need ? std::to_string(k) : "more"));
      src = "Normal_gt.txt";
    } else if (fs::exists(png)) {
      checkDeclaredSize(png);
      cv::Mat v = readImageAnyDepth(png);
      if (v.channels() != 3) throw InputError(png.string(), {}, "normal map must be an RGB image");
      const double full = v.depth() == CV_16U ? 65535.0 : v.depth() == CV_8U ? 255.0 : 1.0;
      v.convertTo(n, CV_32FC3, 2.0 / full, -1.0);
      src = "Normal_gt.png";
    }
    if (!n.empty()) {
      if (n.size() != size) throw InputError((folder / src).string(), "size", "normal map size differs from the images'");
      cv::Mat mask8;
      if (rep.mask) mask8 = readImageAnyDepth(s.resultsDir() / "mask.png");
      for (int r = 0; r < n.rows; ++r)
        for (int c = 0; c < n.cols; ++c) {
          cv::Vec3f& v = n.at<cv::Vec3f>(r, c);
          if (opt.flip_y) v[1] = -v[1];
          const float len = std::sqrt(v.dot(v));
          const bool inMask = mask8.empty() || mask8.at<uint8_t>(r, c) > 0;
          if (len > 0.5f && inMask) v /= len;
          else v = cv::Vec3f(0, 0, 0);
        }
      fs::create_directories(s.groundTruthDir(), ec);
      ExrWriteOptions wo;
      wo.half = false;
      wo.strings["microdome.source"] = src;
      wo.strings["microdome.frame"] = "stage (x right, y up, z toward the camera); 0 outside the mask";
      writeExr(s.groundTruthDir() / "normals.exr", n, wo);
      rep.ground_truth_normals = true;
    }
  }

  rep.images = int(written.size());
  rep.width = size.width;
  rep.height = size.height;
  Json tr = Json::object();
  for (const auto& [k, v] : transfers) tr[k] = v;
  s.addHistory("import", {{"layout", layoutName(rep.layout)},
                          {"source", fs::absolute(dirIn).lexically_normal().string()},
                          {"listing", listing.filename().string()},
                          {"images", rep.images},
                          {"transfer", tr},
                          {"linearisation", "16-bit: value/65535; 8-bit: sRGB curve (IEC 61966-2-1); EXR: as is"},
                          {"flip_y", opt.flip_y},
                          {"pitch_um", opt.pitch_um},
                          {"mask", rep.mask},
                          {"ground_truth_normals", rep.ground_truth_normals},
                          {"dropped", rep.dropped},
                          {"warnings", rep.warnings}});
  sess.reset();
  // Never over anything that appeared at the target meanwhile (rename(2) would replace an empty
  // folder, such as one another import or writer is about to fill): RENAME_NOREPLACE refuses it.
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, absOut.c_str(), RENAME_NOREPLACE) != 0) {
    const int err = errno;
    if (err == EEXIST)
      throw IoError(absOut.string(), {}, "the output folder appeared while importing (another import or writer made it); "
                                         "the import was not moved into place");
    throw IoError(absOut.string(), {}, std::string("cannot move the imported session into place: ") + std::strerror(err));
  }
  cleanup.armed = false;
  for (const auto& w : rep.warnings) log::warning("import", w);
  if (progress) progress(1.0, "import done");
  return rep;
}

}  // namespace md::importer
