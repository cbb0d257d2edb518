#include "core/relight/edits.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "core/relight/render.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace md::relight {
namespace {

Eigen::Vector3d vec3(const JsonRef& j) {
  const auto a = j.vec3();
  return {a[0], a[1], a[2]};
}

Eigen::Vector3d nonNegativeVec3(const JsonRef& j) {
  const Eigen::Vector3d v = vec3(j);
  if ((v.array() < 0).any()) j.fail("values must be >= 0");
  return v;
}

int basisIndex(const JsonRef& j, int K) {
  const long long k = j.integer();
  if (k < 0 || k >= K) j.fail("basis index " + std::to_string(k) + " out of range (the SVBRDF has " + std::to_string(K) + " bases)");
  return static_cast<int>(k);
}

// Sets basis k of one pixel's weights (K values, sum `S`) to `wk` and gives the other bases S - wk,
// in proportion to their weights (equally when they have none).
void setShare(float* w, int K, int k, double wk, double S) {
  double others = 0;
  for (int j = 0; j < K; ++j)
    if (j != k) others += w[j];
  const double target = std::max(0.0, S - wk);
  for (int j = 0; j < K; ++j) {
    if (j == k) continue;
    w[j] = static_cast<float>(others > 1e-30 ? w[j] * (target / others) : target / (K - 1));
  }
  w[k] = static_cast<float>(wk);
}

void requireWeights(const svbrdf::Svbrdf& s, int k, const char* what) {
  if (s.K() < 2) throw InputError(what, "basis", "weight edits need at least two bases (the SVBRDF has " + std::to_string(s.K()) + ")");
  if (k < 0 || k >= s.K()) throw InputError(what, "basis", "basis index " + std::to_string(k) + " out of range");
  if (s.weights.depth() != CV_32F || s.weights.channels() != s.K())
    throw InputError(what, "weights", "expected CV_32FC(K) weights with one channel per basis");
}

const char* const kOps = "basis, swap_bases, replace_basis, normals, weights, tile";

bool knownOp(const std::string& op) {
  return op == "basis" || op == "swap_bases" || op == "replace_basis" || op == "normals" || op == "weights" || op == "tile";
}

}  // namespace

void flattenNormals(svbrdf::Svbrdf& s) {
  if (s.normals.empty()) throw InputError("flattenNormals", "normals", "no normal map");
  s.normals.setTo(cv::Scalar(0, 0, 1));
}

void scaleNormalSlopes(svbrdf::Svbrdf& s, double sx, double sy) {
  if (!std::isfinite(sx) || !std::isfinite(sy) || sx < 0 || sy < 0)
    throw InputError("scaleNormalSlopes", "scale", "slope scales must be finite and >= 0");
  if (s.normals.type() != CV_32FC3) throw InputError("scaleNormalSlopes", "normals", "expected CV_32FC3");
  s.normals.forEach<cv::Vec3f>([sx, sy](cv::Vec3f& n, const int*) {
    Eigen::Vector3d v(sx * n[0], sy * n[1], n[2]);
    const double len = v.norm();
    if (!(len > 1e-12) || n[2] <= 0) return;  // leave invalid / horizontal normals alone
    v /= len;
    n = cv::Vec3f(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
  });
}

void smoothNormals(svbrdf::Svbrdf& s, double sigma_px) {
  if (!std::isfinite(sigma_px) || sigma_px <= 0 || sigma_px > 256)
    throw InputError("smoothNormals", "sigma_px", "must be in (0, 256] pixels");
  if (s.normals.type() != CV_32FC3) throw InputError("smoothNormals", "normals", "expected CV_32FC3");
  const int H = s.normals.rows, W = s.normals.cols;
  cv::Mat p(H, W, CV_32F), q(H, W, CV_32F), valid(H, W, CV_32F);
  for (int r = 0; r < H; ++r) {
    const cv::Vec3f* n = s.normals.ptr<cv::Vec3f>(r);
    float *pr = p.ptr<float>(r), *qr = q.ptr<float>(r), *vr = valid.ptr<float>(r);
    for (int c = 0; c < W; ++c) {
      const bool ok = n[c][2] > 0 && std::isfinite(n[c][0]) && std::isfinite(n[c][1]) && std::isfinite(n[c][2]);
      vr[c] = ok ? 1.0f : 0.0f;
      pr[c] = ok ? -n[c][0] / n[c][2] : 0.0f;
      qr[c] = ok ? -n[c][1] / n[c][2] : 0.0f;
    }
  }
  // Normalised convolution: the blur of the valid slopes over the blur of the validity mask.
  cv::Mat bp, bq, bv;
  cv::GaussianBlur(p, bp, cv::Size(0, 0), sigma_px, sigma_px, cv::BORDER_REFLECT);
  cv::GaussianBlur(q, bq, cv::Size(0, 0), sigma_px, sigma_px, cv::BORDER_REFLECT);
  cv::GaussianBlur(valid, bv, cv::Size(0, 0), sigma_px, sigma_px, cv::BORDER_REFLECT);
  for (int r = 0; r < H; ++r) {
    cv::Vec3f* n = s.normals.ptr<cv::Vec3f>(r);
    const float *pr = bp.ptr<float>(r), *qr = bq.ptr<float>(r), *vr = bv.ptr<float>(r), *ok = valid.ptr<float>(r);
    for (int c = 0; c < W; ++c) {
      if (ok[c] == 0 || !(vr[c] > 1e-6f)) continue;
      Eigen::Vector3d v(-pr[c] / vr[c], -qr[c] / vr[c], 1.0);  // (-p, -q, 1), p the blurred slope
      v /= v.norm();
      n[c] = cv::Vec3f(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
    }
  }
}

void thresholdWeights(svbrdf::Svbrdf& s, int k, double below, double above) {
  requireWeights(s, k, "thresholdWeights");
  if (!std::isfinite(below) || below < 0) throw InputError("thresholdWeights", "below", "must be finite and >= 0");
  const bool useAbove = !std::isnan(above);
  if (useAbove && !(above > below)) throw InputError("thresholdWeights", "above", "must be greater than below");
  const int K = s.K();
  for (int r = 0; r < s.weights.rows; ++r) {
    float* w = s.weights.ptr<float>(r);
    for (int c = 0; c < s.weights.cols; ++c, w += K) {
      double S = 0;
      for (int j = 0; j < K; ++j) S += w[j];
      if (useAbove && w[k] > above) {
        for (int j = 0; j < K; ++j) w[j] = 0;
        w[k] = static_cast<float>(S);
      } else if (w[k] < below) {
        setShare(w, K, k, 0.0, S);
      }
    }
  }
}

void paintWeights(svbrdf::Svbrdf& s, int k, const std::vector<WeightStroke>& strokes) {
  requireWeights(s, k, "paintWeights");
  const int K = s.K(), W = s.weights.cols, H = s.weights.rows;
  for (const WeightStroke& st : strokes) {
    if (!std::isfinite(st.x) || !std::isfinite(st.y)) throw InputError("paintWeights", "x/y", "must be finite");
    if (!std::isfinite(st.radius_px) || st.radius_px <= 0) throw InputError("paintWeights", "radius_px", "must be > 0");
    if (!(st.value >= 0 && st.value <= 1)) throw InputError("paintWeights", "value", "must be in [0, 1]");
    const int c0 = std::max(0, static_cast<int>(std::floor(st.x - st.radius_px)));
    const int c1 = std::min(W - 1, static_cast<int>(std::ceil(st.x + st.radius_px)));
    const int r0 = std::max(0, static_cast<int>(std::floor(st.y - st.radius_px)));
    const int r1 = std::min(H - 1, static_cast<int>(std::ceil(st.y + st.radius_px)));
    const double R2 = st.radius_px * st.radius_px;
    for (int r = r0; r <= r1; ++r) {
      float* row = s.weights.ptr<float>(r);
      for (int c = c0; c <= c1; ++c) {
        if ((c - st.x) * (c - st.x) + (r - st.y) * (r - st.y) > R2) continue;
        float* w = row + static_cast<size_t>(c) * K;
        double S = 0;
        for (int j = 0; j < K; ++j) S += w[j];
        if (!(S > 0)) S = 1;
        setShare(w, K, k, st.value * S, S);
      }
    }
  }
}

void editNdf(svbrdf::Basis& b, double scale, double shift_deg) {
  if (!std::isfinite(scale) || scale <= 0) throw InputError("editNdf", "ndf_theta_scale", "must be positive");
  if (!std::isfinite(shift_deg) || shift_deg < 0 || shift_deg >= 90) throw InputError("editNdf", "ndf_shift_deg", "must be in [0, 90)");
  const double shift = shift_deg * std::numbers::pi / 180.0;
  // the same remapping of theta_h for each table the basis has (one, or one per colour channel)
  auto remap = [&](const std::array<double, svbrdf::kNdfBins>& in) {
    const double before = svbrdf::ndfProjectedIntegral(in);
    std::array<double, svbrdf::kNdfBins> out{};
    for (int i = 0; i < svbrdf::kNdfBins; ++i) {
      const double th = svbrdf::ndfBinCentre_rad(i);
      const double src = std::max(0.0, th - shift) / scale;
      out[static_cast<size_t>(i)] = src >= std::numbers::pi / 2 ? 0.0 : svbrdf::tableAt(in, src);
    }
    // Monotone by construction (a monotone function of a monotone argument); enforce against rounding.
    for (int i = 1; i < svbrdf::kNdfBins; ++i) out[static_cast<size_t>(i)] = std::min(out[static_cast<size_t>(i)], out[static_cast<size_t>(i - 1)]);
    const double after = svbrdf::ndfProjectedIntegral(out);
    if (after > 0 && before > 0)
      for (double& v : out) v *= before / after;
    return out;
  };
  b.ndf = remap(b.ndf);
  if (b.ndf_per_channel)
    for (auto& t : b.ndf_rgb) t = remap(t);
  if (b.shadowing_from_ndf) svbrdf::refreshShadowing(b);
}

svbrdf::Svbrdf tile(const svbrdf::Svbrdf& s, int nx, int ny, bool mirror) {
  validateSvbrdf(s, "tile");
  if (nx < 1 || ny < 1 || nx > 64 || ny > 64) throw InputError("tile", "nx/ny", "tile counts must be in 1..64");
  const int W = s.normals.cols, H = s.normals.rows;
  // Tiles of tiles multiply: the result is bounded like an imported image (2^26 pixels).
  const long long tw = static_cast<long long>(W) * nx, th = static_cast<long long>(H) * ny;
  if (tw * th > (1LL << 26))
    throw InputError("tile", "nx/ny", "the tiled maps would be " + std::to_string(tw) + "x" + std::to_string(th) +
                                          " pixels, more than 2^26 (8192x8192)");
  svbrdf::Svbrdf out;
  out.bases = s.bases;
  out.weights.create(H * ny, W * nx, s.weights.type());
  out.normals.create(H * ny, W * nx, CV_32FC3);
  for (int ty = 0; ty < ny; ++ty)
    for (int tx = 0; tx < nx; ++tx) {
      const bool fx = mirror && (tx % 2 == 1), fy = mirror && (ty % 2 == 1);
      cv::Mat w, n;
      if (!fx && !fy) {
        w = s.weights;
        n = s.normals;
      } else {
        const int code = fx && fy ? -1 : (fx ? 1 : 0);
        cv::flip(s.weights, w, code);  // into new buffers: never in place over the input
        cv::flip(s.normals, n, code);
        n.forEach<cv::Vec3f>([fx, fy](cv::Vec3f& v, const int*) {
          if (fx) v[0] = -v[0];
          if (fy) v[1] = -v[1];
        });
      }
      const cv::Rect dst(tx * W, ty * H, W, H);
      w.copyTo(out.weights(dst));
      n.copyTo(out.normals(dst));
    }
  return out;
}

void applyEdits(svbrdf::Svbrdf& s, const Json& doc, const std::string& file, const std::filesystem::path& base_dir) {
  const JsonRef root(doc, file);
  root.requireObject();
  const JsonRef edits = root["edits"];
  edits.requireArray();
  for (size_t e = 0; e < edits.size(); ++e) {
    const JsonRef ed = edits[e];
    ed.requireObject();
    const std::string op = ed["op"].str();
    const int K = s.K();
    if (op == "basis") {
      svbrdf::Basis& b = s.bases[static_cast<size_t>(basisIndex(ed["index"], K))];
      if (ed.has("diffuse_rgb")) b.diffuse_rgb = nonNegativeVec3(ed["diffuse_rgb"]);
      if (ed.has("fresnel_rgb")) b.fresnel_rgb = nonNegativeVec3(ed["fresnel_rgb"]);
      if (ed.has("specular")) {
        b.specular = ed["specular"].num();
        if (b.specular < 0) ed["specular"].fail("must be >= 0");
      }
      if (ed.has("specular_scale")) {
        const double f = ed["specular_scale"].num();
        if (f < 0) ed["specular_scale"].fail("must be >= 0");
        b.specular *= f;
      }
      if (ed.has("diffuse_scale")) {
        const double f = ed["diffuse_scale"].num();
        if (f < 0) ed["diffuse_scale"].fail("must be >= 0");
        b.diffuse_rgb *= f;
      }
      const double sc = ed.numOr("ndf_theta_scale", 1.0), sh = ed.numOr("ndf_shift_deg", 0.0);
      if (sc <= 0) ed["ndf_theta_scale"].fail("must be positive");
      if (sh < 0 || sh >= 90) ed["ndf_shift_deg"].fail("must be in [0, 90)");
      if (sc != 1.0 || sh != 0.0) editNdf(b, sc, sh);
    } else if (op == "swap_bases") {
      const int a = basisIndex(ed["a"], K), b = basisIndex(ed["b"], K);
      std::swap(s.bases[static_cast<size_t>(a)], s.bases[static_cast<size_t>(b)]);
    } else if (op == "replace_basis") {
      const int k = basisIndex(ed["index"], K);
      if (ed.has("basis")) {
        const Json wrapped{{"bases", Json::array({ed["basis"].raw()})}};
        s.bases[static_cast<size_t>(k)] = svbrdf::basesFromJson(JsonRef(wrapped, file + " " + ed["basis"].pointer())).at(0);
      } else {
        std::filesystem::path from = ed["from"].str();
        if (from.is_relative()) from = base_dir / from;
        if (!std::filesystem::exists(from)) ed["from"].fail("file not found: " + from.string());
        const Json other = readJsonFile(from);
        const auto bases = svbrdf::basesFromJson(JsonRef(other, from.string()));
        const long long fi = ed.has("from_index") ? ed["from_index"].integer() : 0;
        if (fi < 0 || fi >= static_cast<long long>(bases.size()))
          ed["from_index"].fail("out of range (" + from.string() + " has " + std::to_string(bases.size()) + " bases)");
        s.bases[static_cast<size_t>(k)] = bases[static_cast<size_t>(fi)];
      }
    } else if (op == "normals") {
      const std::string mode = ed["mode"].str();
      if (mode == "flat") flattenNormals(s);
      else if (mode == "scale_slopes") {
        const double sx = ed.numOr("scale_x", 1.0), sy = ed.numOr("scale_y", 1.0);
        if (sx < 0) ed["scale_x"].fail("must be >= 0");
        if (sy < 0) ed["scale_y"].fail("must be >= 0");
        scaleNormalSlopes(s, sx, sy);
      } else if (mode == "smooth") {
        const double sigma = ed["sigma_px"].num();
        if (sigma <= 0 || sigma > 256) ed["sigma_px"].fail("must be in (0, 256] pixels");
        smoothNormals(s, sigma);
      } else {
        ed["mode"].fail("expected \"flat\", \"scale_slopes\" or \"smooth\", found \"" + mode + "\"");
      }
    } else if (op == "weights") {
      const std::string mode = ed["mode"].str();
      if (K < 2) ed["op"].fail("weight edits need at least two bases (the SVBRDF has " + std::to_string(K) + ")");
      const int k = basisIndex(ed["basis"], K);
      if (mode == "threshold") {
        const double below = ed["below"].num();
        if (below < 0) ed["below"].fail("must be >= 0");
        double above = std::numeric_limits<double>::quiet_NaN();
        if (ed.has("above")) {
          above = ed["above"].num();
          if (!(above > below)) ed["above"].fail("must be greater than \"below\"");
        }
        thresholdWeights(s, k, below, above);
      } else if (mode == "paint") {
        const JsonRef strokes = ed["strokes"];
        strokes.requireArray();
        std::vector<WeightStroke> list;
        list.reserve(strokes.size());
        for (size_t i = 0; i < strokes.size(); ++i) {
          const JsonRef st = strokes[i];
          st.requireObject();
          WeightStroke w;
          w.x = st["x"].num();
          w.y = st["y"].num();
          w.radius_px = st["radius_px"].num();
          if (w.radius_px <= 0) st["radius_px"].fail("must be > 0");
          w.value = st.numOr("value", 1.0);
          if (w.value < 0 || w.value > 1) st["value"].fail("must be in [0, 1]");
          list.push_back(w);
        }
        paintWeights(s, k, list);
      } else {
        ed["mode"].fail("expected \"threshold\" or \"paint\", found \"" + mode + "\"");
      }
    } else if (op == "tile") {
      const long long nx = ed["nx"].integer(), ny = ed["ny"].integer();
      if (nx < 1 || nx > 64) ed["nx"].fail("must be in 1..64");
      if (ny < 1 || ny > 64) ed["ny"].fail("must be in 1..64");
      bool mirror = true;
      if (ed.has("mirror")) mirror = ed["mirror"].boolean();
      s = tile(s, static_cast<int>(nx), static_cast<int>(ny), mirror);
    } else {
      ed["op"].fail("unknown operation \"" + op + "\" (" + kOps + ")");
    }
  }
}

void applyEditFile(svbrdf::Svbrdf& s, const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw IoError(path.string(), "", "edit file not found");
  const Json doc = readJsonFile(path);
  applyEdits(s, doc, path.string(), path.parent_path());
}

}  // namespace md::relight

namespace md::relight {

std::filesystem::path sessionEditsPath(const std::filesystem::path& session_dir) {
  return session_dir / "results" / "edits.json";
}

void checkEditListShape(const Json& doc, const std::string& file) {
  const JsonRef root(doc, file);
  root.requireObject();
  const JsonRef edits = root["edits"];
  edits.requireArray();
  for (size_t e = 0; e < edits.size(); ++e) {
    edits[e].requireObject();
    const std::string op = edits[e]["op"].str();
    if (!knownOp(op)) edits[e]["op"].fail("unknown operation \"" + op + "\" (" + kOps + ")");
  }
}

Json loadEditList(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) return Json{{"edits", Json::array()}};
  Json doc = readJsonFile(path);
  checkEditListShape(doc, path.string());
  return doc;
}

void saveEditList(const std::filesystem::path& path, const Json& doc) {
  checkEditListShape(doc, path.string());
  writeJsonFile(path, doc);
}

void saveSessionEdits(const std::filesystem::path& session_dir, const Json& doc) {
  const Session s = Session::open(session_dir, Session::Mode::ReadWrite);
  const SessionLock lock = s.lockForWriting("edit materials");
  std::filesystem::create_directories(s.resultsDir());
  saveEditList(sessionEditsPath(session_dir), doc);
}

}  // namespace md::relight
