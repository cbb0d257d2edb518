#include "core/relight/edits.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/relight/render.hpp"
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
      } else {
        ed["mode"].fail("expected \"flat\" or \"scale_slopes\", found \"" + mode + "\"");
      }
    } else if (op == "tile") {
      const long long nx = ed["nx"].integer(), ny = ed["ny"].integer();
      if (nx < 1 || nx > 64) ed["nx"].fail("must be in 1..64");
      if (ny < 1 || ny > 64) ed["ny"].fail("must be in 1..64");
      bool mirror = true;
      if (ed.has("mirror")) mirror = ed["mirror"].boolean();
      s = tile(s, static_cast<int>(nx), static_cast<int>(ny), mirror);
    } else {
      ed["op"].fail("unknown operation \"" + op + "\" (basis, swap_bases, replace_basis, normals, tile)");
    }
  }
}

void applyEditFile(svbrdf::Svbrdf& s, const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw IoError(path.string(), "", "edit file not found");
  const Json doc = readJsonFile(path);
  applyEdits(s, doc, path.string(), path.parent_path());
}

}  // namespace md::relight
