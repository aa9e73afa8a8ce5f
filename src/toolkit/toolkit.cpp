// The medial object toolkit of Price, Stops & Butlin, "A medial object toolkit for meshing and
// other applications" (IMR 1995): low-level functions (radius, edge length, face area, defining
// entities, medial entities, touching points), intermediate functions (min/max radius, aspect
// ratio, taper) and topology traversal.
//
// A medial edge is a polyline of samples on its exact bisector. Lengths are polyline lengths.
// Radii are evaluated exactly wherever the object face is known (2D): the radius at a point of a
// medial edge is its distance to the edge's defining entities (their mean, see EdgeCurve::radius).
// Otherwise the stored sample radii are interpolated linearly.
// The points handed out by point_at_length and resample are moreover moved onto the exact bisector
// in 2D (EdgeCurve::onto_bisector): the polyline is only within MedialObject::tolerance of it.
// In 3D the radius off the stored nodes is the mean distance to the defining entities of the
// solid (SolidDistance); the nodes keep their stored radius (they are on the exact surface, and
// a closest-point query on a CAD face costs microseconds: the JSON writer asks for every figure
// of every edge).
#include "toolkit/toolkit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>

#include "core/errors.hpp"

namespace medmesh::toolkit {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string ref_name(MedialRef m) {
  return "medial " + std::string(to_string(m.kind)) + " " + std::to_string(m.id);
}

const MedialVertex& vertex_at(const MedialObject& mo, int i, const char* fn) {
  if (i < 0 || static_cast<std::size_t>(i) >= mo.vertices.size())
    throw InvalidArgument(std::string(fn) + ": no medial vertex " + std::to_string(i) + " (the medial object has " +
                          std::to_string(mo.vertices.size()) + ")");
  return mo.vertices[i];
}

const MedialEdge& edge_at(const MedialObject& mo, int i, const char* fn) {
  if (i < 0 || static_cast<std::size_t>(i) >= mo.edges.size())
    throw InvalidArgument(std::string(fn) + ": no medial edge " + std::to_string(i) + " (the medial object has " +
                          std::to_string(mo.edges.size()) + ")");
  const MedialEdge& e = mo.edges[i];
  if (e.geometry.empty())
    throw InvalidArgument(std::string(fn) + ": medial edge " + std::to_string(i) + " has no geometry");
  return e;
}

const MedialFace& face_at(const MedialObject& mo, int i, const char* fn) {
  if (mo.dimension == 2)
    throw InvalidArgument(std::string(fn) + ": medial face " + std::to_string(i) +
                          " requested, but a medial axis (2D) has no faces");
  if (i < 0 || static_cast<std::size_t>(i) >= mo.faces.size())
    throw InvalidArgument(std::string(fn) + ": no medial face " + std::to_string(i) + " (the medial object has " +
                          std::to_string(mo.faces.size()) + ")");
  return mo.faces[i];
}

void check_triangles(const MedialFace& f, int id, const char* fn) {
  for (std::size_t t = 0; t < f.triangles.size(); ++t)
    for (int k : f.triangles[t])
      if (k < 0 || static_cast<std::size_t>(k) >= f.points.size())
        throw InvalidArgument(std::string(fn) + ": medial face " + std::to_string(id) + " triangle " +
                              std::to_string(t) + " uses point " + std::to_string(k) + ", out of range");
}

Vec3 lerp(Vec3 a, Vec3 b, double f) { return a + (b - a) * f; }

/// Closest point on segment ab to p; `f` receives the fraction along ab.
Vec3 closest_on_segment(Vec3 a, Vec3 b, Vec3 p, double* f) {
  Vec3 d = b - a;
  double l2 = dot(d, d);
  double t = l2 > 0 ? std::clamp(dot(p - a, d) / l2, 0.0, 1.0) : 0.0;
  *f = t;
  return a + d * t;
}

/// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5), with
/// barycentric weights of a, b, c.
Vec3 closest_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c, double w[3]) {
  Vec3 ab = b - a, ac = c - a, ap = p - a;
  double d1 = dot(ab, ap), d2 = dot(ac, ap);
  auto set = [&](double wa, double wb, double wc) { w[0] = wa; w[1] = wb; w[2] = wc; };
  if (d1 <= 0 && d2 <= 0) { set(1, 0, 0); return a; }
  Vec3 bp = p - b;
  double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) { set(0, 1, 0); return b; }
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    double v = d1 / (d1 - d3);
    set(1 - v, v, 0);
    return a + ab * v;
  }
  Vec3 cp = p - c;
  double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) { set(0, 0, 1); return c; }
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    double v = d2 / (d2 - d6);
    set(1 - v, 0, v);
    return a + ac * v;
  }
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    double v = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    set(0, 1 - v, v);
    return b + (c - b) * v;
  }
  double denom = va + vb + vc;
  if (!(denom != 0)) {  // degenerate triangle: fall back to its edges
    double f;
    Vec3 q0 = closest_on_segment(a, b, p, &f);
    double best = dist(p, q0);
    Vec3 best_q = q0;
    set(1 - f, f, 0);
    Vec3 q1 = closest_on_segment(a, c, p, &f);
    if (dist(p, q1) < best) { best = dist(p, q1); best_q = q1; set(1 - f, 0, f); }
    Vec3 q2 = closest_on_segment(b, c, p, &f);
    if (dist(p, q2) < best) { best_q = q2; set(0, 1 - f, f); }
    return best_q;
  }
  double v = vb / denom, u = vc / denom;
  set(1 - v - u, v, u);
  return a + ab * v + ac * u;
}

/// Distance from a point to one object entity of a solid: a face through the exact
/// SurfaceGeometry, an edge through its polyline, a vertex exactly. Resolved once.
class SolidDistance {
 public:
  /// \return false if the solid lacks the entity (then the object is not usable).
  bool resolve(const Solid& solid, ObjectRef d) {
    solid_ = &solid;
    ref_ = d;
    switch (d.kind) {
      case EntityKind::Face: return solid.geometry && solid.face_index(d.id) >= 0;
      case EntityKind::Edge: {
        int i = solid.edge_index(d.id);
        if (i < 0 || solid.edges[i].polyline.empty()) return false;
        edge_ = &solid.edges[i];
        return true;
      }
      case EntityKind::Vertex: {
        int i = solid.vertex_index(d.id);
        if (i < 0) return false;
        point_ = solid.vertices[i].point;
        return true;
      }
    }
    return false;
  }
  double distance(Vec3 q) const {
    if (ref_.kind == EntityKind::Face) return solid_->geometry->closest_point(ref_.id, q).distance;
    return dist(q, touch(q).point);
  }
  /// The closest point: (u, v) on a face, the arc length along an edge's polyline.
  TouchingPoint touch(Vec3 q) const {
    TouchingPoint t;
    t.entity = ref_;
    switch (ref_.kind) {
      case EntityKind::Face: {
        SurfacePoint sp = solid_->geometry->closest_point(ref_.id, q);
        t.point = sp.point;
        t.parameter = sp.u;
        t.parameter_v = sp.v;
        break;
      }
      case EntityKind::Edge: {
        const auto& pl = edge_->polyline;
        double best = kInf, acc = 0;
        t.point = pl.front();
        for (std::size_t i = 0; i + 1 < pl.size(); ++i) {
          double f;
          Vec3 c = closest_on_segment(pl[i], pl[i + 1], q, &f);
          double l = dist(pl[i], pl[i + 1]);
          if (dist(q, c) < best) {
            best = dist(q, c);
            t.point = c;
            t.parameter = acc + f * l;
          }
          acc += l;
        }
        break;
      }
      case EntityKind::Vertex: t.point = point_; break;
    }
    return t;
  }

 private:
  const Solid* solid_ = nullptr;
  ObjectRef ref_;
  const SolidEdge* edge_ = nullptr;
  Vec3 point_;
};

/// The defining entities of a 3D medial entity resolved on the solid; empty if any is missing.
std::vector<SolidDistance> resolve_all(const MedialObject& mo, const std::vector<ObjectRef>& defining) {
  std::vector<SolidDistance> out;
  if (mo.dimension != 3 || !mo.solid || defining.empty()) return out;
  out.resize(defining.size());
  for (std::size_t i = 0; i < defining.size(); ++i)
    if (!out[i].resolve(*mo.solid, defining[i])) return {};
  return out;
}

/// Mean distance to the resolved entities (equal to each on the exact medial surface).
double mean_distance(const std::vector<SolidDistance>& ds, Vec3 q) {
  double sum = 0;
  for (const SolidDistance& d : ds) sum += d.distance(q);
  return sum / static_cast<double>(ds.size());
}

/// Distance from a point to one object entity of a face, resolved once (no id look-up per call).
/// Gives exactly Face::closest(entity, q).distance.
class EntityDistance {
 public:
  EntityDistance(const Face& face, ObjectRef d) : face_(face) {
    if (d.kind == EntityKind::Vertex) point_ = face.vertices[face.vertex_index(d.id)].p;
    else edge_ = &face.edges[face.edge_index(d.id)];
  }
  double operator()(Vec2 q) const { return edge_ ? edge_->closest(face_, q).distance : dist(q, point_); }

 private:
  const Face& face_;
  const ObjectEdge* edge_ = nullptr;
  Vec2 point_;
};

/// A medial edge as a curve parametrised by arc length, with its (exact where possible) radius.
class EdgeCurve {
 public:
  EdgeCurve(const MedialObject& mo, int index, const char* fn) : mo_(mo), e_(edge_at(mo, index, fn)), index_(index) {
    cum_.reserve(e_.geometry.size());
    double acc = 0;
    cum_.push_back(0);
    for (std::size_t i = 1; i < e_.geometry.size(); ++i) {
      acc += dist(e_.geometry[i - 1].p, e_.geometry[i].p);
      cum_.push_back(acc);
    }
    if (mo.dimension == 2 && mo.face && !e_.defining.empty() && mo.face->has(e_.defining[0])) {
      exact_ = true;
      all_defining_ = std::all_of(e_.defining.begin(), e_.defining.end(),
                                  [&](const ObjectRef& d) { return mo.face->has(d); });
      // Line edges are exact with their two ends; the others are projected (onto_bisector).
      projects_ = all_defining_ && e_.defining.size() == 2 && e_.kind != BisectorKind::Line;
    } else if (mo.dimension == 3) {
      solid_ = resolve_all(mo, e_.defining);
    }
  }

  const MedialEdge& edge() const { return e_; }
  /// The 2D face when the radius is exact, else null.
  const Face* face() const { return exact_ ? mo_.face.get() : nullptr; }
  bool is2d() const { return mo_.dimension == 2; }
  /// 3D with the solid: exact radius off the nodes, the stored radius at them.
  bool keeps_nodes() const { return !solid_.empty(); }
  /// True if arc length s falls on a stored node (within round-off of its arc length).
  bool at_node(double s) const {
    if (segments() == 0) return true;
    s = std::clamp(s, 0.0, length());
    std::size_t i = segment_of(s);
    return s <= cum_[i] || s >= cum_[i + 1];
  }
  int index() const { return index_; }
  double length() const { return cum_.back(); }
  std::size_t segments() const { return e_.geometry.size() - 1; }
  double cum(std::size_t i) const { return cum_[i]; }

  /// Index of the polyline segment holding arc length s (clamped), for a polyline of >= 2 points.
  std::size_t segment_of(double s) const {
    if (segments() == 0) return 0;
    auto it = std::upper_bound(cum_.begin(), cum_.end(), s);
    std::size_t i = it == cum_.begin() ? 0 : static_cast<std::size_t>(it - cum_.begin()) - 1;
    return std::min(i, segments() - 1);
  }

  /// Point and interpolated sample radius at arc length s (clamped).
  MedialSample interpolate(double s) const {
    if (segments() == 0) return e_.geometry.front();
    s = std::clamp(s, 0.0, length());
    std::size_t i = segment_of(s);
    double l = cum_[i + 1] - cum_[i];
    double f = l > 0 ? std::clamp((s - cum_[i]) / l, 0.0, 1.0) : 0.0;
    const MedialSample &a = e_.geometry[i], &b = e_.geometry[i + 1];
    if (s >= length()) return e_.geometry.back();
    return {lerp(a.p, b.p, f), a.r + (b.r - a.r) * f};
  }

  /// The radius at a point of the edge (exact when the face is known, else `fallback`).
  /// On the exact bisector every defining entity is at the same distance, the radius. The stored
  /// polyline is within the tolerance of the bisector, and at a point off it by delta the mean of
  /// the distances to the defining entities errs by O(delta^2) (the first-order terms cancel, the
  /// distance gradients being mirror images across the bisector), where one distance errs by
  /// O(delta); so the mean is used.
  double radius(Vec3 p, double fallback) const {
    if (!solid_.empty()) return mean_distance(solid_, p);
    if (!exact_) return fallback;
    if (!all_defining_ || e_.defining.size() == 1) return mo_.face->closest(e_.defining[0], p.xy()).distance;
    double sum = 0;
    for (const ObjectRef& d : e_.defining) sum += mo_.face->closest(d, p.xy()).distance;
    return sum / static_cast<double>(e_.defining.size());
  }

  /// Point and radius (exact where possible) at arc length s.
  MedialSample at(double s) const {
    MedialSample m = interpolate(s);
    if (!(keeps_nodes() && at_node(s))) m.r = radius(m.p, m.r);
    return m;
  }
  double radius_at_length(double s) const { return at(s).r; }

  /// Point and radius at arc length s (clamped), the point on the exact bisector: as `at`, then
  /// moved by onto_bisector. The two ends are the vertices and are never moved.
  MedialSample on_curve_at(double s) const {
    s = std::clamp(s, 0.0, length());
    MedialSample m = interpolate(s);
    if (projects_ && s > 0 && s < length()) m.p = onto_bisector(m.p, segment_of(s));
    if (!(keeps_nodes() && at_node(s))) m.r = radius(m.p, m.r);
    return m;
  }

  /// Moves p, a point of polyline segment i, onto the exact bisector of the two defining entities
  /// A and B: the root of f(q) = d(q, A) - d(q, B) along the segment's normal within
  /// +-(4 tolerance + 1e-12 diagonal) (the polyline is within the tolerance of the curve),
  /// bracketed by a sign change and bisected until the point stops changing (at most 64 steps).
  /// Without a sign change there (or off a zero-length segment) p is returned unchanged.
  Vec3 onto_bisector(Vec3 p, std::size_t i) const {
    if (!projects_) return p;
    const auto& g = e_.geometry;
    Vec2 n = perp(normalized(g[i + 1].p.xy() - g[i].p.xy()));
    if (n == Vec2{}) return p;
    const Face& face = *mo_.face;
    EntityDistance da(face, e_.defining[0]), db(face, e_.defining[1]);
    const Vec2 q0 = p.xy();
    auto point = [&](double t) { return q0 + n * t; };
    auto f = [&](Vec2 q) { return da(q) - db(q); };
    const double f0 = f(q0);
    if (f0 == 0 || !std::isfinite(f0)) return p;
    if (window_ < 0) window_ = 4 * mo_.tolerance + 1e-12 * mo_.face->diagonal();
    const double h = window_;
    if (!(h > 0)) return p;
    auto opposite = [&](double fx) { return fx == 0 || (fx > 0) != (f0 > 0); };
    const double fp = f(point(h)), fm = f(point(-h));
    bool up = opposite(fp), down = opposite(fm);
    if (up && down) {  // two roots in reach (rare): the nearer, by the larger |f| at the far end
      up = std::fabs(fp) >= std::fabs(fm);
      down = !up;
    }
    if (!up && !down) return p;
    double lo = 0, hi = up ? h : -h;  // f(lo) has the sign of f0, f(hi) the other (or is 0)
    double flo = f0, fhi = up ? fp : fm;
    Vec2 qlo = q0, qhi = point(hi);
    for (int it = 0; it < 64 && fhi != 0; ++it) {
      double mid = 0.5 * (lo + hi);
      Vec2 qm = point(mid);
      if (qm == qlo || qm == qhi) break;  // adjacent representable points: done
      double fmid = f(qm);
      if (!std::isfinite(fmid)) break;
      if (opposite(fmid)) { hi = mid; qhi = qm; fhi = fmid; }
      else { lo = mid; qlo = qm; flo = fmid; }
    }
    Vec2 q = std::fabs(fhi) <= std::fabs(flo) ? qhi : qlo;
    return Vec3(q, p.z);
  }

  struct Projection {
    Vec3 point;
    double s = 0;
    double distance = kInf;
    double sample_r = 0;  ///< interpolated stored radius there
  };
  Projection project(Vec3 p) const {
    Projection best;
    if (segments() == 0) {
      best.point = e_.geometry.front().p;
      best.distance = dist(p, best.point);
      best.sample_r = e_.geometry.front().r;
      return best;
    }
    for (std::size_t i = 0; i < segments(); ++i) {
      const MedialSample &a = e_.geometry[i], &b = e_.geometry[i + 1];
      double f;
      Vec3 q = closest_on_segment(a.p, b.p, p, &f);
      double d = dist(p, q);
      if (d < best.distance) {
        best.distance = d;
        best.point = q;
        best.s = cum_[i] + f * (cum_[i + 1] - cum_[i]);
        best.sample_r = a.r + f * (b.r - a.r);
      }
    }
    return best;
  }

 private:
  const MedialObject& mo_;
  const MedialEdge& e_;
  int index_;
  std::vector<double> cum_;
  bool exact_ = false;
  bool all_defining_ = false;
  bool projects_ = false;       ///< points handed out are moved onto the exact bisector
  std::vector<SolidDistance> solid_;  ///< 3D: the defining entities on the solid (empty: interpolate)
  mutable double window_ = -1;  ///< half-width of the projection search, computed on first use
};

/// Fine samples along an edge: every geometry point plus an even number of equal subdivisions of
/// every polyline segment (so that consecutive pairs of intervals never straddle two segments).
struct Fine {
  std::vector<double> s;
  std::vector<MedialSample> m;
  std::size_t size() const { return s.size(); }
};

Fine fine_samples(const EdgeCurve& c) {
  Fine out;
  std::size_t nseg = c.segments();
  if (nseg == 0) {
    out.s.push_back(0);
    out.m.push_back(c.at(0));
    return out;
  }
  // How finely to look depends on how the radius can vary: linear along a line-line bisector
  // (the ends suffice), unimodal along point-point and point-line bisectors, anything along
  // conics and sampled curves.
  const MedialEdge& me = c.edge();
  double target = 256.0;
  if (me.kind == BisectorKind::Line) {
    bool line_line = me.defining.size() == 2 && me.defining[0].kind == EntityKind::Edge &&
                     me.defining[1].kind == EntityKind::Edge;
    target = line_line ? 2.0 : 128.0;
  } else if (me.kind == BisectorKind::Parabola) {
    target = 64.0;
  }
  // 3D: the nodes are at most a sample step apart on the exact curve, and an exact radius costs
  // closest-point queries on CAD faces: a midpoint per segment, at least 16 intervals in all.
  if (!c.is2d()) target = 16.0;
  int sub = static_cast<int>(std::ceil(target / static_cast<double>(nseg)));
  sub = std::clamp(sub + (sub % 2), 2, 256);
  out.s.reserve(nseg * sub + 1);
  out.m.reserve(nseg * sub + 1);
  const auto& g = c.edge().geometry;
  for (std::size_t i = 0; i < nseg; ++i) {
    double s0 = c.cum(i), s1 = c.cum(i + 1);
    for (int k = i == 0 ? 0 : 1; k <= sub; ++k) {
      double f = double(k) / sub;
      MedialSample m{lerp(g[i].p, g[i + 1].p, f), g[i].r + (g[i + 1].r - g[i].r) * f};
      if (k == sub) m = g[i + 1];
      const bool node = k == sub || k == 0;
      if (!(c.keeps_nodes() && node)) m.r = c.radius(m.p, m.r);
      out.s.push_back(k == sub ? s1 : s0 + f * (s1 - s0));
      out.m.push_back(m);
    }
  }
  return out;
}

/// Golden-section search for the minimum of f on [a, b]; returns the best abscissa found.
template <class F>
double golden_min(F&& f, double a, double b) {
  const double g = (std::sqrt(5.0) - 1) / 2;
  double tol = 1e-13 * std::max({1.0, std::fabs(a), std::fabs(b)});
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = f(x1), f2 = f(x2);
  for (int it = 0; it < 200 && b - a > tol; ++it) {
    if (f1 <= f2) {
      b = x2; x2 = x1; f2 = f1;
      x1 = b - g * (b - a); f1 = f(x1);
    } else {
      a = x1; x1 = x2; f1 = f2;
      x2 = a + g * (b - a); f2 = f(x2);
    }
  }
  return f1 <= f2 ? x1 : x2;
}

/// Refines the extreme near fine sample k (sign +1: minimum, -1: maximum).
RadiusExtreme refine(const EdgeCurve& c, const Fine& fine, std::size_t k, double sign) {
  RadiusExtreme best{fine.m[k].r, fine.m[k].p, fine.s[k]};
  std::size_t lo = k > 0 ? k - 1 : k, hi = k + 1 < fine.size() ? k + 1 : k;
  if (fine.s[hi] > fine.s[lo]) {
    double s = golden_min([&](double x) { return sign * c.radius_at_length(x); }, fine.s[lo], fine.s[hi]);
    MedialSample m = c.at(s);
    if (sign * m.r < sign * best.radius) best = {m.r, m.p, s};
  }
  return best;
}

RadiusExtreme edge_extreme(const EdgeCurve& c, double sign) {
  // Along line and parabola bisectors the radius is linear or has a single minimum: the maximum
  // is at an end, and so is the minimum of a line-line bisector. No sampling needed there.
  const MedialEdge& me = c.edge();
  // (2D only: in 3D the kind does not tell how the radius varies.)
  bool straight_sites = c.is2d() && (me.kind == BisectorKind::Line || me.kind == BisectorKind::Parabola);
  bool line_line = me.kind == BisectorKind::Line && me.defining.size() == 2 &&
                   me.defining[0].kind == EntityKind::Edge && me.defining[1].kind == EntityKind::Edge;
  if (straight_sites && (sign < 0 || line_line) && !me.geometry.empty()) {
    const MedialSample &a = me.geometry.front(), &b = me.geometry.back();
    bool first = sign * a.r <= sign * b.r;
    return first ? RadiusExtreme{a.r, a.p, 0.0} : RadiusExtreme{b.r, b.p, c.length()};
  }
  if (straight_sites && sign > 0 && c.face() && me.defining.size() == 2 && !me.geometry.empty()) {
    // The minimum in closed form: along a point-point bisector at the foot of either point, along
    // a parabola at its apex (where the radius is half the focus-directrix distance), if inside.
    const Face& face = *c.face();
    const MedialSample &a = me.geometry.front(), &b = me.geometry.back();
    RadiusExtreme best = a.r <= b.r ? RadiusExtreme{a.r, a.p, 0.0} : RadiusExtreme{b.r, b.p, c.length()};
    auto consider = [&](Vec2 p) {
      // Arc length of p along the stored polyline (it lies on the curve).
      const auto& g = me.geometry;
      double s_best = 0, d_best = INFINITY, acc = 0;
      for (std::size_t i = 1; i < g.size(); ++i) {
        Vec2 p0 = g[i - 1].p.xy(), p1 = g[i].p.xy();
        double l = dist(p0, p1);
        double t = l > 0 ? std::clamp(dot(p - p0, p1 - p0) / (l * l), 0.0, 1.0) : 0.0;
        double d = dist(p, p0 + (p1 - p0) * t);
        if (d < d_best) { d_best = d; s_best = acc + t * l; }
        acc += l;
      }
      double r = face.closest(me.defining[0], p).distance;
      if (r < best.radius) best = {r, Vec3(p), s_best};
    };
    ObjectRef d0 = me.defining[0], d1 = me.defining[1];
    if (me.kind == BisectorKind::Line && d0.kind == EntityKind::Vertex && d1.kind == EntityKind::Vertex) {
      Vec2 q = face.vertices[face.vertex_index(d0.id)].p, pa = a.p.xy(), pb = b.p.xy();
      double l2 = norm2(pb - pa);
      double t = l2 > 0 ? dot(q - pa, pb - pa) / l2 : 0.0;
      if (t > 0 && t < 1) consider(pa + (pb - pa) * t);
      return best;
    }
    if (me.kind == BisectorKind::Parabola) {
      ObjectRef fv = d0.kind == EntityKind::Vertex ? d0 : d1, le = d0.kind == EntityKind::Vertex ? d1 : d0;
      const ObjectEdge& line = face.edges[face.edge_index(le.id)];
      Vec2 F = face.vertices[face.vertex_index(fv.id)].p, la = face.vertices[line.v0].p;
      Vec2 u = normalized(face.vertices[line.v1].p - la);
      double tf = dot(F - la, u), t0 = dot(a.p.xy() - la, u), t1 = dot(b.p.xy() - la, u);
      if ((tf - t0) * (tf - t1) < 0) {
        Vec2 foot = la + u * tf;
        consider((F + foot) * 0.5);
      }
      return best;
    }
  }
  Fine fine = fine_samples(c);
  std::size_t k = 0;
  for (std::size_t i = 1; i < fine.size(); ++i)
    if (sign * fine.m[i].r < sign * fine.m[k].r) k = i;
  return refine(c, fine, k, sign);
}

/// The nearest point of a medial face's triangulation (its points if it has no triangles).
struct FaceProjection {
  Vec3 point;
  double distance = kInf;
  double sample_r = 0;   ///< radius interpolated linearly from the nodes there
  bool at_node = false;  ///< the point is a node (a barycentric weight is 1)
};
FaceProjection project_on_face(const MedialFace& f, Vec3 p) {
  FaceProjection best;
  for (const auto& t : f.triangles) {
    double w[3];
    Vec3 q = closest_on_triangle(p, f.points[t[0]].p, f.points[t[1]].p, f.points[t[2]].p, w);
    double d = dist(p, q);
    if (d < best.distance) {
      best.distance = d;
      best.point = q;
      best.sample_r = w[0] * f.points[t[0]].r + w[1] * f.points[t[1]].r + w[2] * f.points[t[2]].r;
      best.at_node = w[0] == 1 || w[1] == 1 || w[2] == 1;
      if (best.at_node) best.point = f.points[t[w[0] == 1 ? 0 : w[1] == 1 ? 1 : 2]].p;
    }
  }
  if (f.triangles.empty()) {
    for (const auto& s : f.points)
      if (dist(p, s.p) < best.distance) {
        best.distance = dist(p, s.p);
        best.point = s.p;
        best.sample_r = s.r;
        best.at_node = true;
      }
  }
  return best;
}

/// The radius at a projected point of a face: stored at a node, else exact where the solid is
/// known, else interpolated.
double face_radius(const MedialObject& mo, const MedialFace& f, const FaceProjection& pr) {
  if (pr.at_node) return pr.sample_r;
  std::vector<SolidDistance> ds = resolve_all(mo, f.defining);
  return ds.empty() ? pr.sample_r : mean_distance(ds, pr.point);
}

/// Diameter of a point set: exact (all pairs) up to 4096 points; above, the largest width over
/// 400 directions spread on a hemisphere (a lower bound: any direction is within about 0.09 rad
/// of one of them, so the width there is at least cos(0.09) > 0.995 of the diameter).
double diameter(const std::vector<Vec3>& pts) {
  const std::size_t n = pts.size();
  if (n < 2) return 0;
  double best2 = 0;
  if (n <= 4096) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        Vec3 d = pts[i] - pts[j];
        best2 = std::max(best2, dot(d, d));
      }
    return std::sqrt(best2);
  }
  constexpr int kDirections = 400;
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  double best = 0;
  for (int k = 0; k < kDirections; ++k) {
    double z = (k + 0.5) / kDirections;  // hemisphere z in (0, 1)
    double rho = std::sqrt(1 - z * z), phi = golden * k;
    Vec3 d{rho * std::cos(phi), rho * std::sin(phi), z};
    double lo = kInf, hi = -kInf;
    for (const Vec3& p : pts) {
      double t = dot(p, d);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    best = std::max(best, hi - lo);
  }
  return best;
}

RadiusExtreme point_extreme(const std::vector<MedialSample>& pts, double sign, const std::string& what) {
  if (pts.empty()) throw InvalidArgument(what + " has no points");
  std::size_t k = 0;
  for (std::size_t i = 1; i < pts.size(); ++i)
    if (sign * pts[i].r < sign * pts[k].r) k = i;
  return {pts[k].r, pts[k].p, static_cast<double>(k)};
}

RadiusExtreme extreme(const MedialObject& mo, MedialRef m, double sign, const char* fn) {
  switch (m.kind) {
    case EntityKind::Vertex: {
      const MedialVertex& v = vertex_at(mo, m.id, fn);
      return {v.radius, v.point, 0};
    }
    case EntityKind::Edge:
      return edge_extreme(EdgeCurve(mo, m.id, fn), sign);
    case EntityKind::Face:
      return point_extreme(face_at(mo, m.id, fn).points, sign, ref_name(m));
  }
  throw InvalidArgument(std::string(fn) + ": bad medial entity kind");
}

/// Integral of r ds along the edge (composite Simpson on the fine samples).
double radius_integral(const Fine& fine) {
  double sum = 0;
  std::size_t n = fine.size();
  if (n < 3) return n == 2 ? 0.5 * (fine.m[0].r + fine.m[1].r) * (fine.s[1] - fine.s[0]) : 0.0;
  for (std::size_t i = 0; i + 2 < n; i += 2) {
    double h = fine.s[i + 2] - fine.s[i];
    sum += h / 6 * (fine.m[i].r + 4 * fine.m[i + 1].r + fine.m[i + 2].r);
  }
  return sum;
}

}  // namespace

// ------------------------------------------------------------------ low level

double radius_at(const MedialObject& mo, Vec3 p, MedialRef on, double* off_distance) {
  const char* fn = "radius_at";
  auto report = [&](double d) {
    if (off_distance) *off_distance = d;
  };
  if (on.id >= 0) {
    switch (on.kind) {
      case EntityKind::Vertex: {
        const MedialVertex& v = vertex_at(mo, on.id, fn);
        report(dist(p, v.point));
        return v.radius;
      }
      case EntityKind::Edge: {
        EdgeCurve c(mo, on.id, fn);
        auto pr = c.project(p);
        report(pr.distance);
        return c.radius(pr.point, pr.sample_r);
      }
      case EntityKind::Face: {
        const MedialFace& f = face_at(mo, on.id, fn);
        check_triangles(f, on.id, fn);
        FaceProjection pr = project_on_face(f, p);
        if (pr.distance == kInf) throw InvalidArgument("radius_at: " + ref_name(on) + " has no points");
        report(pr.distance);
        return face_radius(mo, f, pr);
      }
    }
    throw InvalidArgument("radius_at: bad medial entity kind");
  }

  // Nearest medial entity: vertices first (they win ties), then edges, then faces.
  double best = kInf;
  MedialRef which{EntityKind::Vertex, -1};
  for (std::size_t i = 0; i < mo.vertices.size(); ++i) {
    double d = dist(p, mo.vertices[i].point);
    if (d < best) { best = d; which = {EntityKind::Vertex, static_cast<int>(i)}; }
  }
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    if (mo.edges[i].geometry.empty()) continue;
    double d = EdgeCurve(mo, static_cast<int>(i), fn).project(p).distance;
    if (d < best) { best = d; which = {EntityKind::Edge, static_cast<int>(i)}; }
  }
  if (mo.dimension != 2) {
    for (std::size_t i = 0; i < mo.faces.size(); ++i) {
      check_triangles(mo.faces[i], static_cast<int>(i), fn);
      double d = project_on_face(mo.faces[i], p).distance;  // the radius only for the nearest
      if (d < best) { best = d; which = {EntityKind::Face, static_cast<int>(i)}; }
    }
  }
  if (which.id < 0) throw InvalidArgument("radius_at: the medial object is empty");
  return radius_at(mo, p, which, off_distance);
}

double edge_length(const MedialObject& mo, int edge) { return EdgeCurve(mo, edge, "edge_length").length(); }

double face_area(const MedialObject& mo, int face) {
  const MedialFace& f = face_at(mo, face, "face_area");
  double a = 0;
  check_triangles(f, face, "face_area");
  for (const auto& tr : f.triangles) {
    a += 0.5 * norm(cross(f.points[tr[1]].p - f.points[tr[0]].p, f.points[tr[2]].p - f.points[tr[0]].p));
  }
  return a;
}

std::vector<ObjectRef> defining_entities(const MedialObject& mo, MedialRef m) {
  const char* fn = "defining_entities";
  switch (m.kind) {
    case EntityKind::Vertex: return vertex_at(mo, m.id, fn).defining;
    case EntityKind::Edge:
      if (m.id < 0 || static_cast<std::size_t>(m.id) >= mo.edges.size())
        throw InvalidArgument(std::string(fn) + ": no medial edge " + std::to_string(m.id) + " (the medial object has " +
                              std::to_string(mo.edges.size()) + ")");
      return mo.edges[m.id].defining;
    case EntityKind::Face: return face_at(mo, m.id, fn).defining;
  }
  throw InvalidArgument(std::string(fn) + ": bad medial entity kind");
}

std::vector<MedialRef> medial_entities(const MedialObject& mo, ObjectRef o) {
  if (mo.dimension == 2 && mo.face) {
    if (o.kind == EntityKind::Face)
      throw InvalidArgument("medial_entities: object face " + std::to_string(o.id) +
                            " requested, but a 2D object has only vertices and edges");
    if (!mo.face->has(o))
      throw InvalidArgument("medial_entities: no object " + std::string(to_string(o.kind)) + " with id " +
                            std::to_string(o.id));
  }
  if (mo.dimension == 3 && mo.solid) {
    const Solid& s = *mo.solid;
    int i = o.kind == EntityKind::Face ? s.face_index(o.id) : o.kind == EntityKind::Edge ? s.edge_index(o.id)
                                                                                        : s.vertex_index(o.id);
    if (i < 0)
      throw InvalidArgument("medial_entities: the solid has no object " + std::string(to_string(o.kind)) + " with id " +
                            std::to_string(o.id));
  }
  auto refs = mo.medial_of(o);
  return {refs.begin(), refs.end()};
}

namespace {

/// 3D touching points at q from the defining entities. \throw InvalidArgument without the solid,
/// InternalError for a defining entity the solid lacks.
std::vector<TouchingPoint> touching_3d(const MedialObject& mo, MedialRef m, const std::vector<ObjectRef>& defining,
                                       Vec3 q) {
  if (!mo.solid || !mo.solid->geometry)
    throw InvalidArgument("touching_points: " + ref_name(m) + ": touching points need the solid and its geometry");
  std::vector<TouchingPoint> out;
  for (const ObjectRef& d : defining) {
    SolidDistance sd;
    if (!sd.resolve(*mo.solid, d))
      throw InternalError("touching_points: " + ref_name(m) + " is defined by object " + std::string(to_string(d.kind)) +
                          " " + std::to_string(d.id) + ", which the solid lacks");
    out.push_back(sd.touch(q));
  }
  return out;
}

}  // namespace

std::vector<TouchingPoint> touching_points(const MedialObject& mo, MedialRef m, Vec3 p) {
  const char* fn = "touching_points";
  switch (m.kind) {
    case EntityKind::Vertex: {
      const MedialVertex& v = vertex_at(mo, m.id, fn);
      if (!v.touching.empty() || mo.dimension != 3 || !mo.solid) return v.touching;
      return touching_3d(mo, m, v.defining, v.point);
    }
    case EntityKind::Edge: {
      EdgeCurve c(mo, m.id, fn);
      if (mo.dimension == 3) return touching_3d(mo, m, c.edge().defining, c.project(p).point);
      if (!mo.face || mo.dimension != 2)
        throw InvalidArgument("touching_points: medial edge " + std::to_string(m.id) +
                              ": touching points need the object face (2D)");
      Vec3 q = c.project(p).point;
      std::vector<TouchingPoint> out;
      for (const ObjectRef& d : c.edge().defining) {
        if (!mo.face->has(d))
          throw InternalError("touching_points: medial edge " + std::to_string(m.id) + " is defined by object " +
                              std::string(to_string(d.kind)) + " " + std::to_string(d.id) + ", which the face lacks");
        ClosestPoint cp = mo.face->closest(d, q.xy());
        TouchingPoint t;
        t.entity = d;
        t.point = Vec3(cp.point);
        t.parameter = d.kind == EntityKind::Vertex ? 0.0 : cp.parameter;
        out.push_back(t);
      }
      return out;
    }
    case EntityKind::Face: {
      const MedialFace& f = face_at(mo, m.id, fn);
      check_triangles(f, m.id, fn);
      FaceProjection pr = project_on_face(f, p);
      if (pr.distance == kInf) throw InvalidArgument("touching_points: " + ref_name(m) + " has no points");
      return touching_3d(mo, m, f.defining, pr.point);
    }
  }
  throw InvalidArgument(std::string(fn) + ": bad medial entity kind");
}

// ------------------------------------------------------------------ intermediate

RadiusExtreme min_radius(const MedialObject& mo, MedialRef m) { return extreme(mo, m, +1, "min_radius"); }
RadiusExtreme max_radius(const MedialObject& mo, MedialRef m) { return extreme(mo, m, -1, "max_radius"); }

std::vector<RadiusExtreme> constrictions(const MedialObject& mo, int edge) {
  EdgeCurve c(mo, edge, "constrictions");
  Fine fine = fine_samples(c);
  std::vector<RadiusExtreme> out;
  std::size_t n = fine.size();
  if (n < 3) return out;
  double rmax = 0;
  for (const auto& m : fine.m) rmax = std::max(rmax, m.r);
  if (!(rmax > 0)) return out;
  const double delta = 1e-9 * rmax;
  const double r_end = std::min(fine.m.front().r, fine.m.back().r);

  // Minima with a prominence of more than delta on both sides (peak detection with hysteresis),
  // so round-off ripples on a constant radius are not reported.
  std::vector<std::size_t> minima;
  double mx = fine.m[0].r, mn = kInf;
  std::size_t mn_at = 0;
  bool look_for_max = true;
  for (std::size_t i = 0; i < n; ++i) {
    double r = fine.m[i].r;
    if (r > mx) mx = r;
    if (r < mn) { mn = r; mn_at = i; }
    if (look_for_max) {
      if (r < mx - delta) { look_for_max = false; mn = r; mn_at = i; }
    } else if (r > mn + delta) {
      minima.push_back(mn_at);
      look_for_max = true;
      mx = r;
    }
  }
  for (std::size_t k : minima) {
    if (k == 0 || k + 1 >= n) continue;
    RadiusExtreme e = refine(c, fine, k, +1);
    if (e.radius < r_end - delta) out.push_back(e);
  }
  return out;
}

double aspect_ratio(const MedialObject& mo, int edge, AspectVariant v) {
  EdgeCurve c(mo, edge, "aspect_ratio");
  double len = c.length();
  if (!(len > 0)) return kInf;
  switch (v) {
    case AspectVariant::Average: return radius_integral(fine_samples(c)) / len / len;
    case AspectVariant::Maximum: return edge_extreme(c, -1).radius / len;
    case AspectVariant::Minimum: return edge_extreme(c, +1).radius / len;
  }
  throw InvalidArgument("aspect_ratio: bad variant");
}

double object_edge_aspect_ratio(const MedialObject& mo, int object_edge_id, AspectVariant v) {
  double olen = 0;
  if (mo.dimension == 3 && mo.solid) {
    int i = mo.solid->edge_index(object_edge_id);
    if (i < 0)
      throw InvalidArgument("object_edge_aspect_ratio: the solid has no object edge " + std::to_string(object_edge_id));
    const auto& pl = mo.solid->edges[i].polyline;
    for (std::size_t k = 1; k < pl.size(); ++k) olen += dist(pl[k - 1], pl[k]);
  } else {
    if (!mo.face)
      throw InvalidArgument("object_edge_aspect_ratio: object edge " + std::to_string(object_edge_id) +
                            ": the medial object has no object face");
    const ObjectEdge& oe = mo.face->edges[mo.face->edge_index(object_edge_id)];
    olen = oe.length(*mo.face);
  }
  double integral = 0, total = 0, rmax = -kInf, rmin = kInf, rsum = 0;
  int count = 0;
  for (const MedialRef& m : mo.medial_of({EntityKind::Edge, object_edge_id})) {
    if (m.kind != EntityKind::Edge) continue;
    EdgeCurve c(mo, m.id, "object_edge_aspect_ratio");
    Fine fine = fine_samples(c);
    integral += radius_integral(fine);
    total += c.length();
    RadiusExtreme lo = edge_extreme(c, +1), hi = edge_extreme(c, -1);
    rmin = std::min(rmin, lo.radius);
    rmax = std::max(rmax, hi.radius);
    rsum += 0.5 * (lo.radius + hi.radius);
    ++count;
  }
  if (count == 0) return 0;
  double r = 0;
  switch (v) {
    case AspectVariant::Average: r = total > 0 ? integral / total : rsum / count; break;
    case AspectVariant::Maximum: r = rmax; break;
    case AspectVariant::Minimum: r = rmin; break;
  }
  if (!(olen > 0)) return kInf;
  return r / olen;
}

Taper taper(const MedialObject& mo, int edge) {
  EdgeCurve c(mo, edge, "taper");
  Fine fine = fine_samples(c);
  Taper t;
  double r0 = fine.m.front().r, r1 = fine.m.back().r;
  double hi = std::max(r0, r1);
  t.end_ratio = hi > 0 ? std::min(r0, r1) / hi : 1.0;
  t.max_rate = 0;
  t.max_rate_at = fine.m.front().p;
  for (std::size_t i = 1; i < fine.size(); ++i) {
    double ds = fine.s[i] - fine.s[i - 1];
    if (!(ds > 0)) continue;
    double rate = std::fabs(fine.m[i].r - fine.m[i - 1].r) / ds;
    if (rate > t.max_rate) {
      t.max_rate = rate;
      t.max_rate_at = (fine.m[i].p + fine.m[i - 1].p) * 0.5;
    }
  }
  return t;
}

// ------------------------------------------------------------------ 3D faces

namespace {

/// Integral of r dA and area of a face, r linear on each triangle (exact for such r).
std::pair<double, double> radius_area_integral(const MedialFace& f) {
  double integral = 0, area = 0;
  for (const auto& t : f.triangles) {
    const MedialSample &a = f.points[t[0]], &b = f.points[t[1]], &c = f.points[t[2]];
    double ar = 0.5 * norm(cross(b.p - a.p, c.p - a.p));
    integral += ar * (a.r + b.r + c.r) / 3;
    area += ar;
  }
  return {integral, area};
}

double face_size(const MedialObject& mo, int face, FaceSize size) {
  return size == FaceSize::SqrtArea ? std::sqrt(face_area(mo, face)) : face_extent(mo, face);
}

}  // namespace

double mean_radius(const MedialObject& mo, int face) {
  const MedialFace& f = face_at(mo, face, "mean_radius");
  check_triangles(f, face, "mean_radius");
  auto [integral, area] = radius_area_integral(f);
  if (area > 0) return integral / area;
  if (f.points.empty()) throw InvalidArgument("mean_radius: medial face " + std::to_string(face) + " has no points");
  double sum = 0;  // no area: the mean of the nodes
  for (const auto& s : f.points) sum += s.r;
  return sum / static_cast<double>(f.points.size());
}

double face_extent(const MedialObject& mo, int face) {
  const MedialFace& f = face_at(mo, face, "face_extent");
  std::vector<Vec3> pts;
  pts.reserve(f.points.size());
  for (const auto& s : f.points) pts.push_back(s.p);
  return diameter(pts);
}

double face_aspect_ratio(const MedialObject& mo, int face, FaceSize size, AspectVariant v) {
  const MedialFace& f = face_at(mo, face, "face_aspect_ratio");
  check_triangles(f, face, "face_aspect_ratio");
  if (f.points.empty()) throw InvalidArgument("face_aspect_ratio: medial face " + std::to_string(face) + " has no points");
  double r = 0;
  switch (v) {
    case AspectVariant::Average: r = mean_radius(mo, face); break;
    case AspectVariant::Maximum: r = max_radius(mo, {EntityKind::Face, face}).radius; break;
    case AspectVariant::Minimum: r = min_radius(mo, {EntityKind::Face, face}).radius; break;
  }
  double d = face_size(mo, face, size);
  return d > 0 ? r / d : kInf;
}

double object_face_aspect_ratio(const MedialObject& mo, int object_face_id, FaceSize size, AspectVariant v) {
  if (mo.dimension != 3 || !mo.solid)
    throw InvalidArgument("object_face_aspect_ratio: object face " + std::to_string(object_face_id) +
                          ": the medial object has no solid");
  const Solid& solid = *mo.solid;
  int fi = solid.face_index(object_face_id);
  if (fi < 0)
    throw InvalidArgument("object_face_aspect_ratio: the solid has no object face " + std::to_string(object_face_id));
  double integral = 0, area = 0, rmax = -kInf, rmin = kInf;
  int count = 0;
  for (const MedialRef& m : mo.medial_of({EntityKind::Face, object_face_id})) {
    if (m.kind != EntityKind::Face) continue;
    const MedialFace& f = face_at(mo, m.id, "object_face_aspect_ratio");
    check_triangles(f, m.id, "object_face_aspect_ratio");
    if (f.points.empty()) continue;
    auto [i, a] = radius_area_integral(f);
    integral += i;
    area += a;
    rmin = std::min(rmin, min_radius(mo, m).radius);
    rmax = std::max(rmax, max_radius(mo, m).radius);
    ++count;
  }
  if (count == 0) return 0;
  double r = 0;
  switch (v) {
    case AspectVariant::Average: r = area > 0 ? integral / area : 0.5 * (rmin + rmax); break;
    case AspectVariant::Maximum: r = rmax; break;
    case AspectVariant::Minimum: r = rmin; break;
  }
  double d = 0;
  if (size == FaceSize::SqrtArea) {
    d = std::sqrt(std::max(0.0, solid.faces[fi].area));
  } else {
    std::vector<Vec3> pts;
    const BoundaryMesh& b = solid.boundary;
    std::vector<char> used(b.nodes.size(), 0);
    for (std::size_t t = 0; t < b.triangles.size() && t < b.triangle_face.size(); ++t)
      if (b.triangle_face[t] == object_face_id)
        for (int k : b.triangles[t])
          if (k >= 0 && static_cast<std::size_t>(k) < b.nodes.size() && !used[k]) {
            used[k] = 1;
            pts.push_back(b.nodes[k]);
          }
    d = diameter(pts);
  }
  return d > 0 ? r / d : kInf;
}

FaceTaper face_taper(const MedialObject& mo, int face) {
  const MedialFace& f = face_at(mo, face, "face_taper");
  check_triangles(f, face, "face_taper");
  if (f.points.empty()) throw InvalidArgument("face_taper: medial face " + std::to_string(face) + " has no points");
  FaceTaper t;
  double lo = kInf, hi = -kInf;
  for (const auto& s : f.points) {
    lo = std::min(lo, s.r);
    hi = std::max(hi, s.r);
  }
  t.ratio = hi > 0 ? lo / hi : 1.0;
  t.max_gradient_at = f.points.front().p;
  for (std::size_t i = 0; i < f.triangles.size(); ++i) {
    const auto& tr = f.triangles[i];
    const MedialSample &a = f.points[tr[0]], &b = f.points[tr[1]], &c = f.points[tr[2]];
    // Gradient of the linear interpolant in the triangle's plane: with e1 = b - a, e2 = c - a and
    // the Gram matrix G, grad r = [e1 e2] G^-1 (r_b - r_a, r_c - r_a).
    Vec3 e1 = b.p - a.p, e2 = c.p - a.p;
    double g11 = dot(e1, e1), g12 = dot(e1, e2), g22 = dot(e2, e2);
    double det = g11 * g22 - g12 * g12;
    if (!(det > 1e-24 * g11 * g22)) continue;  // degenerate triangle
    double d1 = b.r - a.r, d2 = c.r - a.r;
    double x = (g22 * d1 - g12 * d2) / det, y = (g11 * d2 - g12 * d1) / det;
    double g = norm(e1 * x + e2 * y);
    if (g > t.max_gradient) {
      t.max_gradient = g;
      t.max_gradient_at = (a.p + b.p + c.p) / 3;
      t.max_gradient_triangle = static_cast<int>(i);
    }
  }
  return t;
}

// ------------------------------------------------------------------ traversal

const std::vector<int>& edges_at_vertex(const MedialObject& mo, int vertex) {
  return vertex_at(mo, vertex, "edges_at_vertex").edges;
}

int other_end(const MedialObject& mo, int edge, int vertex) {
  if (edge < 0 || static_cast<std::size_t>(edge) >= mo.edges.size())
    throw InvalidArgument("other_end: no medial edge " + std::to_string(edge) + " (the medial object has " +
                          std::to_string(mo.edges.size()) + ")");
  const MedialEdge& e = mo.edges[edge];
  if (vertex == e.v0) return e.v1;
  if (vertex == e.v1) return e.v0;
  throw InvalidArgument("other_end: medial vertex " + std::to_string(vertex) + " is not an end of medial edge " +
                        std::to_string(edge) + " (ends " + std::to_string(e.v0) + ", " + std::to_string(e.v1) + ")");
}

MedialSample point_at_length(const MedialObject& mo, int edge, double s) {
  EdgeCurve c(mo, edge, "point_at_length");
  if (std::isnan(s)) throw InvalidArgument("point_at_length: medial edge " + std::to_string(edge) + ": s is NaN");
  return c.on_curve_at(s);
}

Vec3 tangent(const MedialObject& mo, int edge, double s) {
  EdgeCurve c(mo, edge, "tangent");
  const auto& g = c.edge().geometry;
  if (c.segments() == 0 || !(c.length() > 0))
    throw InvalidArgument("tangent: medial edge " + std::to_string(edge) + " has zero length");
  s = std::clamp(std::isnan(s) ? 0.0 : s, 0.0, c.length());
  std::size_t i = c.segment_of(s);
  // Skip zero-length segments: forwards first, then backwards.
  std::size_t j = i;
  while (j < c.segments() && !(c.cum(j + 1) > c.cum(j))) ++j;
  if (j == c.segments()) {
    j = i;
    while (j > 0 && !(c.cum(j + 1) > c.cum(j))) --j;
  }
  return normalized(g[j + 1].p - g[j].p);
}

Vec3 tangent_at_vertex(const MedialObject& mo, int edge, int vertex) {
  if (edge < 0 || static_cast<std::size_t>(edge) >= mo.edges.size())
    throw InvalidArgument("tangent_at_vertex: no medial edge " + std::to_string(edge) + " (the medial object has " +
                          std::to_string(mo.edges.size()) + ")");
  const MedialEdge& e = mo.edges[edge];
  if (vertex == e.v0) return tangent(mo, edge, 0.0);
  if (vertex == e.v1) return -tangent(mo, edge, edge_length(mo, edge));
  throw InvalidArgument("tangent_at_vertex: medial vertex " + std::to_string(vertex) +
                        " is not an end of medial edge " + std::to_string(edge));
}

std::vector<MedialSample> resample(const MedialObject& mo, int edge, double step) {
  EdgeCurve c(mo, edge, "resample");
  if (!(step > 0) || !std::isfinite(step))
    throw InvalidArgument("resample: medial edge " + std::to_string(edge) + ": step must be positive and finite, got " +
                          std::to_string(step));
  double len = c.length();
  double nd = std::ceil(len / step);
  if (nd > 1e8)
    throw InvalidArgument("resample: medial edge " + std::to_string(edge) + ": step " + std::to_string(step) +
                          " gives too many samples for length " + std::to_string(len));
  std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(nd));
  while (len / static_cast<double>(n) > step) ++n;
  std::vector<MedialSample> out;
  out.reserve(n + 1);
  for (std::size_t i = 0; i <= n; ++i) {
    double s = i == n ? len : len * static_cast<double>(i) / static_cast<double>(n);
    out.push_back(c.on_curve_at(s));
  }
  return out;
}

}  // namespace medmesh::toolkit
