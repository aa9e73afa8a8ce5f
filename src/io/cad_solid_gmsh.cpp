// Solids of CAD files (STEP, BREP, IGES) through the Gmsh SDK's OpenCASCADE kernel: topology with
// Gmsh's tags, a conformal outward boundary triangulation from Gmsh's surface mesher, and a
// thread-safe SurfaceGeometry. Part of the module medmesh_cad (with cad_face_gmsh.cpp).
//
// Closest points: Gmsh's API is a process-wide singleton and not thread-safe, while the medial
// surface asks for 10^5-10^6 closest points from OpenMP threads. So planes, cylinders, cones,
// spheres and tori get an analytic model (frame and radii fitted to Gmsh evaluations of the face,
// checked at sample points of its parameter range; (u, v) are Gmsh's own parameters), queried
// without Gmsh. Trimming: the exact foot on the untrimmed surface is used when it lies on the
// face (within the face's mesh tolerance of its triangles); otherwise the closest point on the
// face's triangles (bounding-volume hierarchy) is snapped onto the exact surface. Other faces
// (B-splines, surfaces of revolution, faces whose fit failed) ask Gmsh under the module's mutex,
// re-importing the file into its own named model if another caller has replaced it.

#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <new>
#include <thread>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "geometry/closed_surface.hpp"
#include "geometry/solid.hpp"
#include "geometry/triangle_bvh.hpp"
#include "core/byte_codec.hpp"
#include "core/child_process.hpp"
#include "geometry/curvature_size.hpp"
#include "io/gmsh_curvature_sizes.hpp"
#include "io/gmsh_session.hpp"

namespace medmesh::gmsh_io {
namespace {

constexpr double kPi = std::numbers::pi;

Vec3 value_at(int dim, int tag, std::vector<double> param) {
  std::vector<double> xyz;
  gmsh::model::getValue(dim, tag, param, xyz);
  if (xyz.size() < 3) throw InternalError("Gmsh returned no point for entity (" + std::to_string(dim) + ", " + std::to_string(tag) + ")");
  return {xyz[0], xyz[1], xyz[2]};
}

void derivative_at(int tag, double u, double v, Vec3& du, Vec3& dv) {
  std::vector<double> d;
  gmsh::model::getDerivative(2, tag, {u, v}, d);
  if (d.size() < 6) throw InternalError("Gmsh returned no derivative for surface " + std::to_string(tag));
  du = {d[0], d[1], d[2]};
  dv = {d[3], d[4], d[5]};
}

/// Wraps a periodic parameter into the period centred on the face's parameter range.
double wrap(double t, double lo, double hi) {
  double start = 0.5 * (lo + hi) - kPi;
  return t - 2 * kPi * std::floor((t - start) / (2 * kPi));
}

SurfaceKind kind_of(const std::string& type) {
  if (type == "Plane") return SurfaceKind::Plane;
  if (type == "Cylinder") return SurfaceKind::Cylinder;
  if (type == "Cone") return SurfaceKind::Cone;
  if (type == "Sphere") return SurfaceKind::Sphere;
  if (type == "Torus") return SurfaceKind::Torus;
  if (type.find("BSpline") != std::string::npos || type.find("Bezier") != std::string::npos) return SurfaceKind::BSpline;
  return SurfaceKind::Other;
}

/// Analytic model of one face, in Gmsh's (u, v).
///  plane:  P = O + (u - um) X + (v - vm) Y
///  linear revolution (cylinder, cone): P = O + v zs Z + (rho0 + v s) e(u), e(u) = cos u X + sin u Y
///  circle revolution (sphere, torus):  P = O + (rc + r cos v) e(u) + r sin v Z
struct Analytic {
  enum Type { None, Plane, Linear, Circle } type = None;
  Vec3 O, X, Y, Z;
  double um = 0, vm = 0;
  double rho0 = 0, s = 0, zs = 1;
  double rc = 0, r = 0;
  double u0 = 0, u1 = 0, v0 = 0, v1 = 0;
  bool v_periodic = false;

  Vec3 e(double u) const { return X * std::cos(u) + Y * std::sin(u); }

  /// Point at (u, v) and the model's unit normal (sign not yet oriented).
  Vec3 eval(double u, double v, Vec3* n) const {
    switch (type) {
      case Plane:
        if (n) *n = normalized(cross(X, Y));
        return O + X * (u - um) + Y * (v - vm);
      case Linear: {
        double rho = rho0 + v * s;
        Vec3 ev = e(u);
        if (n) *n = normalized(ev * zs - Z * s) * (rho < 0 ? -1.0 : 1.0);
        return O + Z * (v * zs) + ev * rho;
      }
      case Circle: {
        Vec3 ev = e(u);
        if (n) *n = ev * std::cos(v) + Z * std::sin(v);
        return O + ev * (rc + r * std::cos(v)) + Z * (r * std::sin(v));
      }
      default:
        return {};
    }
  }

  /// The foot of p on the untrimmed surface (the global closest point), with its parameters.
  Vec3 project(const Vec3& p, double& u, double& v, Vec3* n) const {
    if (type == Plane) {
      Vec3 d = p - O;
      double a = dot(X, X), b = dot(X, Y), c = dot(Y, Y), det = a * c - b * b;
      double px = dot(d, X), py = dot(d, Y);
      u = um + (c * px - b * py) / det;
      v = vm + (a * py - b * px) / det;
      return eval(u, v, n);
    }
    Vec3 d = p - O;
    double z = dot(d, Z);
    Vec3 w = d - Z * z;
    double rho_p = norm(w);
    u = rho_p > 1e-300 ? std::atan2(dot(w, Y), dot(w, X)) : 0.5 * (u0 + u1);
    if (type == Linear) {
      double den = s * s + zs * zs;
      double va = ((rho_p - rho0) * s + z * zs) / den;
      double ra = rho0 + va * s, da = (rho_p - ra) * (rho_p - ra) + (z - va * zs) * (z - va * zs);
      v = va;
      if (s != 0) {  // the other nappe of a cone, through the axis
        double vb = ((-rho_p - rho0) * s + z * zs) / den;
        double rb = rho0 + vb * s, db = (-rho_p - rb) * (-rho_p - rb) + (z - vb * zs) * (z - vb * zs);
        if (db < da) {
          v = vb;
          u += kPi;
        }
      }
    } else {
      v = std::atan2(z, rho_p - rc);
      if (v_periodic) v = wrap(v, v0, v1);
    }
    u = wrap(u, u0, u1);
    return eval(u, v, n);
  }
};

// Fits the analytic model of surface `tag` of the given kind from Gmsh evaluations and checks it
// at a grid of checks x checks parameter points; returns a model of type None when it does not fit.
Analytic fit_analytic(int tag, SurfaceKind kind, double tolerance, int checks = 5) {
  Analytic a;
  std::vector<double> lo, hi;
  gmsh::model::getParametrizationBounds(2, tag, lo, hi);
  if (lo.size() < 2 || hi.size() < 2) return a;
  a.u0 = lo[0], a.u1 = hi[0], a.v0 = lo[1], a.v1 = hi[1];
  a.um = 0.5 * (a.u0 + a.u1), a.vm = 0.5 * (a.v0 + a.v1);
  auto rotate_to_zero = [&](double ua, Vec3 Xa, Vec3 Ya) {
    a.X = Xa * std::cos(ua) - Ya * std::sin(ua);
    a.Y = Xa * std::sin(ua) + Ya * std::cos(ua);
  };
  Vec3 du, dv;
  switch (kind) {
    case SurfaceKind::Plane:
      a.type = Analytic::Plane;
      a.O = value_at(2, tag, {a.um, a.vm});
      derivative_at(tag, a.um, a.vm, a.X, a.Y);
      if (!(norm(cross(a.X, a.Y)) > 0)) return {};
      break;
    case SurfaceKind::Cylinder:
    case SurfaceKind::Cone: {
      a.type = Analytic::Linear;
      double ua = a.u0, vr = a.vm;
      Vec3 A = value_at(2, tag, {ua, vr}), B = value_at(2, tag, {ua + kPi, vr});
      double rho = 0.5 * dist(A, B);
      for (double vt : {a.v0, a.v1}) {  // a reference circle away from a cone's apex
        if (rho > 1e-6 * tolerance) break;
        vr = vt;
        A = value_at(2, tag, {ua, vr});
        B = value_at(2, tag, {ua + kPi, vr});
        rho = 0.5 * dist(A, B);
      }
      if (!(rho > 0)) return {};
      Vec3 C = (A + B) * 0.5, Xa = (A - C) / rho;
      derivative_at(tag, ua, vr, du, dv);
      Vec3 Ya = du / rho;
      a.s = dot(dv, Xa);
      Vec3 Zc = dv - Xa * a.s;
      a.zs = norm(Zc);
      if (!(a.zs > 0)) return {};
      a.Z = Zc / a.zs;
      rotate_to_zero(ua, Xa, Ya);
      a.O = C - a.Z * (vr * a.zs);
      a.rho0 = rho - vr * a.s;
      if (kind == SurfaceKind::Cylinder) a.s = 0, a.rho0 = rho;
      break;
    }
    case SurfaceKind::Sphere:
    case SurfaceKind::Torus: {
      a.type = Analytic::Circle;
      a.v_periodic = kind == SurfaceKind::Torus;
      double ua = a.u0;
      Vec3 A = value_at(2, tag, {ua, 0.0}), B = value_at(2, tag, {ua + kPi, 0.0});
      double rho = 0.5 * dist(A, B);
      if (!(rho > 0)) return {};
      a.O = (A + B) * 0.5;
      Vec3 Xa = (A - a.O) / rho;
      derivative_at(tag, ua, 0.0, du, dv);
      Vec3 Ya = du / rho;
      Vec3 D = value_at(2, tag, {ua, kPi / 2}) - a.O;
      a.rc = kind == SurfaceKind::Sphere ? 0.0 : dot(D, Xa);
      Vec3 Zr = D - Xa * a.rc;
      a.r = norm(Zr);
      if (!(a.r > 0)) return {};
      a.Z = Zr / a.r;
      rotate_to_zero(ua, Xa, Ya);
      break;
    }
    default:
      return {};
  }
  // The model must reproduce Gmsh's points over the face's parameter range.
  const int n = checks;
  std::vector<double> params;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      params.push_back(a.u0 + (a.u1 - a.u0) * (i + 0.37) / n);
      params.push_back(a.v0 + (a.v1 - a.v0) * (j + 0.41) / n);
    }
  std::vector<double> xyz;
  gmsh::model::getValue(2, tag, params, xyz);
  if (xyz.size() != 3 * static_cast<std::size_t>(n * n)) return {};
  for (int k = 0; k < n * n; ++k) {
    Vec3 g{xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]};
    double u = params[2 * k], v = params[2 * k + 1];
    if (!(dist(a.eval(u, v, nullptr), g) <= tolerance)) return {};
    // and the projection must give back the same parameters (up to the period)
    double pu, pv;
    Vec3 f = a.project(g, pu, pv, nullptr);
    if (!(dist(f, g) <= tolerance)) return {};
  }
  return a;
}

/// The analytic model of a face whose type Gmsh does not name as one (a B-spline, an extrusion or
/// revolution surface, ...) but that is a plane, cylinder, cone, sphere or torus in Gmsh's own
/// (u, v) all the same, as STEP writers often store them (a cylinder as the linear extrusion of a
/// circle): the first kind whose model reproduces Gmsh's points within `tolerance` on a 9 x 9
/// grid of parameters (denser than for a named type: here nothing but the check says the kind).
/// `kind` receives it; a model of type None (kind unchanged) if none fits.
Analytic recognise_analytic(int tag, double tolerance, SurfaceKind& kind) {
  for (SurfaceKind k : {SurfaceKind::Plane, SurfaceKind::Cylinder, SurfaceKind::Cone, SurfaceKind::Sphere, SurfaceKind::Torus}) {
    Analytic a;
    try {
      a = fit_analytic(tag, k, tolerance, 9);
    } catch (...) {
      a = {};
    }
    if (a.type != Analytic::None) {
      kind = k;
      return a;
    }
  }
  return {};
}

/// A free-form face (B-spline, surface of revolution, ...) as a bicubic Hermite surface over a
/// grid of Gmsh's (u, v), with Gmsh's exact points, first and mixed derivatives at the grid
/// nodes: evaluated without Gmsh (thread-safe, a few hundred ns), accurate to O(h^4), and
/// checked against Gmsh at the cell centres when built.
struct SampledSurface {
  int nu = 0, nv = 0;  // cells per direction
  double u0 = 0, u1 = 0, v0 = 0, v1 = 0, hu = 0, hv = 0;
  bool u_periodic = false, v_periodic = false;
  std::vector<Vec3> P, Pu, Pv, Puv;  // (nu + 1) x (nv + 1), index i * (nv + 1) + j
  TriangleBVH grid;                  // two triangles per cell, for a starting (u, v)

  bool empty() const { return nu == 0; }
  int at(int i, int j) const { return i * (nv + 1) + j; }

  static void basis(double s, double h[2], double g[2], double dh[2], double dg[2], double ddh[2], double ddg[2]) {
    double s2 = s * s, s3 = s2 * s;
    h[0] = 2 * s3 - 3 * s2 + 1, h[1] = -2 * s3 + 3 * s2;
    g[0] = s3 - 2 * s2 + s, g[1] = s3 - s2;
    dh[0] = 6 * s2 - 6 * s, dh[1] = -6 * s2 + 6 * s;
    dg[0] = 3 * s2 - 4 * s + 1, dg[1] = 3 * s2 - 2 * s;
    ddh[0] = 12 * s - 6, ddh[1] = -12 * s + 6;
    ddg[0] = 6 * s - 4, ddg[1] = 6 * s - 2;
  }
  void clamp_param(double& u, double& v) const {
    if (u_periodic) u = u0 + std::fmod(std::fmod(u - u0, u1 - u0) + (u1 - u0), u1 - u0);
    if (v_periodic) v = v0 + std::fmod(std::fmod(v - v0, v1 - v0) + (v1 - v0), v1 - v0);
    u = std::clamp(u, u0, u1);
    v = std::clamp(v, v0, v1);
  }
  /// Point and derivatives (first; second if asked) at (u, v), clamped into the range.
  Vec3 eval(double u, double v, Vec3* su = nullptr, Vec3* sv = nullptr, Vec3* suu = nullptr, Vec3* svv = nullptr,
            Vec3* suv = nullptr) const {
    int i = std::clamp(static_cast<int>(std::floor((u - u0) / hu)), 0, nu - 1);
    int j = std::clamp(static_cast<int>(std::floor((v - v0) / hv)), 0, nv - 1);
    double s = (u - (u0 + i * hu)) / hu, t = (v - (v0 + j * hv)) / hv;
    double hs[2], gs[2], dhs[2], dgs[2], ddhs[2], ddgs[2], ht[2], gt[2], dht[2], dgt[2], ddht[2], ddgt[2];
    basis(s, hs, gs, dhs, dgs, ddhs, ddgs);
    basis(t, ht, gt, dht, dgt, ddht, ddgt);
    Vec3 p, pu, pv, puu, pvv, puv;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        int k = at(i + a, j + b);
        // value terms: f(s) f(t) with f in {h, g}, weights P, hu Pu, hv Pv, hu hv Puv
        const Vec3 c0 = P[k], c1 = Pu[k] * hu, c2 = Pv[k] * hv, c3 = Puv[k] * (hu * hv);
        p = p + c0 * (hs[a] * ht[b]) + c1 * (gs[a] * ht[b]) + c2 * (hs[a] * gt[b]) + c3 * (gs[a] * gt[b]);
        pu = pu + c0 * (dhs[a] * ht[b]) + c1 * (dgs[a] * ht[b]) + c2 * (dhs[a] * gt[b]) + c3 * (dgs[a] * gt[b]);
        pv = pv + c0 * (hs[a] * dht[b]) + c1 * (gs[a] * dht[b]) + c2 * (hs[a] * dgt[b]) + c3 * (gs[a] * dgt[b]);
        if (suu) {
          puu = puu + c0 * (ddhs[a] * ht[b]) + c1 * (ddgs[a] * ht[b]) + c2 * (ddhs[a] * gt[b]) + c3 * (ddgs[a] * gt[b]);
          pvv = pvv + c0 * (hs[a] * ddht[b]) + c1 * (gs[a] * ddht[b]) + c2 * (hs[a] * ddgt[b]) + c3 * (gs[a] * ddgt[b]);
          puv = puv + c0 * (dhs[a] * dht[b]) + c1 * (dgs[a] * dht[b]) + c2 * (dhs[a] * dgt[b]) + c3 * (dgs[a] * dgt[b]);
        }
      }
    if (su) *su = pu / hu;
    if (sv) *sv = pv / hv;
    if (suu) *suu = puu / (hu * hu), *svv = pvv / (hv * hv), *suv = puv / (hu * hv);
    return p;
  }
  /// The (u, v) of the grid point nearest to q (linear within the grid's triangles).
  void start(const Vec3& q, double& u, double& v) const {
    TriangleBVH::Hit h = grid.closest(q);
    const auto& t = grid.triangles()[h.triangle];
    u = v = 0;
    for (int k = 0; k < 3; ++k) {
      int i = t[k] / (nv + 1), j = t[k] % (nv + 1);
      u += h.bary[k] * (u0 + i * hu);
      v += h.bary[k] * (v0 + j * hv);
    }
  }
  /// Newton's method for the closest point to p from (u, v) (a local minimum of the distance).
  Vec3 project(const Vec3& p, double& u, double& v) const {
    Vec3 x;
    for (int it = 0; it < 30; ++it) {
      Vec3 su, sv, suu, svv, suv;
      x = eval(u, v, &su, &sv, &suu, &svv, &suv);
      Vec3 r = x - p;
      double gu = dot(r, su), gv = dot(r, sv);
      double a = dot(su, su) + dot(r, suu), b = dot(su, sv) + dot(r, suv), c = dot(sv, sv) + dot(r, svv);
      double det = a * c - b * b;
      if (!(det > 0 && a > 0)) {  // not convex here: Gauss-Newton
        a = dot(su, su), b = dot(su, sv), c = dot(sv, sv);
        det = a * c - b * b;
        if (!(det > 0)) break;
      }
      double du = -(c * gu - b * gv) / det, dv = -(a * gv - b * gu) / det;
      // Accept only steps that do not increase the distance (halved otherwise); the step is
      // halved before wrapping, so that it may cross the seam of a periodic direction.
      double d0 = dot(r, r), scale = 1, nu_ = u, nv_ = v;
      for (int half = 0; half < 12; ++half, scale *= 0.5) {
        nu_ = u + scale * du, nv_ = v + scale * dv;
        clamp_param(nu_, nv_);
        Vec3 y = eval(nu_, nv_);
        if (dot(y - p, y - p) <= d0) break;
      }
      // The actual move (0 when clamped at the range's border; across a seam, the short way).
      double mu = std::fabs(nu_ - u), mv = std::fabs(nv_ - v);
      if (u_periodic) mu = std::min(mu, (u1 - u0) - mu);
      if (v_periodic) mv = std::min(mv, (v1 - v0) - mv);
      u = nu_, v = nv_;
      if (mu / (u1 - u0) + mv / (v1 - v0) < 1e-13) break;
    }
    return eval(u, v);
  }
};

/// Samples surface `tag` on a grid fine enough that the Hermite surface matches Gmsh within
/// `tolerance` at the cell centres and edge midpoints; empty if no grid up to 512 x 512 does.
/// (Most faces pass by 128. A sphere scaled into a B-spline converges only as h^2 by its poles,
/// and passes at 512; without the grid every closest point is an OpenCASCADE projection, about
/// 1 ms each and serialised: 15 s of sampling and 98 s of refinement on an ellipsoid.)
SampledSurface sample_surface(int tag, double tolerance) {
  std::vector<double> lo, hi;
  gmsh::model::getParametrizationBounds(2, tag, lo, hi);
  if (lo.size() < 2 || hi.size() < 2 || !(hi[0] > lo[0]) || !(hi[1] > lo[1])) return {};
  for (int n : {32, 64, 128, 256, 512}) {
    SampledSurface S;
    S.nu = S.nv = n;
    S.u0 = lo[0], S.u1 = hi[0], S.v0 = lo[1], S.v1 = hi[1];
    S.hu = (S.u1 - S.u0) / n, S.hv = (S.v1 - S.v0) / n;
    std::vector<double> params;
    params.reserve(2 * (n + 1) * (n + 1));
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) params.insert(params.end(), {S.u0 + i * S.hu, S.v0 + j * S.hv});
    std::vector<double> xyz, d1, d2;
    gmsh::model::getValue(2, tag, params, xyz);
    gmsh::model::getDerivative(2, tag, params, d1);
    gmsh::model::getSecondDerivative(2, tag, params, d2);
    const std::size_t m = static_cast<std::size_t>(n + 1) * (n + 1);
    if (xyz.size() != 3 * m || d1.size() != 6 * m || d2.size() != 9 * m) return {};
    S.P.resize(m), S.Pu.resize(m), S.Pv.resize(m), S.Puv.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
      S.P[k] = {xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]};
      S.Pu[k] = {d1[6 * k], d1[6 * k + 1], d1[6 * k + 2]};
      S.Pv[k] = {d1[6 * k + 3], d1[6 * k + 4], d1[6 * k + 5]};
      S.Puv[k] = {d2[9 * k + 6], d2[9 * k + 7], d2[9 * k + 8]};
    }
    bool finite_data = true;
    for (std::size_t k = 0; k < m && finite_data; ++k)
      for (const Vec3* q : {&S.P[k], &S.Pu[k], &S.Pv[k], &S.Puv[k]})
        finite_data = finite_data && std::isfinite(q->x) && std::isfinite(q->y) && std::isfinite(q->z);
    if (!finite_data) return {};
    // Periodic directions (closed surfaces): the first and last grid lines coincide.
    double span = 0;
    for (const Vec3& q : S.P) span = std::max(span, dist(q, S.P[0]));
    bool up = true, vp = true;
    for (int j = 0; j <= n; ++j) up = up && dist(S.P[S.at(0, j)], S.P[S.at(n, j)]) <= 1e-9 * span;
    for (int i = 0; i <= n; ++i) vp = vp && dist(S.P[S.at(i, 0)], S.P[S.at(i, n)]) <= 1e-9 * span;
    S.u_periodic = up, S.v_periodic = vp;
    // Check at cell centres and edge midpoints.
    std::vector<double> check;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (auto [a, b] : {std::pair{0.5, 0.5}, std::pair{0.5, 0.0}, std::pair{0.0, 0.5}})
          check.insert(check.end(), {S.u0 + (i + a) * S.hu, S.v0 + (j + b) * S.hv});
    std::vector<double> exact;
    gmsh::model::getValue(2, tag, check, exact);
    if (exact.size() != check.size() / 2 * 3) return {};
    double err = 0;
    for (std::size_t k = 0; k < check.size() / 2; ++k)
      err = std::max(err, dist(S.eval(check[2 * k], check[2 * k + 1]), Vec3{exact[3 * k], exact[3 * k + 1], exact[3 * k + 2]}));
    if (!(err <= tolerance)) continue;
    std::vector<std::array<int, 3>> tris;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        tris.push_back({S.at(i, j), S.at(i + 1, j), S.at(i + 1, j + 1)});
        tris.push_back({S.at(i, j), S.at(i + 1, j + 1), S.at(i, j + 1)});
      }
    S.grid = TriangleBVH(S.P, std::move(tris));
    return S;
  }
  return {};
}

/// The named Gmsh model holding the shapes of one file, made current again (re-importing the
/// file if another caller cleared it) before Gmsh is asked about its faces.
/// \pre the caller holds gmsh_mutex().
void make_current(const std::string& path, const std::string& model) {
  ensure_gmsh();
  std::string current;
  gmsh::model::getCurrent(current);
  if (current == model) return;
  try {
    gmsh::model::setCurrent(model);
    gmsh::model::getCurrent(current);
    if (current == model) return;
  } catch (...) {
  }
  gmsh::model::add(model);
  gmsh::vectorpair out;
  QuietTerminal quiet;
  gmsh::model::occ::importShapes(path, out, false);
  gmsh::model::occ::synchronize();
}

class CadGeometry final : public SurfaceGeometry {
 public:
  struct Face {
    int tag = -1;
    SurfaceKind kind = SurfaceKind::Other;
    Analytic model;
    SampledSurface sampled;  // free-form faces without an analytic model
    double sign = 1;        // times the model's (or Gmsh's) normal = outward normal of the solid
    double tolerance = 0;   // distance within which a surface point counts as on the face
    double accuracy = 0;    // bound of the sampled surface's distance from the face (0: exact)
    TriangleBVH triangles;  // the face's part of the boundary mesh
    TriangleBVH border;     // the edges of `triangles` along the face's boundary (empty: none)
  };

  CadGeometry(std::string path, std::string model, std::vector<Face> faces)
      : path_(std::move(path)), model_(std::move(model)), faces_(std::move(faces)) {
    int max_tag = 0;
    for (const Face& f : faces_) max_tag = std::max(max_tag, f.tag);
    index_.assign(max_tag + 1, -1);
    for (std::size_t i = 0; i < faces_.size(); ++i) index_[faces_[i].tag] = static_cast<int>(i);
  }

  const Face& face(int id) const {
    if (id < 0 || id >= static_cast<int>(index_.size()) || index_[id] < 0)
      throw InvalidArgument("the solid of " + path_ + " has no face " + std::to_string(id));
    return faces_[index_[id]];
  }
  std::vector<Face>& faces() { return faces_; }

  /// Whether q lies on face f (within its tolerance of the face's triangles). A triangle per
  /// face and thread is remembered: the queries of one medial point come in runs near one place.
  /// A hint left by another solid's faces only costs one triangle test.
  static bool on_face(const Face& f, const Vec3& q) {
    thread_local std::array<int, 64> hint = [] {
      std::array<int, 64> h;
      h.fill(-1);
      return h;
    }();
    return f.triangles.within(q, f.tolerance, &hint[static_cast<unsigned>(f.tag) & 63u]);
  }

  SurfacePoint closest_point(int face_id, const Vec3& p) const override {
    const Face& f = face(face_id);
    SurfacePoint out;
    if (f.model.type != Analytic::None) {
      Vec3 n;
      Vec3 foot = f.model.project(p, out.u, out.v, &n);
      if (!on_face(f, foot)) {
        // The foot is off the face: the closest point is on its boundary; the nearest point of
        // the border of the face's triangles, snapped onto the surface. (Only the border: the
        // ball to the boundary of a face far from p holds much of its triangles, few of its
        // border's segments.)
        TriangleBVH::Hit h = (f.border.empty() ? f.triangles : f.border).closest(p);
        foot = f.model.project(h.point, out.u, out.v, &n);
      }
      out.point = foot;
      out.normal = n * f.sign;
    } else if (!f.sampled.empty()) {
      out = sampled_closest(f, p);
    } else {
      out = gmsh_closest(f, p);
    }
    out.distance = dist(p, out.point);
    return out;
  }

  double accuracy(int face_id) const override { return face(face_id).accuracy; }

  Vec3 point_at(int face_id, double u, double v, Vec3* normal) const override {
    const Face& f = face(face_id);
    if (f.model.type != Analytic::None) {
      Vec3 n;
      Vec3 p = f.model.eval(u, v, &n);
      if (normal) *normal = n * f.sign;
      return p;
    }
    if (!f.sampled.empty()) {
      double uu = u, vv = v;
      f.sampled.clamp_param(uu, vv);
      Vec3 su, sv;
      Vec3 p = f.sampled.eval(uu, vv, &su, &sv);
      if (normal) *normal = normalized(cross(su, sv)) * f.sign;
      return p;
    }
    std::lock_guard<std::recursive_mutex> lock(gmsh_mutex());
    try {
      make_current(path_, model_);
      Vec3 p = value_at(2, f.tag, {u, v});
      if (normal) *normal = gmsh_normal(f, u, v);
      return p;
    } catch (const Error&) {
      throw;
    } catch (...) {
      throw InternalError(path_ + ": Gmsh could not evaluate face " + std::to_string(f.tag));
    }
  }

  /// Closest point on a sampled free-form face: Newton's method from the (u, v) of the nearest
  /// point of the face's triangles, towards p; if that foot leaves the face, the projection of
  /// the triangles' nearest point (on the face's boundary).
  SurfacePoint sampled_closest(const Face& f, const Vec3& p) const {
    const SampledSurface& S = f.sampled;
    TriangleBVH::Hit h = f.triangles.closest(p);
    double u, v;
    S.start(h.point, u, v);
    double uq = u, vq = v;
    Vec3 foot = S.project(p, u, v);
    SurfacePoint out;
    if (!(on_face(f, foot) && dist(p, foot) <= h.distance + f.tolerance)) {
      u = uq, v = vq;
      foot = S.project(h.point, u, v);
    }
    Vec3 su, sv;
    S.eval(u, v, &su, &sv);
    out.point = foot;
    out.u = u, out.v = v;
    out.normal = normalized(cross(su, sv)) * f.sign;
    return out;
  }

  /// The normal by Gmsh at (u, v), outward. \pre the caller holds the lock, the model is current.
  Vec3 gmsh_normal(const Face& f, double u, double v) const {
    std::vector<double> n;
    gmsh::model::getNormal(f.tag, {u, v}, n);
    if (n.size() < 3) return {};
    return normalized(Vec3{n[0], n[1], n[2]}) * f.sign;
  }

  /// Closest point by Gmsh (OCC projection), for faces without an analytic model.
  SurfacePoint gmsh_closest(const Face& f, const Vec3& p) const {
    TriangleBVH::Hit h = f.triangles.closest(p);
    SurfacePoint out;
    std::lock_guard<std::recursive_mutex> lock(gmsh_mutex());
    try {
      make_current(path_, model_);
      auto project = [&](const Vec3& q, Vec3& foot, double& u, double& v) {
        std::vector<double> xyz, uv;
        gmsh::model::getClosestPoint(2, f.tag, {q.x, q.y, q.z}, xyz, uv);
        if (xyz.size() < 3 || uv.size() < 2) return false;
        foot = {xyz[0], xyz[1], xyz[2]};
        u = uv[0], v = uv[1];
        if (!(dist(value_at(2, f.tag, {u, v}), foot) <= f.tolerance)) {
          std::vector<double> uv2;
          gmsh::model::getParametrization(2, f.tag, xyz, uv2);
          if (uv2.size() < 2) return false;
          u = uv2[0], v = uv2[1];
        }
        return std::isfinite(foot.x) && std::isfinite(foot.y) && std::isfinite(foot.z);
      };
      // Candidates: the foot of p (if on the face; OCC may return a farther local extremum)
      // and the surface point at the nearest point of the face's triangles; the nearer wins.
      Vec3 foot = h.point, f0, f1;
      double u = 0, v = 0, u0, v0, u1, v1;
      double best = INFINITY;
      if (project(p, f0, u0, v0) && on_face(f, f0)) {
        best = dist(p, f0);
        foot = f0, u = u0, v = v0;
      }
      if (project(h.point, f1, u1, v1) && dist(f1, h.point) <= 10 * f.tolerance && dist(p, f1) < best) {
        best = dist(p, f1);
        foot = f1, u = u1, v = v1;
      }
      if (!(best < INFINITY)) {  // projection failed: the mesh point itself
        std::vector<double> uv;
        gmsh::model::getParametrization(2, f.tag, {foot.x, foot.y, foot.z}, uv);
        u = uv.size() >= 2 ? uv[0] : 0.0;
        v = uv.size() >= 2 ? uv[1] : 0.0;
      }
      out.point = foot;
      out.u = u, out.v = v;
      out.normal = gmsh_normal(f, u, v);
    } catch (const Error&) {
      throw;
    } catch (...) {
      throw InternalError(path_ + ": Gmsh could not project onto face " + std::to_string(f.tag));
    }
    return out;
  }

 private:
  std::string path_, model_;
  std::vector<Face> faces_;
  std::vector<int> index_;  // face tag -> index into faces_
};

std::atomic<long> g_model_counter{0};

/// Longest time one attempt of the surface mesher may take (a hang is reported, not waited for).
constexpr double kMeshTimeoutSeconds = 120;

// Saves and restores the Gmsh options the reader changes (other code in the process uses Gmsh).
class MeshOptions {
 public:
  MeshOptions(double size_max) {
    for (const char* name : kNames) saved_.emplace_back(name, get(name));
    gmsh::option::setNumber("Mesh.MeshSizeMax", size_max);
    gmsh::option::setNumber("Mesh.MeshSizeMin", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 20);  // elements per 2 pi of curvature
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 1);
    gmsh::option::setNumber("Mesh.RecombineAll", 0);
    gmsh::option::setNumber("Mesh.ElementOrder", 1);
    // Gmsh meshes faces in OpenMP threads; an exception of its mesher inside such a region
    // terminates the process, so one thread.
    gmsh::option::setNumber("General.NumThreads", 1);
    gmsh::option::setNumber("Mesh.MaxNumThreads1D", 1);
    gmsh::option::setNumber("Mesh.MaxNumThreads2D", 1);
    // The API's default throws on the first mesher error, also from inside those regions; the
    // result is checked here instead (closed, manifold, volume) and meshed again otherwise.
    gmsh::option::setNumber("General.AbortOnError", 0);
  }
  void set(int algorithm, double curvature, double size_max, bool point_sizes) {
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", point_sizes ? 1 : 0);
    gmsh::option::setNumber("Mesh.Algorithm", algorithm);
    gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", curvature);
    gmsh::option::setNumber("Mesh.MeshSizeMax", size_max);
  }
  ~MeshOptions() {
    for (const auto& [name, value] : saved_) {
      try {
        gmsh::option::setNumber(name, value);
      } catch (...) {
      }
    }
  }

 private:
  static double get(const char* name) {
    double v = 0;
    gmsh::option::getNumber(name, v);
    return v;
  }
  KeepOpenMPThreads keep_threads_;  // destroyed after the options are restored (General.NumThreads)
  static constexpr const char* kNames[] = {"Mesh.MeshSizeMax",         "Mesh.MeshSizeMin",
                                           "Mesh.MeshSizeFromCurvature", "Mesh.MeshSizeFromPoints",
                                           "Mesh.MeshSizeExtendFromBoundary", "Mesh.RecombineAll",
                                           "Mesh.ElementOrder", "General.NumThreads",
                                           "Mesh.MaxNumThreads1D", "Mesh.MaxNumThreads2D",
                                           "General.AbortOnError", "Mesh.Algorithm"};
  std::vector<std::pair<std::string, double>> saved_;
};

/// The boundary triangulation of a volume is unusable (the mesher failed on some face).
struct MeshFailure : InputError {
  using InputError::InputError;
};

std::vector<int> boundary_tags(int dim, int tag) {
  gmsh::vectorpair out;
  gmsh::model::getBoundary({{dim, tag}}, out, false, false, false);
  std::vector<int> tags;
  for (const auto& dt : out) tags.push_back(std::abs(dt.second));
  std::sort(tags.begin(), tags.end());
  tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
  return tags;
}

/// Gmsh's surface mesh of the whole model, by entity (node tags as Gmsh numbers them).
struct MeshData {
  std::unordered_map<std::size_t, Vec3> xyz;
  std::map<int, std::vector<std::size_t>> face_triangles;  // 3 node tags per triangle
  std::map<int, std::vector<std::size_t>> curve_segments;  // 2 node tags per segment
  std::map<int, std::size_t> point_node;
  Vec3 at(std::size_t tag) const {
    auto it = xyz.find(tag);
    if (it == xyz.end()) throw InternalError("Gmsh mesh refers to a missing node " + std::to_string(tag));
    return it->second;
  }
};

MeshData collect_mesh() {
  MeshData m;
  std::vector<std::size_t> tags;
  std::vector<double> xyz, param;
  gmsh::model::mesh::getNodes(tags, xyz, param, -1, -1, false, false);
  m.xyz.reserve(tags.size());
  for (std::size_t k = 0; k < tags.size(); ++k) m.xyz[tags[k]] = {xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]};
  gmsh::vectorpair ents;
  gmsh::model::getEntities(ents);
  for (const auto& [dim, tag] : ents) {
    std::vector<std::size_t> elements, nodes;
    if (dim == 2) {
      gmsh::model::mesh::getElementsByType(2, elements, nodes, tag);
      m.face_triangles[tag] = nodes;
    } else if (dim == 1) {
      gmsh::model::mesh::getElementsByType(1, elements, nodes, tag);
      m.curve_segments[tag] = nodes;
    } else if (dim == 0) {
      std::vector<double> c, p;
      gmsh::model::mesh::getNodes(nodes, c, p, 0, tag, false, false);
      if (!nodes.empty()) m.point_node[tag] = nodes[0];
    }
  }
  return m;
}

// MeshData as bytes (core/byte_codec.hpp), to pass it from the meshing child process.
std::string encode(const MeshData& m) {
  ByteWriter w;
  w.u64(m.xyz.size());
  for (const auto& [t, p] : m.xyz) {
    w.u64(t);
    w.f64(p.x), w.f64(p.y), w.f64(p.z);
  }
  for (const auto* group : {&m.face_triangles, &m.curve_segments}) {
    w.u64(group->size());
    for (const auto& [tag, nodes] : *group) {
      w.u64(static_cast<std::uint64_t>(tag));
      w.ints(nodes);
    }
  }
  w.u64(m.point_node.size());
  for (const auto& [tag, n] : m.point_node) w.u64(static_cast<std::uint64_t>(tag)), w.u64(n);
  return std::move(w.b);
}
bool decode(const std::string& b, MeshData& m) {
  ByteReader r{b};
  std::uint64_t n = 0;
  if (!r.u64(n) || n > b.size()) return false;
  for (std::uint64_t i = 0; i < n; ++i) {
    std::uint64_t t;
    Vec3 p;
    if (!r.u64(t) || !r.f64(p.x) || !r.f64(p.y) || !r.f64(p.z)) return false;
    m.xyz[t] = p;
  }
  for (auto* group : {&m.face_triangles, &m.curve_segments}) {
    if (!r.u64(n) || n > b.size()) return false;
    for (std::uint64_t i = 0; i < n; ++i) {
      std::uint64_t tag;
      if (!r.u64(tag) || !r.ints((*group)[static_cast<int>(tag)])) return false;
    }
  }
  if (!r.u64(n) || n > b.size()) return false;
  for (std::uint64_t i = 0; i < n; ++i) {
    std::uint64_t tag, node;
    if (!r.u64(tag) || !r.u64(node)) return false;
    m.point_node[static_cast<int>(tag)] = node;
  }
  return r.done();
}

/// Meshes the current model's surfaces all at once (Gmsh's generate(2)) in a forked child process,
/// which sends the mesh back through a pipe: Gmsh 4.8's mesher can crash (segmentation faults in
/// curvature-based sizing on some STEP faces, aborts from exceptions inside its OpenMP regions) or
/// loop, and a bad file must not take the program down. Returns false if the child failed or
/// timed out.
bool mesh_in_child(double timeout_seconds, MeshData& out, std::string& why, bool& timed_out) {
  const ChildResult r = run_in_child([] {
    gmsh::model::mesh::generate(2);
    return encode(collect_mesh());
  }, timeout_seconds);
  timed_out = r.timed_out;
  if (!r.ok) {
    why = "the mesher " + r.why;
    return false;
  }
  if (!decode(r.bytes, out)) {
    why = "the mesher's output was incomplete";
    return false;
  }
  return true;
}

/// The order faces are handed out in: most work first (about the square of the boundary
/// segments; curved faces cost Gmsh more per triangle: its inside test of periodic faces scans
/// the whole boundary), so that the children finish together. Only the speed depends on it.
std::vector<int> faces_by_work() {
  gmsh::vectorpair faces;
  gmsh::model::getEntities(faces, 2);
  std::vector<std::pair<double, int>> work;
  for (const auto& [dim, tag] : faces) {
    double segments = 0;
    for (int c : boundary_tags(2, tag)) {
      std::vector<std::size_t> elements, nodes;
      gmsh::model::mesh::getElementsByType(1, elements, nodes, c);
      segments += static_cast<double>(elements.size());
    }
    std::string type;
    gmsh::model::getType(2, tag, type);
    work.push_back({-(segments * segments) * (type == "Plane" ? 1 : 3), tag});
  }
  std::sort(work.begin(), work.end());
  std::vector<int> order;
  for (const auto& w : work) order.push_back(w.second);
  return order;
}

/// The same in `children` forked processes at once (one per core: Gmsh's own threads cannot be
/// used after the fork, the OpenMP runtime is not fork-safe); 1: mesh_in_child.
///
/// Each child meshes the curves (the same in every child), then takes faces from a counter they
/// share, most work first, and meshes each one alone (Mesh.MeshOnlyVisible): a face's mesh then
/// depends only on its curves' meshes, not on the faces meshed before it or the process that
/// meshed it (the test TriangulationDoesNotDependOnTheMesherProcesses; Gmsh's generate(2) of all
/// faces at once gives other, equally valid, triangles). The parent joins the meshes (the children's face nodes renumbered apart). Gmsh refines a curve's mesh where
/// it cannot mesh a face on it (the base of a cone, next to its apex): a child whose faces changed a
/// curve says so as soon as it is done, the parent stops the others, and mesh_in_child meshes all
/// faces at once (also if the children's curve meshes differ in the end).
/// Returns false if a child failed or timed out.
bool mesh_in_children(double timeout_seconds, int children, MeshData& out, std::string& why, bool& timed_out) {
  if (children <= 1) return mesh_in_child(timeout_seconds, out, why, timed_out);
  // The shared counter: an anonymous shared mapping survives the fork in every child.
  void* shared = ::mmap(nullptr, sizeof(std::atomic<int>), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (shared == MAP_FAILED) children = 1, shared = nullptr;
  std::atomic<int> local_next{0};
  std::atomic<int>* next = shared ? new (shared) std::atomic<int>(0) : &local_next;
  const std::vector<ChildResult> r = run_in_children(children, [&](int k) {
    gmsh::option::setNumber("Mesh.MeshOnlyVisible", 1);
    gmsh::model::mesh::generate(1);
    const std::map<int, std::vector<std::size_t>> curves_before = collect_mesh().curve_segments;
    const std::vector<int> order = faces_by_work();
    gmsh::vectorpair all;
    for (int f : order) all.push_back({2, f});
    gmsh::model::setVisibility(all, 0);
    std::vector<int> mine;
    for (int i; (i = next->fetch_add(1)) < static_cast<int>(order.size());) {
      const int f = order[static_cast<std::size_t>(i)];
      gmsh::model::setVisibility({{2, f}}, 1);
      gmsh::model::mesh::generate(2);
      gmsh::model::setVisibility({{2, f}}, 0);
      mine.push_back(f);
    }
    MeshData m = collect_mesh();
    // First byte: 1 if meshing these faces changed a curve's mesh (the other children's faces
    // then do not fit: the parent stops them and meshes all faces at once).
    if (m.curve_segments != curves_before) return std::string(1, '\1');
    for (auto it = m.face_triangles.begin(); it != m.face_triangles.end();)
      it = std::find(mine.begin(), mine.end(), it->first) == mine.end() ? m.face_triangles.erase(it) : std::next(it);
    // The nodes inside this child's faces get tags apart from the other children's (Gmsh's
    // tags stay far below 2^40); the curves' nodes keep theirs, the same in every child.
    const std::size_t offset = static_cast<std::size_t>(k) << 40;
    if (offset) {
      std::unordered_map<std::size_t, std::size_t> moved;
      for (int f : mine) {
        std::vector<std::size_t> tags;
        std::vector<double> xyz, param;
        gmsh::model::mesh::getNodes(tags, xyz, param, 2, f, false, false);
        for (std::size_t t : tags) moved.emplace(t, t + offset);
      }
      for (const auto& [from, to] : moved) {
        auto it = m.xyz.find(from);
        if (it == m.xyz.end()) continue;
        const Vec3 p = it->second;
        m.xyz.erase(it);
        m.xyz.emplace(to, p);
      }
      for (auto& [f, nodes] : m.face_triangles)
        for (std::size_t& n : nodes)
          if (auto it = moved.find(n); it != moved.end()) n = it->second;
    }
    return std::string(1, '\0') + encode(m);
  }, timeout_seconds, [](int, const std::string& bytes) { return bytes.size() == 1 && bytes[0] == '\1'; });
  if (shared) ::munmap(shared, sizeof(std::atomic<int>));
  for (const ChildResult& c : r)
    if (c.ok && c.bytes.size() == 1 && c.bytes[0] == '\1') return mesh_in_child(timeout_seconds, out, why, timed_out);
  timed_out = false;
  for (const ChildResult& c : r) {
    if (c.ok) continue;
    timed_out = c.timed_out;
    why = "the mesher " + c.why;
    return false;
  }
  std::vector<MeshData> part(r.size());
  for (std::size_t k = 0; k < r.size(); ++k)
    if (r[k].bytes.empty() || r[k].bytes[0] != '\0' || !decode(r[k].bytes.substr(1), part[k])) {
      why = "the mesher's output was incomplete";
      return false;
    }
  out = std::move(part[0]);
  for (std::size_t k = 1; k < part.size(); ++k) {
    // The same curve meshes, and one point per tag, in every child.
    bool same = part[k].curve_segments == out.curve_segments && part[k].point_node == out.point_node;
    for (auto it = part[k].xyz.begin(); same && it != part[k].xyz.end(); ++it) {
      auto [at, fresh] = out.xyz.emplace(it->first, it->second);
      same = fresh || (at->second.x == it->second.x && at->second.y == it->second.y && at->second.z == it->second.z);
    }
    if (!same) return mesh_in_child(timeout_seconds, out, why, timed_out);
    for (auto& [f, nodes] : part[k].face_triangles) out.face_triangles[f] = std::move(nodes);
  }
  return true;
}

/// Processes for the surface mesher (SolidReadOptions::mesher_processes; 0: one per core, 2 to 4,
/// so that every machine meshes the faces one at a time and gets the same triangles).
int mesher_processes(int asked) {
  if (asked > 0) return asked;
  const unsigned n = std::thread::hardware_concurrency();
  return static_cast<int>(std::clamp(n, 2u, 4u));
}

Solid build_solid(const std::string& path, const std::string& model, int volume, const MeshData& mesh,
                  double model_diagonal, bool sample_free_form) {
  Solid s;
  s.id = volume;
  s.source = path;
  const std::string where = path + ": volume " + std::to_string(volume);

  double mass = 0;
  gmsh::model::occ::getMass(3, volume, mass);
  if (!(mass > 0)) throw InputError(where + " has a volume that is not positive (" + std::to_string(mass) + ")");
  s.volume = mass;

  // Boundary mesh: the triangles of the volume's faces, nodes renumbered.
  std::vector<int> face_tags = boundary_tags(3, volume);
  if (face_tags.empty()) throw InputError(where + " has no boundary faces");
  std::unordered_map<std::size_t, int> local;
  auto local_node = [&](std::size_t tag) {
    auto [it, fresh] = local.emplace(tag, static_cast<int>(s.boundary.nodes.size()));
    if (fresh) s.boundary.nodes.push_back(mesh.at(tag));
    return it->second;
  };
  for (int f : face_tags) {
    static const std::vector<std::size_t> none;
    auto found = mesh.face_triangles.find(f);
    const std::vector<std::size_t>& nodes = found == mesh.face_triangles.end() ? none : found->second;
    if (nodes.empty()) throw MeshFailure(where + ": face " + std::to_string(f) + " could not be triangulated");
    for (std::size_t k = 0; k + 2 < nodes.size(); k += 3) {
      s.boundary.triangles.push_back({local_node(nodes[k]), local_node(nodes[k + 1]), local_node(nodes[k + 2])});
      s.boundary.triangle_face.push_back(f);
    }
  }
  std::string problem = orient_closed_surface(s.boundary.nodes, s.boundary.triangles);
  if (!problem.empty()) throw MeshFailure(where + ": the boundary triangulation is not a closed surface (" + problem + ")");
  double mesh_volume = signed_volume(s.boundary.nodes, s.boundary.triangles);
  if (!(std::fabs(mesh_volume - mass) <= 0.05 * mass))
    throw MeshFailure(where + ": the boundary triangulation encloses " + std::to_string(mesh_volume) +
                     " but the solid's volume is " + std::to_string(mass) + " (invalid solid)");

  // Bounding box: OCC's, clipped to the mesh nodes (OCC's box is enlarged by tolerances).
  Vec3 nlo{INFINITY, INFINITY, INFINITY}, nhi{-INFINITY, -INFINITY, -INFINITY};
  for (const Vec3& p : s.boundary.nodes) {
    nlo = {std::min(nlo.x, p.x), std::min(nlo.y, p.y), std::min(nlo.z, p.z)};
    nhi = {std::max(nhi.x, p.x), std::max(nhi.y, p.y), std::max(nhi.z, p.z)};
  }

  // Geometry: per face an analytic model if it fits, its triangles, its orientation and tolerance.
  const double diag = dist(nlo, nhi);
  const double fit_tol = 1e-7 * std::max(diag, 1e-300);
  std::vector<CadGeometry::Face> gfaces;
  for (int f : face_tags) {
    CadGeometry::Face g;
    g.tag = f;
    std::string type;
    gmsh::model::getType(2, f, type);
    g.kind = kind_of(type);
    if (g.kind == SurfaceKind::BSpline || g.kind == SurfaceKind::Other) {
      g.model = recognise_analytic(f, fit_tol, g.kind);
    } else {
      try {
        g.model = fit_analytic(f, g.kind, fit_tol);
      } catch (...) {
        g.model = {};
      }
    }
    if (g.model.type == Analytic::None && sample_free_form) {
      try {
        g.sampled = sample_surface(f, 10 * fit_tol);
      } catch (...) {
        g.sampled = {};
      }
      if (!g.sampled.empty()) g.accuracy = 10 * fit_tol;
    }
    std::vector<std::array<int, 3>> tris;
    for (std::size_t t = 0; t < s.boundary.triangles.size(); ++t)
      if (s.boundary.triangle_face[t] == f) tris.push_back(s.boundary.triangles[t]);
    g.triangles = TriangleBVH(s.boundary.nodes, tris);
    {
      // The border of the face's triangles, and the face's vertices off it: a cone's apex (a
      // degenerate edge of the face) is no border segment, yet beyond the apex the closest point
      // of the face is the apex (the foot on the cone's other nappe is off the face).
      std::vector<std::array<int, 2>> segments = TriangleBVH::border_edges(tris);
      TriangleBVH border = TriangleBVH::of_segments(s.boundary.nodes, segments);
      std::vector<Vec3> apexes;
      // (A face without a border, a whole sphere, falls back on all its triangles: no apex needed.)
      gmsh::vectorpair points;
      if (!border.empty()) gmsh::model::getBoundary({{2, f}}, points, false, false, true);
      for (const auto& [dim, tag] : points) {
        if (dim != 0) continue;
        std::vector<double> xyz;
        gmsh::model::getValue(0, tag, {}, xyz);
        if (xyz.size() < 3) continue;
        const Vec3 q{xyz[0], xyz[1], xyz[2]};
        if (border.closest(q).distance > fit_tol) apexes.push_back(q);
      }
      if (!apexes.empty()) {
        std::vector<Vec3> nodes = s.boundary.nodes;
        for (const Vec3& q : apexes) {
          nodes.push_back(q);
          const int k = static_cast<int>(nodes.size() - 1);
          segments.push_back({k, k});
        }
        border = TriangleBVH::of_segments(nodes, segments);
      }
      g.border = std::move(border);
    }

    // Points of the triangles off the surface (centroids, edge midpoints): the mesh tolerance,
    // and the orientation of the surface's normal against the outward triangles.
    std::vector<Vec3> probes;
    std::vector<Vec3> area_normals;
    for (const auto& t : tris) {
      const Vec3 &a = s.boundary.nodes[t[0]], &b = s.boundary.nodes[t[1]], &c = s.boundary.nodes[t[2]];
      probes.push_back((a + b + c) / 3.0);
      area_normals.push_back(cross(b - a, c - a) * 0.5);
      probes.push_back((a + b) * 0.5);
      probes.push_back((b + c) * 0.5);
      probes.push_back((c + a) * 0.5);
    }
    double max_dev = 0, orientation = 0;
    if (g.model.type != Analytic::None) {
      for (std::size_t k = 0; k < probes.size(); ++k) {
        double u, v;
        Vec3 n;
        Vec3 foot = g.model.project(probes[k], u, v, &n);
        max_dev = std::max(max_dev, dist(foot, probes[k]));
        if (k % 4 == 0) orientation += dot(n, area_normals[k / 4]);
      }
    } else if (!g.sampled.empty()) {
      for (std::size_t k = 0; k < probes.size(); ++k) {
        double u, v;
        g.sampled.start(probes[k], u, v);
        Vec3 foot = g.sampled.project(probes[k], u, v);
        max_dev = std::max(max_dev, dist(foot, probes[k]));
        if (k % 4 == 0) {
          Vec3 su, sv;
          g.sampled.eval(u, v, &su, &sv);
          orientation += dot(normalized(cross(su, sv)), area_normals[k / 4]);
        }
      }
    } else {
      std::vector<double> coords, xyz, uv;
      for (const Vec3& p : probes) coords.insert(coords.end(), {p.x, p.y, p.z});
      gmsh::model::getClosestPoint(2, f, coords, xyz, uv);
      if (xyz.size() != coords.size()) throw InternalError(where + ": Gmsh could not project onto face " + std::to_string(f));
      std::vector<double> uv_centroids;
      for (std::size_t k = 0; k < probes.size(); ++k) {
        Vec3 foot{xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]};
        max_dev = std::max(max_dev, dist(foot, probes[k]));
      }
      std::vector<double> cxyz;
      for (std::size_t k = 0; k < probes.size(); k += 4) cxyz.insert(cxyz.end(), {xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]});
      gmsh::model::getParametrization(2, f, cxyz, uv_centroids);
      std::vector<double> normals;
      gmsh::model::getNormal(f, uv_centroids, normals);
      for (std::size_t k = 0; 3 * k + 2 < normals.size() && k < area_normals.size(); ++k)
        orientation += dot(Vec3{normals[3 * k], normals[3 * k + 1], normals[3 * k + 2]}, area_normals[k]);
    }
    g.sign = orientation < 0 ? -1.0 : 1.0;
    g.tolerance = 1.5 * max_dev + 1e-8 * std::max(diag, model_diagonal);
    gfaces.push_back(std::move(g));
  }
  double max_tol = 0;
  for (const auto& g : gfaces) max_tol = std::max(max_tol, g.tolerance);
  {
    double x0, y0, z0, x1, y1, z1;
    gmsh::model::getBoundingBox(3, volume, x0, y0, z0, x1, y1, z1);
    s.box_lo = {std::clamp(x0, nlo.x - max_tol, nlo.x), std::clamp(y0, nlo.y - max_tol, nlo.y), std::clamp(z0, nlo.z - max_tol, nlo.z)};
    s.box_hi = {std::clamp(x1, nhi.x, nhi.x + max_tol), std::clamp(y1, nhi.y, nhi.y + max_tol), std::clamp(z1, nhi.z, nhi.z + max_tol)};
  }
  auto geometry = std::make_shared<CadGeometry>(path, model, std::move(gfaces));

  // Faces, edges, vertices.
  std::set<int> face_set(face_tags.begin(), face_tags.end());
  std::map<int, SolidEdge> edges;
  std::set<int> vertex_tags;
  for (int f : face_tags) {
    SolidFace face;
    face.id = f;
    face.kind = geometry->face(f).kind;
    gmsh::model::occ::getMass(2, f, face.area);
    face.edges = boundary_tags(2, f);
    std::set<int> fv;
    for (int c : face.edges) {
      if (!edges.count(c)) {
        SolidEdge e;
        e.id = c;
        std::vector<int> up, down;
        gmsh::model::getAdjacencies(1, c, up, down);
        if (down.size() >= 1) e.v0 = down[0];
        if (down.size() >= 2) e.v1 = down[1];
        if (down.size() == 1) e.v1 = e.v0;
        for (int g : up)
          if (face_set.count(g)) e.faces.push_back(g);
        std::sort(e.faces.begin(), e.faces.end());
        e.faces.erase(std::unique(e.faces.begin(), e.faces.end()), e.faces.end());
        if (e.faces.size() == 1) e.faces.push_back(e.faces[0]);  // a seam (or a degenerate curve)
        edges[c] = e;
      }
      for (int v : {edges[c].v0, edges[c].v1})
        if (v >= 0) fv.insert(v);
    }
    face.vertices.assign(fv.begin(), fv.end());
    vertex_tags.insert(fv.begin(), fv.end());
    s.faces.push_back(face);
  }
  for (int v : vertex_tags) s.vertices.push_back({v, value_at(0, v, {})});

  // Edge polylines from the curve's mesh segments, chained from v0 to v1.
  std::map<std::pair<int, int>, std::vector<int>> tri_of_edge;  // local mesh edge -> triangles
  for (std::size_t t = 0; t < s.boundary.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      int a = s.boundary.triangles[t][k], b = s.boundary.triangles[t][(k + 1) % 3];
      tri_of_edge[{std::min(a, b), std::max(a, b)}].push_back(static_cast<int>(t));
    }
  for (auto& [c, e] : edges) {
    static const std::vector<std::size_t> none;
    auto found = mesh.curve_segments.find(c);
    const std::vector<std::size_t>& nodes = found == mesh.curve_segments.end() ? none : found->second;
    std::vector<int> chain;  // local node indices
    if (!nodes.empty()) {
      std::map<int, std::vector<int>> next;
      for (std::size_t k = 0; k + 1 < nodes.size(); k += 2) {
        auto ia = local.find(nodes[k]), ib = local.find(nodes[k + 1]);
        if (ia == local.end() || ib == local.end()) continue;
        next[ia->second].push_back(ib->second);
        next[ib->second].push_back(ia->second);
      }
      int start = -1;
      if (e.v0 >= 0) {
        auto vn = mesh.point_node.find(e.v0);
        if (vn != mesh.point_node.end() && local.count(vn->second)) start = local[vn->second];
      }
      if (start < 0 || !next.count(start)) {
        for (const auto& [n, nb] : next)
          if (nb.size() == 1) start = n;  // an end of an open chain
        if (start < 0 && !next.empty()) start = next.begin()->first;
      }
      std::set<std::pair<int, int>> used;
      int cur = start;
      chain.push_back(cur);
      while (true) {
        int step = -1;
        for (int n : next[cur])
          if (!used.count({std::min(cur, n), std::max(cur, n)})) {
            step = n;
            break;
          }
        if (step < 0) break;
        used.insert({std::min(cur, step), std::max(cur, step)});
        cur = step;
        chain.push_back(cur);
        if (cur == start) break;
      }
    }
    for (int n : chain) e.polyline.push_back(s.boundary.nodes[n]);
    if (e.polyline.empty() && e.v0 >= 0) e.polyline.push_back(value_at(0, e.v0, {}));

    // Dihedral angle, length-weighted over the segments.
    double total = 0, weight = 0;
    for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
      int a = chain[k], b = chain[k + 1];
      auto it = tri_of_edge.find({std::min(a, b), std::max(a, b)});
      if (it == tri_of_edge.end() || it->second.size() != 2) continue;
      int t1 = it->second[0], t2 = it->second[1];
      Vec3 m = (s.boundary.nodes[a] + s.boundary.nodes[b]) * 0.5;
      Vec3 n1 = geometry->closest_point(s.boundary.triangle_face[t1], m).normal;
      Vec3 n2 = geometry->closest_point(s.boundary.triangle_face[t2], m).normal;
      double theta = std::acos(std::clamp(dot(n1, n2), -1.0, 1.0));
      int c2 = -1;
      for (int q : s.boundary.triangles[t2])
        if (q != a && q != b) c2 = q;
      bool convex = dot(s.boundary.nodes[c2] - m, n1) < 0;
      double len = dist(s.boundary.nodes[a], s.boundary.nodes[b]);
      total += len * (convex ? kPi - theta : kPi + theta);
      weight += len;
    }
    e.dihedral = weight > 0 ? total / weight : kPi;
    s.edges.push_back(e);
  }
  s.geometry = geometry;
  return s;
}

/// A curve of non-zero length that bounds three or more faces of the volume (two pieces touching
/// along an edge, a cut face ending on a curve): every triangulation has an edge in as many
/// triangles there, so no attempt of the mesher can make the boundary a closed manifold surface.
/// Found from the topology, before meshing (each failed attempt costs a surface mesh).
void check_manifold(const std::string& path, int volume) {
  std::map<int, std::set<int>> faces_of_curve;
  for (int f : boundary_tags(3, volume))
    for (int c : boundary_tags(2, f)) faces_of_curve[c].insert(f);
  for (const auto& [c, fs] : faces_of_curve) {
    if (fs.size() <= 2) continue;
    double length = 0;
    gmsh::model::occ::getMass(1, c, length);
    if (!(length > 0)) continue;  // a degenerate curve (a pole) gets no mesh segments
    throw InputError(path + ": volume " + std::to_string(volume) + ": the boundary is not a closed surface (non-manifold: curve " +
                     std::to_string(c) + " bounds " + std::to_string(fs.size()) + " of its faces)");
  }
}

/// Mesh sizes at the model's points from the curvature of the faces around them (an analytic
/// model's radii, else Gmsh's principal curvatures on a grid): curved_face_size with 2 pi R /
/// per_circle or, for volume_tolerance > 0, the chords that keep each solid's faceted volume within
/// that share of its own with the fewest triangles, between min_per_circle and per_circle
/// elements per circle (geometry/curvature_size.hpp). Gmsh 4.8's own curvature
/// sizing crashes on some STEP faces.
void set_curvature_point_sizes(double size_max, double fit_tolerance, double per_circle, double volume_tolerance,
                               double min_per_circle, double curved_scale = 1) {
  gmsh::vectorpair faces;
  gmsh::model::getEntities(faces, 2);
  std::map<int, double> face_radius, face_size;
  for (const auto& [dim, f] : faces) {
    std::string type;
    gmsh::model::getType(2, f, type);
    SurfaceKind kind = kind_of(type);
    double radius = INFINITY;
    Analytic a;
    try {
      a = fit_analytic(f, kind, fit_tolerance);
    } catch (...) {
    }
    if (kind == SurfaceKind::Plane && a.type == Analytic::Plane) {
      radius = INFINITY;
    } else if (a.type == Analytic::Linear) {
      double r0 = std::fabs(a.rho0 + a.v0 * a.s), r1 = std::fabs(a.rho0 + a.v1 * a.s);
      radius = std::max(std::min(r0, r1), 0.25 * std::max(r0, r1));  // a cone's apex: not down to 0
    } else if (a.type == Analytic::Circle) {
      radius = a.rc > 0 ? std::min(a.r, a.rc) : a.r;
    } else {
      std::vector<double> lo, hi, uv, kmax, kmin, dmax, dmin;
      gmsh::model::getParametrizationBounds(2, f, lo, hi);
      if (lo.size() >= 2 && hi.size() >= 2) {
        for (int i = 0; i < 9; ++i)
          for (int j = 0; j < 9; ++j)
            uv.insert(uv.end(), {lo[0] + (hi[0] - lo[0]) * (i + 0.5) / 9, lo[1] + (hi[1] - lo[1]) * (j + 0.5) / 9});
        try {
          gmsh::model::getPrincipalCurvatures(f, uv, kmax, kmin, dmax, dmin);
        } catch (...) {
        }
        double k = 0;
        for (double x : kmax)
          if (std::isfinite(x)) k = std::max(k, std::fabs(x));
        for (double x : kmin)
          if (std::isfinite(x)) k = std::max(k, std::fabs(x));
        if (k > 0) radius = 1 / k;
      }
    }
    face_radius[f] = radius;
  }
  std::vector<int> tags;
  std::vector<CurvedFace> curved;
  for (const auto& [f, radius] : face_radius) {
    double area = 0;
    if (volume_tolerance > 0 && std::isfinite(radius)) try {
        gmsh::model::occ::getMass(2, f, area);
      } catch (...) {
        area = 0;  // left out of the budget: the per-circle size
      }
    tags.push_back(f);
    curved.push_back({radius, area});
  }
  std::vector<double> chord(curved.size(), 0);
  if (volume_tolerance > 0) chord = model_volume_chords(tags, curved, volume_tolerance);
  for (std::size_t i = 0; i < tags.size(); ++i) {
    face_size[tags[i]] = curved_face_size(curved[i].radius, size_max, per_circle, chord[i], min_per_circle);
    if (std::isfinite(curved[i].radius)) face_size[tags[i]] = std::max(face_size[tags[i]] * curved_scale, size_max / 100);
  }
  set_point_sizes_from_faces(face_size, size_max);
}

}  // namespace

std::vector<Solid> read_cad_solids(const std::string& path, const SolidReadOptions& options) {
  if (!(options.mesh_size > 0) || !std::isfinite(options.mesh_size))
    throw InvalidArgument("read_solids: mesh_size must be positive");
  if (!(options.elements_per_circle >= 3) || !std::isfinite(options.elements_per_circle))
    throw InvalidArgument("read_solids: elements_per_circle must be at least 3");
  if (!(options.volume_tolerance >= 0) || !std::isfinite(options.volume_tolerance))
    throw InvalidArgument("read_solids: volume_tolerance must not be negative");
  if (!(options.min_elements_per_circle >= 3) || !std::isfinite(options.min_elements_per_circle))
    throw InvalidArgument("read_solids: min_elements_per_circle must be at least 3");
  if (options.mesher_processes < 0) throw InvalidArgument("read_solids: mesher_processes must not be negative");
  std::lock_guard<std::recursive_mutex> lock(gmsh_mutex());
  check_file(path);
  const std::string model = "medmesh-solids-" + std::to_string(++g_model_counter);
  try {
    ensure_gmsh();
    gmsh::clear();
    gmsh::model::add(model);
    gmsh::vectorpair out;
    QuietTerminal quiet;
    gmsh::model::occ::importShapes(path, out, false);
    gmsh::model::occ::synchronize();
  } catch (...) {
    rethrow_as_input_error(path, "cannot read the CAD file");
  }
  try {
    gmsh::vectorpair volumes, surfaces;
    gmsh::model::getEntities(volumes, 3);
    gmsh::model::getEntities(surfaces, 2);
    if (volumes.empty()) {
      if (!surfaces.empty())
        throw NoSolidError(path + ": the file has " + std::to_string(surfaces.size()) + (surfaces.size() == 1 ? " surface" : " surfaces") +
                           " but no solid");
      throw NoSolidError(path + ": no solid could be read from the file");
    }
    double x0, y0, z0, x1, y1, z1;
    gmsh::model::getBoundingBox(-1, -1, x0, y0, z0, x1, y1, z1);
    double diagonal = dist(Vec3{x0, y0, z0}, Vec3{x1, y1, z1});
    if (!(diagonal > 0) || !std::isfinite(diagonal)) throw InputError(path + ": the shapes have an empty bounding box");
    if (options.element_size > 0 && options.max_elements > 0) {  // before the triangulation
      double total = 0;
      for (const auto& dt : volumes) {
        double mass = 0;
        gmsh::model::occ::getMass(3, dt.second, mass);
        if (mass > 0) total += mass;
      }
      check_element_budget(path, total, options);
    }
    // The triangles' size: absolute if asked (within 0.001 and 0.1 of the diagonal), else relative.
    const double mesh_size = options.absolute_mesh_size > 0
                                 ? std::clamp(options.absolute_mesh_size, 1e-3 * diagonal, 0.1 * diagonal)
                                 : options.mesh_size * diagonal;
    MeshOptions mesh_options(mesh_size);
    std::vector<int> volume_tags;
    for (const auto& dt : volumes) volume_tags.push_back(dt.second);
    std::sort(volume_tags.begin(), volume_tags.end());
    for (int v : volume_tags) check_manifold(path, v);
    // Frontal-Delaunay with our curvature sizes first; if the mesher crashes or leaves a face
    // broken, Gmsh's curvature sizes, a uniform finer mesh, then the other algorithms.
    struct Attempt {
      int algorithm;
      double curvature;  // elements per 2 pi by Gmsh (0: off)
      double size;       // relative to mesh_size
      bool point_sizes;  // our curvature sizes at the points
    };
    const Attempt attempts[] = {{6, 0, 1, true}, {6, options.elements_per_circle, 1, false}, {6, 0, 0.5, false}, {5, 0, 1, true}, {1, 0, 1, false}};
    auto set_sizes = [&](double curved_scale) {
      set_curvature_point_sizes(mesh_size, 1e-7 * diagonal, options.elements_per_circle,
                                options.volume_tolerance, std::min(options.min_elements_per_circle, options.elements_per_circle),
                                curved_scale);
    };
    set_sizes(1);
    // The faceted volume's error, worst over the solids (relative).
    auto volume_error = [](const std::vector<Solid>& solids) {
      double worst = 0;
      for (const Solid& s : solids)
        worst = std::max(worst, std::fabs(signed_volume(s.boundary.nodes, s.boundary.triangles) - s.volume) / s.volume);
      return worst;
    };
    std::string failure;
    std::vector<Solid> first;  // a first triangulation over the volume tolerance, kept if the finer one fails
    for (int k = 0; k < static_cast<int>(std::size(attempts)); ++k) {
      const Attempt& a = attempts[k];
      mesh_options.set(a.algorithm, a.curvature, a.size * mesh_size, a.point_sizes);
      MeshData mesh;
      std::string why;
      bool timed_out = false;
      if (!mesh_in_children(kMeshTimeoutSeconds, mesher_processes(options.mesher_processes), mesh, why, timed_out)) {
        if (failure.empty()) failure = path + ": cannot triangulate the boundary (" + why + ")";
        if (!first.empty()) return first;
        if (timed_out) break;  // a mesher that loops once likely loops again: report, do not wait
        continue;
      }
      try {
        std::vector<Solid> solids;
        for (int v : volume_tags) solids.push_back(build_solid(path, model, v, mesh, diagonal, options.sample_free_form));
        // The budget's chords assume the cap on elements per circle is enough; where the faceted
        // volume still misses the tolerance (a sphere, a torus: curved all over, no hole to make
        // up for it), the curved faces are meshed once more with chords shortened by the measured
        // error (it goes as the chord squared), aiming at 0.8 of the tolerance.
        const bool may_refine = options.volume_tolerance > 0 && a.point_sizes && first.empty();
        const double err = may_refine ? volume_error(solids) : 0;
        if (may_refine && err > options.volume_tolerance) {
          first = std::move(solids);
          set_sizes(std::max(0.25, std::sqrt(0.8 * options.volume_tolerance / err)));
          --k;  // the same attempt, finer
          continue;
        }
        return solids;
      } catch (const MeshFailure& e) {
        if (failure.empty()) failure = e.what();
        if (!first.empty()) return first;
      }
    }
    throw InputError(failure);
  } catch (...) {
    rethrow_as_input_error(path, "cannot build the solids");
  }
}

}  // namespace medmesh::gmsh_io
