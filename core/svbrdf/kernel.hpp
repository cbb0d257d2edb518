#pragma once
// Internal: the fit's tabulated per-pixel shading kernel (not part of the public API).
// The NDF D(theta_h) and the APS G1(theta) of each basis are resampled on a grid in
// u = sqrt(1 - cos theta) (nearly uniform in theta, 0.08 degree steps near the pole), so the inner
// loop over lights needs no acos: u = sqrt(1 - n.h) is one sqrt. The tables of all K bases are
// interleaved (entry j of basis k at j*K + k) so one light's K look-ups share a cache line; the
// arithmetic over lights is done with Eigen arrays (SIMD).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/svbrdf/model.hpp"

namespace md::svbrdf::detail {

inline constexpr int kLutN = 1024;
inline constexpr double kInvPi = 0.31830988618379067154;
inline constexpr int kMaxK = 16;

using ArrayXf = Eigen::ArrayXf;

// The tables are per *lobe*: a paper-model basis has one lobe (its NDF), a per-channel basis
// (Basis::ndf_per_channel) three, one per colour channel. Shading produces one specular term per
// lobe; channel c of basis k sees lobe lobeOf[k][c] (the same lobe for all three channels of a
// paper-model basis), coloured by fresnel[k][c].
inline constexpr int kMaxLobes = 3 * kMaxK;

struct LutSet {
  int K = 0;
  int nLobes = 0;
  std::vector<float> D;   // (kLutN + 2) * nLobes: D(theta(u)) * specular
  std::vector<float> G1;  // (kLutN + 2) * nLobes: APS G1(theta(u)) (1 for V-groove bases)
  std::vector<char> aps;  // per lobe
  int lobeOf[kMaxK][3] = {};     // the lobe channel c of basis k sees
  float diffuse[kMaxK][3] = {};  // rho_d / pi
  float fresnel[kMaxK][3] = {};
  float ambient[kMaxK][3] = {};  // ambient_rgb / pi (response to the stray light)
  float fslope[kMaxLobes] = {};  // Basis::fresnel_slope of each lobe's basis
  bool anyVgroove = false;
  bool anyAmbient = false;
  bool anySlope = false;

  LutSet() = default;
  explicit LutSet(const std::vector<Basis>& bases) {
    K = static_cast<int>(bases.size());
    if (K > kMaxK) throw std::invalid_argument("svbrdf kernel: at most 16 bases");
    nLobes = 0;
    for (const Basis& b : bases) nLobes += b.ndf_per_channel ? 3 : 1;
    D.assign(size_t(kLutN + 2) * nLobes, 0.0f);
    G1.assign(size_t(kLutN + 2) * nLobes, 1.0f);
    aps.assign(nLobes, 0);
    int j = 0;
    for (int k = 0; k < K; ++k) {
      const Basis& b = bases[k];
      anyVgroove |= !b.shadowing_from_ndf;
      const int nl = b.ndf_per_channel ? 3 : 1;
      for (int c = 0; c < 3; ++c) lobeOf[k][c] = j + (nl == 1 ? 0 : c);
      for (int q = 0; q < nl; ++q, ++j) {
        aps[j] = b.shadowing_from_ndf;
        fslope[j] = static_cast<float>(b.fresnel_slope);
        anySlope |= b.fresnel_slope != 0;
        const auto& nd = ndfTable(b, nl == 1 ? 0 : q);
        const auto& sh = shadowingTable(b, nl == 1 ? 0 : q);
        for (int i = 0; i <= kLutN + 1; ++i) {
          const double u = std::min(1.0, double(i) / kLutN);
          const double theta = std::acos(std::clamp(1.0 - u * u, -1.0, 1.0));
          D[size_t(i) * nLobes + j] = static_cast<float>(tableAt(nd, theta) * b.specular);
          G1[size_t(i) * nLobes + j] = static_cast<float>(b.shadowing_from_ndf ? tableAt(sh, theta) : 1.0);
        }
      }
      for (int c = 0; c < 3; ++c) {
        diffuse[k][c] = static_cast<float>(b.diffuse_rgb[c] * kInvPi);
        fresnel[k][c] = static_cast<float>(b.fresnel_rgb[c]);
        ambient[k][c] = static_cast<float>(b.ambient_rgb[c] * kInvPi);
        anyAmbient |= b.ambient_rgb[c] != 0;
      }
    }
  }
};

// Per-pixel light geometry (structure of arrays over the source's lights).
struct PixelGeometry {
  int L = 0;
  ArrayXf ix, iy, iz;  // unit direction to the light
  ArrayXf hx, hy, hz;  // half vector with the view
  ArrayXf oh;          // o.h
  ArrayXf EPhi[3];     // falloff * intensity per channel
  ArrayXf S[3];        // stray irradiance per channel (same units as EPhi; 0 without a stray model)
  void resize(int n) {
    L = n;
    for (auto* v : {&ix, &iy, &iz, &hx, &hy, &hz, &oh, &EPhi[0], &EPhi[1], &EPhi[2], &S[0], &S[1], &S[2]})
      v->resize(n);
  }
};

struct LightTable {
  bool directional = false;
  std::vector<Eigen::Vector3d> pos_or_dir;
  std::vector<Eigen::Vector3f> intensity;  // RGB
  double ref2 = 1600.0;                    // reference_distance^2
  Eigen::Vector3d view{0, 0, 1};
  // Stray light per light (RGB irradiance of the dome's diffuse stray light, uniform over the
  // field and unshadowed; empty = none): stray fraction(theta_l) * cos(theta_l) * falloff * intensity.
  std::vector<Eigen::Vector3f> stray;

  // Structure-of-arrays copies of the above for computeGeometry (call prepare() after filling the
  // vectors; computeGeometry refuses a table whose copies are stale).
  Eigen::ArrayXd px, py, pz;
  Eigen::ArrayXf I[3], Sa[3];
  void prepare() {
    const int L = static_cast<int>(pos_or_dir.size());
    px.resize(L), py.resize(L), pz.resize(L);
    for (int c = 0; c < 3; ++c) I[c].resize(L), Sa[c] = Eigen::ArrayXf::Zero(L);
    for (int l = 0; l < L; ++l) {
      px[l] = pos_or_dir[l].x(), py[l] = pos_or_dir[l].y(), pz[l] = pos_or_dir[l].z();
      for (int c = 0; c < 3; ++c) {
        I[c][l] = intensity[l][c];
        if (!stray.empty()) Sa[c][l] = stray[l][c];
      }
    }
  }
  bool prepared() const { return px.size() == static_cast<Eigen::Index>(pos_or_dir.size()) && px.size() > 0; }
};

inline void computeGeometry(const LightTable& lt, const Eigen::Vector3d& p, PixelGeometry& g) {
  const int L = static_cast<int>(lt.pos_or_dir.size());
  if (!lt.prepared()) throw std::logic_error("svbrdf kernel: LightTable::prepare() was not called");
  if (g.L != L) g.resize(L);
  // vectorised: differences in double (40 mm against microns), the rest in float
  const Eigen::Vector3f o = lt.view.cast<float>();
  ArrayXf E;
  if (lt.directional) {
    g.ix = lt.px.cast<float>();
    g.iy = lt.py.cast<float>();
    g.iz = lt.pz.cast<float>();
    E = ArrayXf::Ones(L);
  } else {
    g.ix = (lt.px - p.x()).cast<float>();
    g.iy = (lt.py - p.y()).cast<float>();
    g.iz = (lt.pz - p.z()).cast<float>();
    const ArrayXf r2 = g.ix.square() + g.iy.square() + g.iz.square();
    const ArrayXf inv = r2.sqrt().inverse();
    g.ix *= inv;
    g.iy *= inv;
    g.iz *= inv;
    E = float(lt.ref2) * inv.square();
  }
  g.hx = g.ix + o.x();
  g.hy = g.iy + o.y();
  g.hz = g.iz + o.z();
  const ArrayXf hn = (g.hx.square() + g.hy.square() + g.hz.square()).sqrt();
  const auto ok = hn > 1e-12f;
  const ArrayXf ih = ok.select(hn.inverse(), 0.0f);
  g.hx = ok.select(g.hx * ih, o.x());
  g.hy = ok.select(g.hy * ih, o.y());
  g.hz = ok.select(g.hz * ih, o.z());
  g.oh = o.x() * g.hx + o.y() * g.hy + o.z() * g.hz;
  for (int c = 0; c < 3; ++c) {
    g.EPhi[c] = E * lt.I[c];
    g.S[c] = lt.Sa[c];
  }
}

// Per-lobe shading terms for one normal over all lights of a pixel:
//   ni[l]            = max(0, n.i)
//   spec[j*L + l]    = specular * D_j(h) G_j phi_j / (4 n.o)   (the cosine n.i cancels; 0 where n.i <= 0;
//                      phi_j = 1 + fresnel_slope_j (1 - o.h), Fresnel's theta_d factor, independent of n)
// so that the radiance of basis k in channel c is  EPhi_c[l] (diffuse_kc ni + F_kc spec_j), j = lobeOf[k][c].
struct Shading {
  ArrayXf ni, nh, uh, ui;
  std::vector<float> spec;
};

inline void lerpIndex(float u, int& i, float& f) {
  float x = std::clamp(u * kLutN, 0.0f, float(kLutN));
  i = static_cast<int>(x);
  f = x - i;
}

// shadeBases plus the derivatives of ni and spec with respect to the two tangent-plane parameters
// (a, b) of n(a, b) = normalize(n + a t1 + b t2) at a = b = 0 (t1, t2 unit, orthogonal to n and to
// each other), for the normal step's analytic Jacobian:
//   dni_a[l] = d max(0, n.i)/da,   dspec_a[k*L + l] = d spec_k / da   (and the same for b).
// The tables are piecewise linear in u = sqrt(1 - cos): d/da of a table value is its cell's slope
// times du/da = -(d cos/da) / (2u); u is kept >= 1e-4 so the step stays bounded where the table is
// flat (the NDF is constant below 0.5 degrees, so its first cells have zero slope). The V-groove
// term is differentiated through whichever of its three branches is active.
struct ShadingD : Shading {
  ArrayXf dni_a, dni_b;
  std::vector<float> dspec_a, dspec_b;
};

// One body for both: kDeriv adds the derivatives (then `s` is a ShadingD and t1, t2 are used).
template <bool kDeriv, class S>
inline void shadeImpl(const LutSet& luts, const PixelGeometry& g, const Eigen::Vector3f& n, const Eigen::Vector3f& o,
                      const Eigen::Vector3f& t1, const Eigen::Vector3f& t2, S& s) {
  const int L = g.L;
  const int K = luts.nLobes;  // the loops below run over lobes (one per basis for the paper's model)
  s.spec.resize(size_t(K) * L);
  const float noRaw = n.dot(o);
  const float no = std::max(1e-3f, noRaw);
  const float inv4no = 0.25f / no;
  const ArrayXf niRaw = n.x() * g.ix + n.y() * g.iy + n.z() * g.iz;
  s.ni = niRaw.max(0.0f);
  s.nh = (n.x() * g.hx + n.y() * g.hy + n.z() * g.hz).min(1.0f);
  s.uh = (1.0f - s.nh).max(0.0f).sqrt();
  s.ui = (1.0f - s.ni).max(0.0f).sqrt();
  constexpr float kN = float(kLutN);
  constexpr float kUMin = 1e-4f;
  // derivative terms (unused when !kDeriv; the compiler drops them)
  float dnoA = 0, dnoB = 0, dinvA = 0, dinvB = 0;
  ArrayXf thA, thB;
  if constexpr (kDeriv) {
    s.dspec_a.resize(size_t(K) * L);
    s.dspec_b.resize(size_t(K) * L);
    dnoA = noRaw > 1e-3f ? t1.dot(o) : 0.0f;  // 0 where the clamp is active
    dnoB = noRaw > 1e-3f ? t2.dot(o) : 0.0f;
    dinvA = -inv4no / no * dnoA;
    dinvB = -inv4no / no * dnoB;
    thA = t1.x() * g.hx + t1.y() * g.hy + t1.z() * g.hz;
    thB = t2.x() * g.hx + t2.y() * g.hy + t2.z() * g.hz;
    s.dni_a = (niRaw > 0.0f).select(t1.x() * g.ix + t1.y() * g.iy + t1.z() * g.iz, 0.0f);
    s.dni_b = (niRaw > 0.0f).select(t2.x() * g.ix + t2.y() * g.iy + t2.z() * g.iz, 0.0f);
  }
  float g1o[kMaxLobes], dg1oA[kMaxLobes], dg1oB[kMaxLobes];
  {
    const float uo = std::sqrt(std::max(0.0f, 1.0f - no));
    int io;
    float fo;
    lerpIndex(uo, io, fo);
    const float duoScale = -1.0f / (2.0f * std::max(kUMin, uo));
    for (int k = 0; k < K; ++k) {
      const float a0 = luts.G1[size_t(io) * K + k], a1 = luts.G1[size_t(io + 1) * K + k];
      g1o[k] = a0 + fo * (a1 - a0);
      const float slope = io < kLutN ? (a1 - a0) * kN : 0.0f;
      dg1oA[k] = slope * duoScale * dnoA;
      dg1oB[k] = slope * duoScale * dnoB;
    }
  }
  const float* D = luts.D.data();
  const float* G1 = luts.G1.data();
  float* spec = s.spec.data();
  float* dsa = nullptr;
  float* dsb = nullptr;
  if constexpr (kDeriv) {
    dsa = s.dspec_a.data();
    dsb = s.dspec_b.data();
  }
  for (int l = 0; l < L; ++l) {
    const float ni = s.ni[l];
    const float nh = s.nh[l];
    if (ni <= 0.0f || nh <= 0.0f) {
      for (int k = 0; k < K; ++k) {
        spec[size_t(k) * L + l] = 0;
        if constexpr (kDeriv) dsa[size_t(k) * L + l] = dsb[size_t(k) * L + l] = 0;
      }
      continue;
    }
    const float uh = s.uh[l], ui = s.ui[l];
    int ih, ii;
    float fh, fi;
    lerpIndex(uh, ih, fh);
    lerpIndex(ui, ii, fi);
    const float* d0 = D + size_t(ih) * K;
    const float* g0 = G1 + size_t(ii) * K;
    // du/da for the half vector and the light, in table cells: -N (d cos/da) / (2u)
    float duhA = 0, duhB = 0, duiA = 0, duiB = 0;
    if constexpr (kDeriv) {
      const float hs = ih < kLutN ? -kN / (2.0f * std::max(kUMin, uh)) : 0.0f;
      const float is = ii < kLutN ? -kN / (2.0f * std::max(kUMin, ui)) : 0.0f;
      duhA = hs * thA[l], duhB = hs * thB[l];
      duiA = is * s.dni_a[l], duiB = is * s.dni_b[l];
    }
    float vg = 1.0f, dvgA = 0.0f, dvgB = 0.0f;
    if (luts.anyVgroove) {
      const float oh = std::max(1e-6f, g.oh[l]);
      const float m1 = 2 * nh * no / oh, m2 = 2 * nh * ni / oh;
      vg = std::min(1.0f, std::min(m1, m2));
      if constexpr (kDeriv) {
        if (m1 < 1.0f && m1 <= m2) {
          dvgA = 2 * (thA[l] * no + nh * dnoA) / oh;
          dvgB = 2 * (thB[l] * no + nh * dnoB) / oh;
        } else if (m2 < 1.0f) {
          dvgA = 2 * (thA[l] * ni + nh * s.dni_a[l]) / oh;
          dvgB = 2 * (thB[l] * ni + nh * s.dni_b[l]) / oh;
        }
      }
    }
    for (int k = 0; k < K; ++k) {
      const float dslope = d0[K + k] - d0[k];
      const float Dv = d0[k] + fh * dslope;
      const size_t j = size_t(k) * L + l;
      if (luts.aps[k]) {
        const float gslope = g0[K + k] - g0[k];
        const float gi = g0[k] + fi * gslope;
        const float G = g1o[k] * gi;
        spec[j] = Dv * G * inv4no;
        if constexpr (kDeriv) {
          const float dGA = dg1oA[k] * gi + g1o[k] * gslope * duiA;
          const float dGB = dg1oB[k] * gi + g1o[k] * gslope * duiB;
          dsa[j] = (dslope * duhA * G + Dv * dGA) * inv4no + Dv * G * dinvA;
          dsb[j] = (dslope * duhB * G + Dv * dGB) * inv4no + Dv * G * dinvB;
        }
      } else {
        spec[j] = Dv * vg * inv4no;
        if constexpr (kDeriv) {
          dsa[j] = (dslope * duhA * vg + Dv * dvgA) * inv4no + Dv * vg * dinvA;
          dsb[j] = (dslope * duhB * vg + Dv * dvgB) * inv4no + Dv * vg * dinvB;
        }
      }
    }
    if (luts.anySlope) {  // Fresnel's theta_d factor: the same for the lobe and its derivatives
      const float ud = 1.0f - g.oh[l];  // 1 - cos theta_d
      for (int k = 0; k < K; ++k) {
        const float phi = 1.0f + luts.fslope[k] * ud;
        const size_t j = size_t(k) * L + l;
        spec[j] *= phi;
        if constexpr (kDeriv) {
          dsa[j] *= phi;
          dsb[j] *= phi;
        }
      }
    }
  }
}

inline void shadeBases(const LutSet& luts, const PixelGeometry& g, const Eigen::Vector3f& n, const Eigen::Vector3f& o,
                       Shading& s) {
  shadeImpl<false>(luts, g, n, o, n, n, s);
}

inline void shadeBasesD(const LutSet& luts, const PixelGeometry& g, const Eigen::Vector3f& n,
                        const Eigen::Vector3f& o, const Eigen::Vector3f& t1, const Eigen::Vector3f& t2, ShadingD& s) {
  shadeImpl<true>(luts, g, n, o, t1, t2, s);
}

// Mixture prediction of one channel for weights w: EPhi_c (wd_c ni + sum_k wf_kc spec_k).
inline void mixturePrediction(const LutSet& luts, const PixelGeometry& g, const Shading& s, const double* w,
                              ArrayXf out[3]) {
  const int L = g.L;
  const int K = luts.K;
  for (int c = 0; c < 3; ++c) {
    float wd = 0;
    for (int k = 0; k < K; ++k) wd += float(w[k]) * luts.diffuse[k][c];
    out[c] = wd * s.ni;
    for (int k = 0; k < K; ++k) {
      const float wf = float(w[k]) * luts.fresnel[k][c];
      if (wf != 0) out[c] += wf * Eigen::Map<const ArrayXf>(s.spec.data() + size_t(luts.lobeOf[k][c]) * L, L);
    }
    out[c] *= g.EPhi[c];
    if (luts.anyAmbient) {
      float wa = 0;
      for (int k = 0; k < K; ++k) wa += float(w[k]) * luts.ambient[k][c];
      if (wa != 0) out[c] += wa * g.S[c];
    }
  }
}

}  // namespace md::svbrdf::detail
