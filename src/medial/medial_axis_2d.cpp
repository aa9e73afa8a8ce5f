// Medial axis of a planar face from Boost.Polygon's segment Voronoi diagram, refined onto the
// exact bisectors of the object entities. See medial_axis_2d.hpp for the method.
#include "medial/medial_axis_2d.hpp"

#include <algorithm>
#include <boost/polygon/voronoi.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <numeric>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>

#include "core/errors.hpp"

// ------------------------------------------------------------------ Boost.Polygon traits
namespace medmesh::detail {
struct IPoint {
  int x, y;
};
struct ISegment {
  IPoint p0, p1;
};
}  // namespace medmesh::detail

namespace boost::polygon {
template <>
struct geometry_concept<medmesh::detail::IPoint> {
  typedef point_concept type;
};
template <>
struct point_traits<medmesh::detail::IPoint> {
  typedef int coordinate_type;
  static inline coordinate_type get(const medmesh::detail::IPoint& p, orientation_2d o) {
    return o == HORIZONTAL ? p.x : p.y;
  }
};
template <>
struct geometry_concept<medmesh::detail::ISegment> {
  typedef segment_concept type;
};
template <>
struct segment_traits<medmesh::detail::ISegment> {
  typedef int coordinate_type;
  typedef medmesh::detail::IPoint point_type;
  static inline point_type get(const medmesh::detail::ISegment& s, direction_1d d) {
    return d.to_int() ? s.p1 : s.p0;
  }
};
}  // namespace boost::polygon

namespace medmesh {
namespace {

using detail::IPoint;
using detail::ISegment;
using VD = boost::polygon::voronoi_diagram<double>;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One Voronoi input segment: a straight piece of an object edge (the whole edge for a line,
// a chord for an arc or polyline), in loop order so the interior is on its left.
struct Site {
  Vec2 a, b;            // original (unsnapped) coordinates
  int edge = -1;        // index into face.edges
  int chord = 0;        // index of the chord within its edge
  int vertex_a = -1;    // index into face.vertices if `a` is an object vertex, else -1
  int vertex_b = -1;
  int prev = -1, next = -1;  // neighbouring sites along the loop
};

// What a Voronoi cell stands for.
struct CellInfo {
  bool is_segment = false;
  int site = -1;        // the Site this cell comes from
  bool at_start = true; // for a point cell: site.a (true) or site.b (false)
  ObjectRef entity;     // the object entity
  int edge = -1;        // index into face.edges when `entity` is an edge
  int joint = -1;       // a point cell at a smooth object vertex (mapped to an adjacent edge)
  Vec2 point;           // for a point cell: its position
};

// Residual of "distance from p to the entity of this cell = r", smooth near the solution:
// signed distance to the supporting line / circle for segment cells, distance to the point
// for point cells (an arc's joints are on its circle and use the circle).
struct Residual {
  enum Kind { Line, Circle, Point, Polyline } kind = Point;
  Vec2 a, n;           // Line: point and unit inward normal
  Vec2 c;              // Circle centre
  double R = 0;        // Circle radius
  double sign = 1;     // Circle: +1 if the interior is inside the circle (R - |p-c|), else -1
  Vec2 q;              // Point
  int edge = -1;       // Polyline: face edge
  ObjectRef entity;
};

// The Voronoi cells around a node: nearly always 3 or 4, so they are kept in the node itself (no
// heap allocation for each of the ~2n nodes); degenerate and merged nodes spill to the heap.
class CellList {
 public:
  CellList() = default;
  CellList(const CellList& o) { insert(end(), o.begin(), o.end()); }
  CellList(CellList&& o) noexcept { take(o); }
  CellList& operator=(const CellList& o) {
    if (this != &o) {
      size_ = 0;
      insert(end(), o.begin(), o.end());
    }
    return *this;
  }
  CellList& operator=(CellList&& o) noexcept {
    if (this != &o) {
      delete[] heap_;
      take(o);
    }
    return *this;
  }
  ~CellList() { delete[] heap_; }

  int* begin() { return data(); }
  int* end() { return data() + size_; }
  const int* begin() const { return data(); }
  const int* end() const { return data() + size_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  int operator[](std::size_t i) const { return data()[i]; }
  void reserve(std::size_t n) {
    if (n > cap_) grow(n);
  }
  void push_back(int c) {
    if (size_ == cap_) grow(2 * cap_);
    data()[size_++] = c;
  }
  /// \pre pos == end() (appends; [first, last) is not inside this list).
  void insert(const int* pos, const int* first, const int* last) {
    (void)pos;
    const std::size_t n = static_cast<std::size_t>(last - first);
    if (size_ + n > cap_) grow(std::max<std::size_t>(size_ + n, 2 * std::size_t{cap_}));
    std::copy(first, last, data() + size_);
    size_ += static_cast<std::uint32_t>(n);
  }
  /// \pre last == end() (drops the tail).
  void erase(int* first, int* last) {
    (void)last;
    size_ = static_cast<std::uint32_t>(first - data());
  }

 private:
  static constexpr std::uint32_t kInline = 4;
  int inline_[kInline] = {};
  int* heap_ = nullptr;
  std::uint32_t size_ = 0, cap_ = kInline;

  int* data() { return heap_ ? heap_ : inline_; }
  const int* data() const { return heap_ ? heap_ : inline_; }
  void grow(std::size_t n) {
    int* h = new int[n];
    std::copy(data(), data() + size_, h);
    delete[] heap_;
    heap_ = h;
    cap_ = static_cast<std::uint32_t>(n);
  }
  void take(CellList& o) {
    heap_ = o.heap_;
    size_ = o.size_;
    cap_ = o.cap_;
    std::copy(o.inline_, o.inline_ + kInline, inline_);
    o.heap_ = nullptr;
    o.size_ = 0;
    o.cap_ = kInline;
  }
};

struct Node {  // a vertex of the extracted graph
  Vec2 p;
  double r = 0;
  CellList cells;               // Voronoi cells around it
  bool arc_centre = false;      // snapped to the centre of an arc it touches along its length
  int merged = -1;              // representative after merging
};

struct Piece {  // an inner primary Voronoi edge
  int n0 = -1, n1 = -1;         // nodes
  int c0 = -1, c1 = -1;         // cells on its two sides
  ObjectRef e0, e1;             // their entities (e0 <= e1)
  bool alive = true;
};

// The alive pieces at each node, in compressed rows (one allocation rather than one per node),
// in piece order.
struct NodePieces {
  std::vector<int> offset, list;
  void build(std::size_t n_nodes, const std::vector<Piece>& pieces) {
    offset.assign(n_nodes + 1, 0);
    for (const Piece& pc : pieces)
      if (pc.alive) {
        ++offset[pc.n0 + 1];
        ++offset[pc.n1 + 1];
      }
    for (std::size_t i = 0; i < n_nodes; ++i) offset[i + 1] += offset[i];
    list.resize(offset[n_nodes]);
    std::vector<int> fill(offset.begin(), offset.end() - 1);
    for (std::size_t i = 0; i < pieces.size(); ++i)
      if (pieces[i].alive) {
        list[fill[pieces[i].n0]++] = static_cast<int>(i);
        list[fill[pieces[i].n1]++] = static_cast<int>(i);
      }
  }
  std::span<const int> operator[](std::size_t n) const {
    return {list.data() + offset[n], static_cast<std::size_t>(offset[n + 1] - offset[n])};
  }
};

struct Context {
  const Face& face;
  double diag;
  std::vector<Site> sites;
  std::vector<CellInfo> cells;
};

double signed_dist(const Residual& s, Vec2 p, const Face& face) {
  switch (s.kind) {
    case Residual::Line: return dot(p - s.a, s.n);
    case Residual::Circle: return s.sign * (s.R - dist(p, s.c));
    case Residual::Point: return dist(p, s.q);
    case Residual::Polyline: return face.edges[s.edge].closest(face, p).distance;
  }
  return 0;
}

Vec2 dist_gradient(const Residual& s, Vec2 p, const Face& face) {
  switch (s.kind) {
    case Residual::Line: return s.n;
    case Residual::Circle: {
      Vec2 d = p - s.c;
      double l = norm(d);
      return l > 0 ? d * (-s.sign / l) : Vec2{};
    }
    case Residual::Point: {
      Vec2 d = p - s.q;
      double l = norm(d);
      return l > 0 ? d / l : Vec2{};
    }
    case Residual::Polyline: {
      ClosestPoint c = face.edges[s.edge].closest(face, p);
      return c.distance > 0 ? (p - c.point) / c.distance : Vec2{};
    }
  }
  return {};
}

// The residual of an object entity itself (no cell): lines by their supporting line.
Residual residual_of_entity(const Face& face, ObjectRef ent) {
  Residual r;
  r.entity = ent;
  if (ent.kind == EntityKind::Vertex) {
    r.kind = Residual::Point;
    r.q = face.vertices[face.vertex_index(ent.id)].p;
    return r;
  }
  int ei = face.edge_index(ent.id);
  const ObjectEdge& e = face.edges[ei];
  if (e.kind == CurveKind::Arc) {
    r.kind = Residual::Circle;
    r.c = e.center;
    r.R = e.radius;
    r.sign = e.sweep > 0 ? 1.0 : -1.0;
  } else if (e.kind == CurveKind::Polyline) {
    r.kind = Residual::Polyline;
    r.edge = ei;
  } else {
    Vec2 a = face.vertices[e.v0].p, b = face.vertices[e.v1].p;
    r.kind = Residual::Line;
    r.a = a;
    r.n = perp(normalized(b - a));
  }
  return r;
}

Residual residual_of(const Context& ctx, const CellInfo& cell) {
  Residual r;
  r.entity = cell.entity;
  const ObjectEdge* e = cell.entity.kind == EntityKind::Edge ? &ctx.face.edges[cell.edge] : nullptr;
  if (!e) {
    r.kind = Residual::Point;
    r.q = cell.point;
    return r;
  }
  if (e->kind == CurveKind::Line && (cell.joint >= 0 || !cell.is_segment)) return residual_of_entity(ctx.face, cell.entity);
  if (e->kind == CurveKind::Arc) {
    r.kind = Residual::Circle;
    r.c = e->center;
    r.R = e->radius;
    r.sign = e->sweep > 0 ? 1.0 : -1.0;
    return r;
  }
  if (e->kind == CurveKind::Polyline) {
    r.kind = Residual::Polyline;
    r.edge = cell.edge;
    return r;
  }
  // A line edge: its segment cell (point cells of a line are object vertices, handled above).
  const Site& s = ctx.sites[cell.site];
  r.kind = Residual::Line;
  r.a = s.a;
  r.n = perp(normalized(s.b - s.a));  // interior on the left
  return r;
}

// Levenberg-Marquardt on (x, y, r): d_i(p) - r = 0 for every residual. Returns false if it did
// not converge to within `tol`.
bool solve_tangent_disc(const std::vector<Residual>& res, const Face& face, Vec2& p, double& r, double tol) {
  if (res.empty()) return false;
  double lambda = 1e-9;
  auto cost = [&](Vec2 q, double rr) {
    double c = 0;
    for (const auto& s : res) {
      double f = signed_dist(s, q, face) - rr;
      c += f * f;
    }
    return c;
  };
  double c = cost(p, r);
  for (int it = 0; it < 60 && c > tol * tol * 1e-4; ++it) {
    // Normal equations J^T J dx = -J^T f, J rows = (grad_x, grad_y, -1).
    double A[3][3] = {{0}}, g[3] = {0};
    for (const auto& s : res) {
      double f = signed_dist(s, p, face) - r;
      Vec2 gr = dist_gradient(s, p, face);
      double j[3] = {gr.x, gr.y, -1.0};
      for (int a = 0; a < 3; ++a) {
        g[a] += j[a] * f;
        for (int b = 0; b < 3; ++b) A[a][b] += j[a] * j[b];
      }
    }
    bool improved = false;
    for (int tries = 0; tries < 12; ++tries) {
      double M[3][4];
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) M[a][b] = A[a][b] + (a == b ? lambda * (1.0 + A[a][a]) : 0.0);
        M[a][3] = -g[a];
      }
      // Gaussian elimination with partial pivoting.
      bool ok = true;
      for (int col = 0; col < 3 && ok; ++col) {
        int piv = col;
        for (int row = col + 1; row < 3; ++row)
          if (std::fabs(M[row][col]) > std::fabs(M[piv][col])) piv = row;
        if (std::fabs(M[piv][col]) < 1e-300) { ok = false; break; }
        if (piv != col) for (int k = 0; k < 4; ++k) std::swap(M[col][k], M[piv][k]);
        for (int row = 0; row < 3; ++row) {
          if (row == col) continue;
          double f = M[row][col] / M[col][col];
          for (int k = col; k < 4; ++k) M[row][k] -= f * M[col][k];
        }
      }
      if (!ok) { lambda *= 10; continue; }
      Vec2 np{p.x + M[0][3] / M[0][0], p.y + M[1][3] / M[1][1]};
      double nr = r + M[2][3] / M[2][2];
      double nc = cost(np, nr);
      if (nc <= c) {
        p = np;
        r = nr;
        improved = nc < c;
        c = nc;
        lambda = std::max(lambda * 0.1, 1e-15);
        break;
      }
      lambda *= 10;
    }
    if (!improved) break;
  }
  return std::sqrt(c / res.size()) <= tol;
}

// Bisection along the segment p0 + s * dir, s in [-w, w], for f = dA - dB = 0.
bool project_on_bisector(const Face& face, ObjectRef A, ObjectRef B, Vec2& p, Vec2 dir, double w) {
  auto f = [&](double s) {
    Vec2 q = p + dir * s;
    return face.closest(A, q).distance - face.closest(B, q).distance;
  };
  double f0 = f(0);
  if (f0 == 0) return true;
  double lo = 0, hi = 0, flo = f0, fhi = f0;
  bool found = false;
  // Nearest root first: the bisector may have other branches farther away.
  for (double scale = w / 256; scale <= w * 1.0001 && !found; scale *= 4) {
    for (double s : {scale, -scale}) {
      double fs = f(s);
      if ((fs > 0) != (f0 > 0)) {
        lo = 0; flo = f0; hi = s; fhi = fs;
        found = true;
        break;
      }
    }
  }
  if (!found) return false;
  for (int it = 0; it < 100; ++it) {
    double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    double fm = f(mid);
    if (fm == 0) { lo = hi = mid; break; }
    if ((fm > 0) == (flo > 0)) { lo = mid; flo = fm; } else { hi = mid; fhi = fm; }
  }
  (void)fhi;
  p = p + dir * (0.5 * (lo + hi));
  return true;
}

// The centre of a disc touching the smooth object vertex J (index vi) and entity X lies on J's
// normal, p = J + nJ r: solves dist_X(J + nJ r) = r for r by Newton's method, starting from the
// estimate `n`. This 1D problem is well conditioned where the 2D one is not (the disc at J is
// tangent to both curves meeting there).
bool solve_on_joint_normal(const Face& face, double diag, int vi, const Residual& X, Node& n) {
  int out = -1;
  for (int id : face.edges_at_vertex(face.vertices[vi].id))
    if (face.edges[face.edge_index(id)].v0 == vi) out = face.edge_index(id);
  if (out < 0) return false;
  Vec2 J = face.vertices[vi].p, nJ = perp(face.edges[out].tangent_at(face, 0.0));
  double r = std::max(dist(n.p, J), 1e-12 * diag);
  for (int it = 0; it < 50; ++it) {
    double eps = 1e-7 * std::max(r, 1e-9 * diag);
    double g = signed_dist(X, J + nJ * r, face) - r;
    double g2 = signed_dist(X, J + nJ * (r + eps), face) - (r + eps);
    double dg = (g2 - g) / eps;
    if (dg == 0 || !std::isfinite(dg)) return false;
    double step = g / dg;
    r -= step;
    if (std::fabs(step) <= 1e-15 * diag) break;
  }
  if (!(r > 0) || dist(J + nJ * r, n.p) > 0.2 * r + 1e-6 * diag) return false;
  n.p = J + nJ * r;
  n.r = r;
  return true;
}

// Whether an object edge is an arc of the circle (c, R), to within tol: several arcs of one
// circle are one curve for the disc tests below.
bool arc_on_circle(const ObjectEdge& e, Vec2 c, double R, double tol) {
  return e.kind == CurveKind::Arc && dist(e.center, c) <= tol && std::fabs(e.radius - R) <= tol;
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

BisectorKind kind_of(const Face& face, ObjectRef a, ObjectRef b) {
  auto curve = [&](ObjectRef r) -> int {  // 0 point, 1 line, 2 arc, 3 other
    if (r.kind == EntityKind::Vertex) return 0;
    const ObjectEdge& e = face.edges[face.edge_index(r.id)];
    return e.kind == CurveKind::Line ? 1 : e.kind == CurveKind::Arc ? 2 : 3;
  };
  int ca = curve(a), cb = curve(b);
  if (ca == 3 || cb == 3) return BisectorKind::Sampled;
  if (ca == 2 || cb == 2) return BisectorKind::Conic;
  if (ca == cb) return BisectorKind::Line;
  return BisectorKind::Parabola;
}

}  // namespace

// ====================================================================== the algorithm

namespace {

// One pass of the algorithm. `edge_sag[i]` bounds the distance of edge i's circumscribed pieces
// from the arc, relative to the diagonal (kMaxSag unless a retry refined it).
MedialObject compute_once(const FacePtr& face_ptr, const MedialAxis2DOptions& options, MedialAxis2DStats* stats,
                          const std::vector<double>& edge_sag) {
  const Face& face = *face_ptr;
  MedialAxis2DStats st;
  auto progress = [&](const char* stage, double f) {
    if (options.progress) options.progress(stage, f);
  };
  Context ctx{face, std::max(face.diagonal(), 1e-300), {}, {}};
  const double diag = ctx.diag;

  // ---------------------------------------------------------------- 1. sites
  auto t0 = Clock::now();
  progress("sites", 0);
  const double chord_angle = options.arc_chord_angle > 0 ? options.arc_chord_angle : 5.0 * M_PI / 180.0;
  ctx.sites.reserve(face.edges.size());  // exact for polygons; arcs and polylines add more
  std::vector<Vec2> ends;  // the piece ends of one edge (reused: no allocation per edge)
  for (const Loop& loop : face.loops) {
    std::size_t first = ctx.sites.size();
    for (const int& ei : loop.edges) {
      const ObjectEdge& e = face.edges[ei];
      ends.clear();
      if (e.kind == CurveKind::Line) {
        ends.push_back(face.vertices[e.v0].p);
        ends.push_back(face.vertices[e.v1].p);
      } else if (e.kind == CurveKind::Arc) {
        // Circumscribed polygon: tangent to the arc at both ends and at n - 1 points between, so
        // that (a) the Voronoi boundary between the end piece and the end vertex is the exact
        // normal of the arc there (where the medial edges change from the arc to the vertex), and
        // (b) the centre of a convex arc is at distance exactly R from every piece (one Voronoi
        // vertex there, not a cluster of chord branches reaching past it). Inscribed chords get
        // both wrong by about r * chord angle / 2.
        // Pieces also stay within kMaxSag * diag of the arc (sagitta R (1 / cos(d / 2) - 1) ~ R d^2 / 8):
        // the topology of the diagram is wrong where the exact medial axis has features closer
        // together than that, which on large radii the angle alone does not bound.
        double max_d = std::min({chord_angle, M_PI / 3, std::sqrt(8 * edge_sag[ei] * diag / e.radius)});
        int n = std::max(1, static_cast<int>(std::ceil(std::fabs(e.sweep) / max_d)));
        double d = e.sweep / n;
        // Tangent points (angles from angle0): uniform, graded geometrically toward ends at sharp
        // corners (interior angle far from 180 degrees: near-cusps, where the region next to the
        // end is a sliver thinner than the pieces' sagitta). At such an end the first piece is a
        // chord to the first tangent point instead of the end's tangent when the neighbouring
        // edge leaves on the outer side of the circle (at an exact cusp it runs along that
        // tangent: the sites would overlap); chords stay inside the circle, tangents outside.
        std::vector<double> T;
        for (int k = 0; k <= n; ++k) T.push_back(k == n ? e.sweep : d * k);
        bool chord_end[2] = {false, false};
        const std::size_t li = static_cast<std::size_t>(&ei - loop.edges.data());
        for (int end = 0; end < 2; ++end) {
          int vi = end == 0 ? e.v0 : e.v1;
          if (e.v0 == e.v1) break;
          double ang = face.interior_angle(face.vertices[vi].id);
          if (ang > M_PI / 4 && ang < 2 * M_PI - M_PI / 4) continue;
          const std::size_t m = loop.edges.size();
          const ObjectEdge& nb = face.edges[loop.edges[end == 0 ? (li + m - 1) % m : (li + 1) % m]];
          double len = nb.length(face);
          double delta = 0.25 * std::min(len, e.radius * std::fabs(d));
          double tn = len > 0 ? std::min(1.0, delta / len) : 0.5;
          Vec2 qn = nb.point_at(face, end == 0 ? 1.0 - tn : tn);
          chord_end[end] = dist(qn, e.center) > e.radius;
          // Grade until the sliver left next to the end is far below the tolerance of the result.
          double s_min = std::sqrt(1e-8 * diag / e.radius);
          for (double s = 0.5 * std::fabs(d); s > s_min && T.size() < 200; s *= 0.5)
            T.push_back(end == 0 ? std::copysign(s, e.sweep) : e.sweep - std::copysign(s, e.sweep));
        }
        std::sort(T.begin(), T.end(), [&](double x, double y) { return e.sweep > 0 ? x < y : x > y; });
        auto on_arc = [&](double t, double rad) {
          double a = e.angle0 + t;
          return Vec2{e.center.x + rad * std::cos(a), e.center.y + rad * std::sin(a)};
        };
        const std::size_t nt = T.size() - 1;  // pieces between tangent points
        ends.push_back(face.vertices[e.v0].p);
        if (chord_end[0] && nt > 1) ends.push_back(on_arc(T[1], e.radius));
        for (std::size_t k = chord_end[0] && nt > 1 ? 1 : 0; k < (chord_end[1] && nt > 1 ? nt - 1 : nt); ++k) {
          // corner between the tangents at T[k] and T[k + 1]
          double h = 0.5 * (T[k + 1] - T[k]);
          ends.push_back(on_arc(T[k] + h, e.radius / std::cos(h)));
        }
        if (chord_end[1] && nt > 1 && !(chord_end[0] && nt == 2)) ends.push_back(on_arc(T[nt - 1], e.radius));
        ends.push_back(face.vertices[e.v1].p);
      } else {
        ends = e.discretise(face, 0, chord_angle);
      }
      if (e.kind == CurveKind::Polyline) {
        ends.front() = face.vertices[e.v0].p;
        ends.back() = face.vertices[e.v1].p;
      }
      for (std::size_t i = 0; i + 1 < ends.size(); ++i) {
        Site s;
        s.a = ends[i];
        s.b = ends[i + 1];
        s.edge = ei;
        s.chord = static_cast<int>(i);
        s.vertex_a = i == 0 ? e.v0 : -1;
        s.vertex_b = i + 2 == ends.size() ? e.v1 : -1;
        ctx.sites.push_back(s);
      }
    }
    std::size_t n = ctx.sites.size() - first;
    for (std::size_t i = 0; i < n; ++i) {
      ctx.sites[first + i].prev = static_cast<int>(first + (i + n - 1) % n);
      ctx.sites[first + i].next = static_cast<int>(first + (i + 1) % n);
    }
  }
  // Snap to the integer grid: centre of the box at 0, half the larger extent at 2^30.
  Box2 box = face.bbox();
  Vec2 centre = (box.lo + box.hi) * 0.5;
  double half = 0.5 * std::max(box.hi.x - box.lo.x, box.hi.y - box.lo.y);
  if (!(half > 0)) throw InputError(face.source + ": the face has no extent");
  const double scale = double(1 << 30) / half;
  auto snap = [&](Vec2 p) {
    return IPoint{static_cast<int>(std::llround((p.x - centre.x) * scale)),
                  static_cast<int>(std::llround((p.y - centre.y) * scale))};
  };
  auto unsnap = [&](double x, double y) { return Vec2{x / scale + centre.x, y / scale + centre.y}; };
  std::vector<ISegment> isegs;
  std::vector<int> iseg_site;
  isegs.reserve(ctx.sites.size());
  for (std::size_t i = 0; i < ctx.sites.size(); ++i) {
    ISegment s{snap(ctx.sites[i].a), snap(ctx.sites[i].b)};
    if (s.p0.x == s.p1.x && s.p0.y == s.p1.y) continue;  // shorter than the grid: its neighbours join
    isegs.push_back(s);
    iseg_site.push_back(static_cast<int>(i));
  }
  st.sites = isegs.size();
  st.seconds_sites = seconds_since(t0);

  // ---------------------------------------------------------------- 2. Voronoi diagram
  t0 = Clock::now();
  progress("voronoi", 0);
  // Freed as soon as the pieces are extracted (below): the medial object built afterwards then
  // reuses its memory instead of touching new pages.
  std::optional<VD> vd_storage(std::in_place);
  VD& vd = *vd_storage;
  try {
    boost::polygon::construct_voronoi(isegs.begin(), isegs.end(), &vd);
  } catch (const std::exception& ex) {
    throw InternalError(std::string("segment Voronoi construction failed: ") + ex.what());
  }
  st.voronoi_edges = vd.num_edges() / 2;
  st.seconds_voronoi = seconds_since(t0);

  // ---------------------------------------------------------------- 3. inner primary pieces
  t0 = Clock::now();
  progress("extract", 0);
  ctx.cells.resize(vd.num_cells());
  std::vector<signed char> smooth(face.vertices.size(), -1);
  auto is_smooth_vertex = [&](int vi) {
    if (smooth[vi] < 0) smooth[vi] = std::fabs(face.interior_angle(face.vertices[vi].id) - M_PI) < 1e-6 ? 1 : 0;
    return smooth[vi] == 1;
  };
  {
    std::size_t ci = 0;
    for (auto it = vd.cells().begin(); it != vd.cells().end(); ++it, ++ci) {
      CellInfo& c = ctx.cells[ci];
      int site = iseg_site[it->source_index()];
      const Site& s = ctx.sites[site];
      c.site = site;
      if (it->contains_segment()) {
        c.is_segment = true;
        c.edge = s.edge;
        c.entity = {EntityKind::Edge, face.edges[s.edge].id};
      } else {
        c.at_start = it->source_category() == boost::polygon::SOURCE_CATEGORY_SEGMENT_START_POINT;
        c.point = c.at_start ? s.a : s.b;
        int v = c.at_start ? s.vertex_a : s.vertex_b;
        if (v >= 0 && is_smooth_vertex(v)) {
          // A smooth joint (tangent or collinear): the points closest to it are on its normal,
          // where they are also closest to the edge arriving there. Mapping it to that edge keeps
          // the medial edges whole; the vertex where the label changes is fixed afterwards.
          c.joint = v;
          c.edge = c.at_start ? ctx.sites[s.prev].edge : s.edge;
          c.entity = {EntityKind::Edge, face.edges[c.edge].id};
        } else if (v >= 0) {
          c.entity = {EntityKind::Vertex, face.vertices[v].id};
        } else {
          c.edge = s.edge;
          c.entity = {EntityKind::Edge, face.edges[s.edge].id};
        }
      }
    }
  }
  auto cell_index = [&](const VD::cell_type* c) { return static_cast<int>(c - &vd.cells()[0]); };
  auto vertex_index = [&](const VD::vertex_type* v) { return static_cast<int>(v - &vd.vertices()[0]); };

  // Interior test of a point near a cell's site.
  auto inside_of_cell = [&](const CellInfo& c, Vec2 q) {
    const Site& s = ctx.sites[c.site];
    if (c.is_segment) return cross(s.b - s.a, q - s.a) > 0;
    // Point cell: inside the interior wedge at the point.
    const Site& in = c.at_start ? ctx.sites[s.prev] : s;
    const Site& out = c.at_start ? s : ctx.sites[s.next];
    Vec2 din = in.b - in.a, dout = out.b - out.a, d = q - c.point;
    bool left_in = cross(din, d) > 0, left_out = cross(dout, d) > 0;
    return cross(din, dout) > 0 ? (left_in && left_out) : (left_in || left_out);
  };

  std::vector<int> node_of_vertex(vd.num_vertices(), -1);
  std::vector<std::pair<int, int>> degenerate;  // node pairs to merge
  std::vector<Node> nodes;
  std::vector<Piece> pieces;
  nodes.reserve(vd.num_vertices());  // bounds: growing copies (and touches) twice the memory
  pieces.reserve(vd.num_edges() / 2);
  auto node_for = [&](const VD::vertex_type* v) {
    int vi = vertex_index(v);
    if (node_of_vertex[vi] < 0) {
      node_of_vertex[vi] = static_cast<int>(nodes.size());
      Node n;
      n.cells.reserve(4);
      n.p = unsnap(v->x(), v->y());
      const VD::edge_type* e = v->incident_edge();
      do {
        n.cells.push_back(cell_index(e->cell()));
        e = e->rot_next();
      } while (e != v->incident_edge());
      nodes.push_back(std::move(n));
    }
    return node_of_vertex[vi];
  };
  for (auto it = vd.edges().begin(); it != vd.edges().end(); ++it) {
    const VD::edge_type& e = *it;
    if (&e > e.twin()) continue;  // each pair once
    if (!e.is_primary() || !e.is_finite()) continue;
    int c0 = cell_index(e.cell()), c1 = cell_index(e.twin()->cell());
    const CellInfo &a = ctx.cells[c0], &b = ctx.cells[c1];
    Vec2 p0 = unsnap(e.vertex0()->x(), e.vertex0()->y()), p1 = unsnap(e.vertex1()->x(), e.vertex1()->y());
    Vec2 mid = (p0 + p1) * 0.5;
    // For a curved (parabolic) edge the chord midpoint is off the curve, but both ends lie on
    // the same side of the segment site, so the chord midpoint does too.
    const CellInfo& judge = a.is_segment ? a : b.is_segment ? b : a;
    if (!inside_of_cell(judge, mid)) continue;
    int n0 = node_for(e.vertex0()), n1 = node_for(e.vertex1());  // kept even if the piece is not
    // A vertex and an edge ending at it: the edge's closest point is the vertex itself, so the
    // disc touches once (Boost flags this as secondary only when the edge is one segment).
    if (a.entity.kind != b.entity.kind) {
      const CellInfo& pv = a.entity.kind == EntityKind::Vertex ? a : b;
      const CellInfo& pe = a.entity.kind == EntityKind::Vertex ? b : a;
      const ObjectEdge& oe = face.edges[pe.edge];
      int vi = face.vertex_index(pv.entity.id);
      if (oe.v0 == vi || oe.v1 == vi) {
        degenerate.push_back({n0, n1});  // collapses: its ends are one point of the exact axis
        continue;
      }
    }
    if (a.entity == b.entity) {
      // Two pieces of the same object edge: a line never bisects itself; an arc only at its
      // centre (handled as a vertex); a polyline may fold back on itself far along the curve.
      const ObjectEdge& oe = face.edges[a.edge];
      if (oe.kind != CurveKind::Polyline) continue;
      if (std::abs(ctx.sites[a.site].chord - ctx.sites[b.site].chord) <= 2) continue;
    }
    Piece pc;
    pc.n0 = n0;
    pc.n1 = n1;
    pc.c0 = c0;
    pc.c1 = c1;
    pc.e0 = std::min(a.entity, b.entity);
    pc.e1 = std::max(a.entity, b.entity);
    pieces.push_back(pc);
  }
  vd_storage.reset();  // nothing below reads the diagram
  node_of_vertex = std::vector<int>();
  st.seconds_extract = seconds_since(t0);

  // ---------------------------------------------------------------- 4. node groups
  std::vector<int> parent(nodes.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto unite = [&](int a, int b) {
    a = find_root(parent, a);
    b = find_root(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  for (auto [a, b] : degenerate) unite(a, b);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    int root = find_root(parent, static_cast<int>(i));
    if (root != static_cast<int>(i))
      nodes[root].cells.insert(nodes[root].cells.end(), nodes[i].cells.begin(), nodes[i].cells.end());
  }
#pragma omp parallel for schedule(dynamic, 4096)
  for (long long nl = 0; nl < static_cast<long long>(nodes.size()); ++nl) {
    CellList& cells = nodes[static_cast<std::size_t>(nl)].cells;  // (no exception here)
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  }

  // ---------------------------------------------------------------- 5. refine nodes
  t0 = Clock::now();
  progress("refine", 0);
  const double tol = 1e-13 * diag;
  const double chord_sag = 1.0 - std::cos(0.5 * chord_angle);  // relative to an arc's radius
  // How exact a node's position is, to choose the survivor when nodes merge.
  std::vector<int> priority(nodes.size(), 0);  // 3 object vertex, 2 arc centre, 1 refined, 0 estimate
  // The group representatives, found before the parallel loop (find_root compresses paths: it writes).
  std::vector<char> is_root(nodes.size());
  for (std::size_t ni = 0; ni < nodes.size(); ++ni) is_root[ni] = find_root(parent, static_cast<int>(ni)) == static_cast<int>(ni);
  // Each node independently (in parallel): it reads the face, the cells and its own cell list, and
  // writes only its own position, radius, flag and priority.
  std::exception_ptr refine_failure;
#pragma omp parallel
  {
    std::vector<Residual> res;  // reused: one per thread, not one allocation per node
#pragma omp for schedule(dynamic, 1024)
  for (long long nl = 0; nl < static_cast<long long>(nodes.size()); ++nl) {
    const std::size_t ni = static_cast<std::size_t>(nl);
    if (!is_root[ni]) continue;
    try {
      Node& n = nodes[ni];
      // A node on an object vertex (a convex corner, r = 0): exactly there.
      bool on_vertex = false;
      for (int ci : n.cells) {
        const CellInfo& c = ctx.cells[ci];
        if (!c.is_segment && c.entity.kind == EntityKind::Vertex && dist(c.point, n.p) <= 1e-8 * diag) {
          n.p = c.point;
          n.r = 0;
          on_vertex = true;
          break;
        }
      }
      if (on_vertex) {
        priority[ni] = 3;
        continue;
      }
      // A disc touching one circle (one or several arcs of it) at two far apart places touches
      // the whole circle: its centre.
      bool snapped = false;
      for (std::size_t i = 0; i < n.cells.size() && !snapped; ++i) {
        const CellInfo& a = ctx.cells[n.cells[i]];
        if (a.entity.kind != EntityKind::Edge || face.edges[a.edge].kind != CurveKind::Arc) continue;
        const ObjectEdge& ea = face.edges[a.edge];
        if (ea.sweep <= 0) continue;
        for (std::size_t j = i + 1; j < n.cells.size() && !snapped; ++j) {
          const CellInfo& b = ctx.cells[n.cells[j]];
          if (b.entity.kind != EntityKind::Edge) continue;
          const ObjectEdge& eb = face.edges[b.edge];
          if (eb.sweep <= 0 || !arc_on_circle(eb, ea.center, ea.radius, 1e-12 * diag)) continue;
          auto where = [&](const CellInfo& c) {
            const Site& st = ctx.sites[c.site];
            Vec2 q = c.is_segment ? (st.a + st.b) * 0.5 : c.point;
            return std::atan2(q.y - ea.center.y, q.x - ea.center.x);
          };
          double d = std::fabs(std::remainder(where(a) - where(b), 2 * M_PI));
          // The centre is the node only if every other entity it touches is at distance R there.
          bool others_agree = d > 2.5 * chord_angle;
          for (std::size_t k = 0; k < n.cells.size() && others_agree; ++k) {
            const CellInfo& c = ctx.cells[n.cells[k]];
            bool on_circle = c.entity.kind == EntityKind::Edge && arc_on_circle(face.edges[c.edge], ea.center, ea.radius, 1e-12 * diag);
            if (!on_circle && std::fabs(face.closest(c.entity, ea.center).distance - ea.radius) > 1e-9 * diag)
              others_agree = false;
          }
          if (others_agree) {
            n.p = ea.center;
            n.r = ea.radius;
            n.arc_centre = true;
            snapped = true;
          }
        }
      }
      if (snapped) {
        priority[ni] = 2;
        continue;
      }
      res.clear();
      for (int ci : n.cells) {
        Residual r = residual_of(ctx, ctx.cells[ci]);
        bool dup = false;
        for (const auto& o : res) dup = dup || o.entity == r.entity;
        if (!dup) res.push_back(r);
      }
      Vec2 p = n.p;
      double r = 0;
      if (!res.empty()) {
        // Start from the Boost estimate; accept the refined disc if it stays close.
        double r_sum = 0;
        for (const auto& s : res) r_sum += signed_dist(s, p, face);
        Vec2 q = p;
        double rq = r_sum / res.size();
        bool ok = solve_tangent_disc(res, face, q, rq, 1e-12 * diag);
        double moved = dist(q, p);
        // Chords move the Voronoi estimate by up to about r * chord angle near smooth joints.
        double allowed = 1e-6 * diag + (4 * chord_sag + 2 * chord_angle) * std::fabs(rq);
        if ((ok || moved < allowed) && moved <= allowed && rq >= -tol) {
          p = q;
          r = std::max(rq, 0.0);
          priority[ni] = 1;
        } else {  // keep the Voronoi estimate; radius = distance to the nearest of its entities
          r = INFINITY;
          for (const auto& s : res) r = std::min(r, face.closest(s.entity, p).distance);
        }
      }
      n.p = p;
      n.r = r;
      if (options.progress && (ni & 0xFFFF) == 0) {
  #pragma omp critical(medial_progress)
        progress("refine", 0.5 * double(ni) / double(nodes.size()));
      }
    } catch (...) {
#pragma omp critical(medial_failure)
      if (!refine_failure) refine_failure = std::current_exception();
    }
  }
  }
  if (refine_failure) std::rethrow_exception(refine_failure);

  // ---------------------------------------------------------------- 6. merge coincident nodes
  const double merge_tol = 1e-9 * diag;
  {
    // Sort the group representatives by x and compare each with the following ones within
    // merge_tol in x: merges are rare and the window tiny, so this is O(n log n).
    std::vector<int> order;
    order.reserve(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (find_root(parent, static_cast<int>(i)) == static_cast<int>(i)) order.push_back(static_cast<int>(i));
    std::sort(order.begin(), order.end(), [&](int a, int b) { return nodes[a].p.x < nodes[b].p.x; });
    for (std::size_t i = 0; i < order.size(); ++i)
      for (std::size_t j = i + 1; j < order.size() && nodes[order[j]].p.x - nodes[order[i]].p.x <= merge_tol; ++j)
        if (dist(nodes[order[i]].p, nodes[order[j]].p) <= merge_tol) unite(order[i], order[j]);
  }
  // Near the centre of a circle touched all round, the pieces leave a cluster of nodes (chords:
  // of size about R * chord sagitta; tangent pieces: all at distance R from the centre, so the
  // snapping spreads the degenerate Voronoi vertex): every node there whose cells all belong to
  // entities touching the centre's disc (arcs of that circle, points on it, or any entity at
  // distance R, such as a line tangent to the arc at a smooth joint) joins the centre.
  {
    struct Centre { Vec2 c; double R; int node; };
    std::vector<Centre> centres;
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (nodes[i].arc_centre && find_root(parent, static_cast<int>(i)) == static_cast<int>(i))
        centres.push_back({nodes[i].p, nodes[i].r, static_cast<int>(i)});
    if (!centres.empty()) {
      std::vector<int> order;
      for (std::size_t i = 0; i < nodes.size(); ++i)
        if (find_root(parent, static_cast<int>(i)) == static_cast<int>(i) && !nodes[i].cells.empty())
          order.push_back(static_cast<int>(i));
      std::sort(order.begin(), order.end(), [&](int a, int b) { return nodes[a].p.x < nodes[b].p.x; });
      for (const Centre& ce : centres) {
        const double w = 4 * ce.R * chord_sag + merge_tol;
        auto it = std::lower_bound(order.begin(), order.end(), ce.c.x - w,
                                   [&](int a, double x) { return nodes[a].p.x < x; });
        for (; it != order.end() && nodes[*it].p.x <= ce.c.x + w; ++it) {
          int i = *it;
          if (i == ce.node || dist(nodes[i].p, ce.c) > w) continue;
          bool touches = true;
          for (std::size_t k = 0; k < nodes[i].cells.size() && touches; ++k) {
            const CellInfo& c = ctx.cells[nodes[i].cells[k]];
            bool on_circle = c.entity.kind == EntityKind::Vertex
                                 ? std::fabs(dist(c.point, ce.c) - ce.R) <= 1e-12 * diag
                                 : arc_on_circle(face.edges[c.edge], ce.c, ce.R, 1e-12 * diag);
            touches = on_circle || std::fabs(face.closest(c.entity, ce.c).distance - ce.R) <= 1e-9 * diag;
          }
          if (touches) unite(i, ce.node);
        }
      }
    }
  }
  // The survivor takes the most exact position of its group.
  std::vector<int> best(nodes.size(), -1);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    int root = find_root(parent, static_cast<int>(i));
    nodes[i].merged = root;
    // The root (smallest index) was refined itself; a member replaces it only if more exact.
    if (best[root] < 0 || priority[i] > priority[best[root]]) best[root] = static_cast<int>(i);
  }
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    int root = nodes[i].merged;
    if (nodes[i].arc_centre) nodes[root].arc_centre = true;
    if (root != static_cast<int>(i))
      nodes[root].cells.insert(nodes[root].cells.end(), nodes[i].cells.begin(), nodes[i].cells.end());
  }
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].merged != static_cast<int>(i)) continue;
    int b = best[i];
    if (b >= 0 && b != static_cast<int>(i)) {
      nodes[i].p = nodes[b].p;
      nodes[i].r = nodes[b].r;
    }
  }
  for (Piece& pc : pieces) {
    pc.n0 = nodes[pc.n0].merged;
    pc.n1 = nodes[pc.n1].merged;
    if (pc.n0 == pc.n1) pc.alive = false;  // collapsed to a point
  }

  // ---------------------------------------------------------------- 7. drop spurious pieces
  // A piece is a medial edge only if its disc touches the boundary at two distinct points. At
  // collinear points, tangent joints and the joints of a discretised curve the exact touching
  // points coincide: such pieces are not part of the medial axis.
  auto touch_separation = [&](const Piece& pc, Vec2 q, double* r_out) {
    ClosestPoint ta = face.closest(pc.e0, q), tb = face.closest(pc.e1, q);
    if (r_out) *r_out = 0.5 * (ta.distance + tb.distance);
    return dist(ta.point, tb.point);
  };
  // Two entities of a valid face meet only at shared vertices, so only pieces between entities
  // sharing a vertex can have coincident touching points: test just those.
  auto share_vertex = [&](ObjectRef x, ObjectRef y) {
    auto ends = [&](ObjectRef r, int out[2]) {
      if (r.kind == EntityKind::Vertex) {
        out[0] = out[1] = face.vertex_index(r.id);
      } else {
        const ObjectEdge& e = face.edges[face.edge_index(r.id)];
        out[0] = e.v0;
        out[1] = e.v1;
      }
    };
    int ex[2], ey[2];
    ends(x, ex);
    ends(y, ey);
    return ex[0] == ey[0] || ex[0] == ey[1] || ex[1] == ey[0] || ex[1] == ey[1];
  };
  for (Piece& pc : pieces) {
    if (!pc.alive || !share_vertex(pc.e0, pc.e1)) continue;
    Vec2 a = nodes[pc.n0].p, b = nodes[pc.n1].p;
    Vec2 q = (a + b) * 0.5;
    BisectorKind k = kind_of(face, pc.e0, pc.e1);
    Vec2 dir = perp(normalized(b - a));
    double w = std::max(dist(a, b), 1e-9 * diag);
    if (k != BisectorKind::Line) project_on_bisector(face, pc.e0, pc.e1, q, dir, w);
    double r = 0;
    double sep = touch_separation(pc, q, &r);
    if (sep <= 1e-6 * r + 1e-12 * diag) {
      pc.alive = false;
      continue;
    }
    // Two curves tangent at a shared smooth joint J with the interior on opposite sides of their
    // circles (an S-joint) have the normal of J as a degenerate bisector: the distance difference
    // does not change sign across it, so the projection above cannot find it, and the estimate's
    // offset shows up as a separation of the touching points. Test the point on J's normal.
    if (pc.e0.kind != EntityKind::Edge || pc.e1.kind != EntityKind::Edge) continue;
    const ObjectEdge &x0 = face.edges[face.edge_index(pc.e0.id)], &x1 = face.edges[face.edge_index(pc.e1.id)];
    for (int J : {x0.v0, x0.v1}) {
      if (!(J == x1.v0 || J == x1.v1) || !is_smooth_vertex(J)) continue;
      const ObjectEdge& out = x0.v0 == J ? x0 : x1;
      if (out.v0 != J) continue;
      Vec2 PJ = face.vertices[J].p, nJ = perp(out.tangent_at(face, 0.0));
      double sq = dot(q - PJ, nJ);
      Vec2 on = PJ + nJ * sq;
      if (!(sq > 0) || dist(on, q) > 1e-3 * sq + 1e-9 * diag) continue;
      double r2 = 0;
      if (touch_separation(pc, on, &r2) <= 1e-6 * r2 + 1e-12 * diag) {
        pc.alive = false;
        break;
      }
    }
  }

  // ---------------------------------------------------------------- 8. chains -> medial edges
  NodePieces node_pieces;
  node_pieces.build(nodes.size(), pieces);
  auto is_through = [&](int n) {  // a degree-2 node inside one bisector: merged away
    const auto& np = node_pieces[n];
    if (np.size() != 2 || nodes[n].arc_centre) return false;
    const Piece &a = pieces[np[0]], &b = pieces[np[1]];
    return np[0] != np[1] && a.e0 == b.e0 && a.e1 == b.e1;
  };
  // Where a medial edge passes a smooth joint J of its other side, its label changes from
  // (A, X) to (B, X) at a vertex on J's normal: place it exactly there.
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const auto& np = node_pieces[n];
    if (np.size() != 2 || is_through(static_cast<int>(n)) || nodes[n].arc_centre) continue;
    const Piece &p = pieces[np[0]], &q = pieces[np[1]];
    ObjectRef X, A, B;
    if (p.e0 == q.e0) { X = p.e0; A = p.e1; B = q.e1; }
    else if (p.e0 == q.e1) { X = p.e0; A = p.e1; B = q.e0; }
    else if (p.e1 == q.e0) { X = p.e1; A = p.e0; B = q.e1; }
    else if (p.e1 == q.e1) { X = p.e1; A = p.e0; B = q.e0; }
    else continue;
    if (A.kind != EntityKind::Edge || B.kind != EntityKind::Edge) continue;
    const ObjectEdge &ea = face.edges[face.edge_index(A.id)], &eb = face.edges[face.edge_index(B.id)];
    // The shared smooth vertex nearest to the node (two arcs of a circle share both ends).
    int J = -1;
    for (int cand : {ea.v1 == eb.v0 ? ea.v1 : -1, ea.v0 == eb.v1 ? ea.v0 : -1})
      if (cand >= 0 && is_smooth_vertex(cand) &&
          (J < 0 || dist(face.vertices[cand].p, nodes[n].p) < dist(face.vertices[J].p, nodes[n].p)))
        J = cand;
    if (J < 0) continue;
    // Accept the exact position only if its disc is empty: near a third entity the chords can
    // order the vertices differently from the exact axis, and then the estimate is better.
    // The entities that can enter the disc are those of the Voronoi cells around this node and
    // its neighbours (checking them is O(1), the whole boundary would be O(n) per node).
    Node moved = nodes[n];
    if (!solve_on_joint_normal(face, diag, J, residual_of_entity(face, X), moved)) continue;
    bool empty = true;
    auto check_cells = [&](int node) {
      for (int ci : nodes[node].cells)
        if (face.closest(ctx.cells[ci].entity, moved.p).distance < moved.r - 1e-9 * diag) empty = false;
    };
    check_cells(static_cast<int>(n));
    for (int pi : np) check_cells(pieces[pi].n0 == static_cast<int>(n) ? pieces[pi].n1 : pieces[pi].n0);
    if (empty) nodes[n] = moved;
  }

  // Pieces whose ends now coincide (two joints on one normal) collapse.
  {
    bool any = false;
    for (Piece& pc : pieces)
      if (pc.alive && dist(nodes[pc.n0].p, nodes[pc.n1].p) <= merge_tol) {
        unite(pc.n0, pc.n1);
        pc.alive = false;
        any = true;
      }
    if (any) {
      for (std::size_t i = 0; i < nodes.size(); ++i) {
        int root = find_root(parent, static_cast<int>(i));
        if (root == static_cast<int>(i) || nodes[i].merged != static_cast<int>(i)) continue;
        nodes[i].merged = root;
        nodes[root].cells.insert(nodes[root].cells.end(), nodes[i].cells.begin(), nodes[i].cells.end());
        if (nodes[i].arc_centre) nodes[root].arc_centre = true;
      }
      for (Node& n : nodes) n.merged = find_root(parent, n.merged);
      for (Piece& pc : pieces) {
        pc.n0 = nodes[pc.n0].merged;
        pc.n1 = nodes[pc.n1].merged;
        if (pc.n0 == pc.n1) pc.alive = false;
      }
      node_pieces.build(nodes.size(), pieces);
    }
  }
  MedialObject mo;
  mo.dimension = 2;
  mo.face = face_ptr;
  mo.tolerance = std::max(options.curve_tolerance, 1e-12) * diag;
  std::vector<int> vertex_of_node(nodes.size(), -1);
  auto vertex_for = [&](int n) {
    if (vertex_of_node[n] < 0) {
      vertex_of_node[n] = static_cast<int>(mo.vertices.size());
      MedialVertex v;
      v.point = Vec3(nodes[n].p);
      v.radius = nodes[n].r;
      mo.vertices.push_back(v);
    }
    return vertex_of_node[n];
  };
  struct Chain {
    std::size_t begin = 0, end = 0;  // its node path: chain_nodes[begin, end)
    ObjectRef e0, e1;
  };
  std::vector<Chain> chains;
  std::vector<int> chain_nodes;  // all node paths, one after the other
  chain_nodes.reserve(pieces.size() + nodes.size());
  auto nodes_of = [&](const Chain& ch) {
    return std::span<const int>(chain_nodes.data() + ch.begin, ch.end - ch.begin);
  };
  std::vector<char> piece_done(pieces.size(), 0);
  auto walk = [&](int start_node, int first_piece) {
    Chain ch;
    ch.e0 = pieces[first_piece].e0;
    ch.e1 = pieces[first_piece].e1;
    ch.begin = chain_nodes.size();
    chain_nodes.push_back(start_node);
    int n = start_node, p = first_piece;
    while (true) {
      piece_done[p] = 1;
      int next = pieces[p].n0 == n ? pieces[p].n1 : pieces[p].n0;
      chain_nodes.push_back(next);
      if (!is_through(next) || next == start_node) break;
      const auto& np = node_pieces[next];
      int q = np[0] == p ? np[1] : np[0];
      if (piece_done[q]) break;
      n = next;
      p = q;
    }
    ch.end = chain_nodes.size();
    chains.push_back(ch);
  };
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    if (node_pieces[n].empty() || is_through(static_cast<int>(n))) continue;
    for (int p : node_pieces[n])
      if (!piece_done[p]) walk(static_cast<int>(n), p);
  }
  for (std::size_t p = 0; p < pieces.size(); ++p)  // closed loops of through nodes (an annulus)
    if (pieces[p].alive && !piece_done[p]) walk(pieces[p].n0, static_cast<int>(p));
  {  // the number of medial vertices (chain ends, arc centres below), to allocate them once
    std::vector<char> is_vertex(nodes.size(), 0);
    std::size_t count = 0;
    auto mark = [&](int n) { count += is_vertex[n] ? 0 : 1; is_vertex[n] = 1; };
    for (const Chain& ch : chains) {
      mark(chain_nodes[ch.begin]);
      mark(chain_nodes[ch.end - 1]);
    }
    for (std::size_t n = 0; n < nodes.size(); ++n)
      if (nodes[n].merged == static_cast<int>(n) && nodes[n].arc_centre && node_pieces[n].empty())
        mark(static_cast<int>(n));
    mo.vertices.reserve(count);
  }
  // Isolated nodes that touch a whole arc (the centre of a disc) are medial vertices too.
  for (std::size_t n = 0; n < nodes.size(); ++n)
    if (nodes[n].merged == static_cast<int>(n) && nodes[n].arc_centre && node_pieces[n].empty())
      vertex_for(static_cast<int>(n));

  // ---------------------------------------------------------------- 9. exact edge geometry
  const double curve_tol = mo.tolerance;
  // Vertices first (sequential, cheap), then the edges' geometry in parallel: each edge only
  // reads the face and the nodes and writes its own MedialEdge.
  mo.edges.resize(chains.size());
  for (std::size_t ci = 0; ci < chains.size(); ++ci) {
    mo.edges[ci].v0 = vertex_for(nodes_of(chains[ci]).front());
    mo.edges[ci].v1 = vertex_for(nodes_of(chains[ci]).back());
  }
  std::exception_ptr failure;
#pragma omp parallel
  {
    // Work lists reused by the edges of a thread (cleared per edge) instead of allocated per edge.
    std::vector<Vec2> path, kept, pts, np;
    std::vector<double> ts;
#pragma omp for schedule(dynamic, 256)
  for (long long cl = 0; cl < static_cast<long long>(chains.size()); ++cl) {
    try {
      const std::size_t ci = static_cast<std::size_t>(cl);
      const Chain& ch = chains[ci];
      const std::span<const int> ch_nodes = nodes_of(ch);
      MedialEdge& me = mo.edges[ci];
      me.defining = {ch.e0, ch.e1};
      me.kind = kind_of(face, ch.e0, ch.e1);
      auto radius_at = [&](Vec2 q) { return face.closest(ch.e0, q).distance; };
      path.clear();
      for (int n : ch_nodes) path.push_back(nodes[n].p);
      if (me.kind == BisectorKind::Conic || me.kind == BisectorKind::Sampled) {
        // The touching point on each defining curve moves monotonically along a medial edge. The
        // end vertices are refined exactly but the interior nodes are Voronoi estimates, which can
        // lie past a refined end (by about the chords' sagitta): keep only the interior nodes whose
        // touching point lies strictly between those of their kept predecessor and the last node.
        // Prefer an open curve: on a closed one (a full circle) t jumps from 1 to 0 at its vertex,
        // so its values are unwrapped along the path (consecutive nodes are close together).
        auto is_closed = [&](ObjectRef r) {
          if (r.kind != EntityKind::Edge) return false;
          const ObjectEdge& oe = face.edges[face.edge_index(r.id)];
          return oe.v0 == oe.v1;
        };
        ObjectRef curve = ch.e0.kind == EntityKind::Edge && !(is_closed(ch.e0) && ch.e1.kind == EntityKind::Edge &&
                                                               !is_closed(ch.e1))
                              ? ch.e0
                              : ch.e1;
        if (path.size() > 2 && ch_nodes.front() != ch_nodes.back()) {
          ts.resize(path.size());
          for (std::size_t i = 0; i < path.size(); ++i) ts[i] = face.closest(curve, path[i]).t;
          if (is_closed(curve))
            for (std::size_t i = 1; i < path.size(); ++i) ts[i] = ts[i - 1] + std::remainder(ts[i] - ts[i - 1], 1.0);
          double tb = ts.back(), tprev = ts.front();
          double sgn = tb > tprev ? 1.0 : -1.0;
          kept.assign(1, path.front());
          for (std::size_t i = 1; i + 1 < path.size(); ++i) {
            double ti = ts[i];
            if (sgn * (ti - tprev) > 0 && sgn * (tb - ti) > 0) {
              kept.push_back(path[i]);
              tprev = ti;
            }
          }
          kept.push_back(path.back());
          path.swap(kept);
        }
      }
      std::vector<MedialSample> geo;
      auto push = [&](Vec2 q, double r) { geo.push_back({Vec3(q), r}); };
      if (me.kind == BisectorKind::Line) {
        // Straight: the ends suffice (interior path points lie on the same line).
        geo.reserve(2);
        push(path.front(), nodes[ch_nodes.front()].r);
        push(path.back(), nodes[ch_nodes.back()].r);
      } else if (me.kind == BisectorKind::Parabola) {
        // Exact parametrisation by the foot on the directrix: p(t) = a + u t + n h(t).
        ObjectRef pt = ch.e0.kind == EntityKind::Vertex ? ch.e0 : ch.e1;
        ObjectRef ln = ch.e0.kind == EntityKind::Vertex ? ch.e1 : ch.e0;
        Vec2 F = face.vertices[face.vertex_index(pt.id)].p;
        const ObjectEdge& le = face.edges[face.edge_index(ln.id)];
        Vec2 a = face.vertices[le.v0].p, u = normalized(face.vertices[le.v1].p - a), nrm = perp(u);
        auto at = [&](double t) {
          Vec2 w = a + u * t - F;
          double wn = dot(w, nrm);
          double h = wn != 0 ? -norm2(w) / (2 * wn) : 0;
          return a + u * t + nrm * h;
        };
        double ta = dot(path.front() - a, u), tb = dot(path.back() - a, u);
        // Recursive subdivision on t until each chord's midpoint is within tolerance of the curve.
        push(path.front(), nodes[ch_nodes.front()].r);
        auto emit = [&](auto&& self, double t0, Vec2 p0, double t1, Vec2 p1, int depth) -> void {
          double tm = 0.5 * (t0 + t1);
          Vec2 pm = at(tm);
          if (depth < 40 && dist(pm, (p0 + p1) * 0.5) > curve_tol && std::fabs(t1 - t0) > 1e-12 * diag) {
            self(self, t0, p0, tm, pm, depth + 1);
            self(self, tm, pm, t1, p1, depth + 1);
          } else {
            push(p1, radius_at(p1));
          }
        };
        emit(emit, ta, path.front(), tb, path.back(), 0);
        geo.back() = {Vec3(path.back()), nodes[ch_nodes.back()].r};
      } else {
        // Conic / sampled: the Voronoi path, densified and projected onto the exact bisector,
        // then subdivided until each chord's midpoint (projected) is within tolerance.
        auto project = [&](Vec2 q, Vec2 tangent, double w) {
          Vec2 d = perp(normalized(tangent));
          if (norm2(d) == 0) return q;
          Vec2 r = q;
          // The chords put the Voronoi path within a small fraction of the radius of the exact
          // curve: search no farther.
          double reach = std::min(w, 0.2 * face.closest(ch.e0, q).distance + 1e-9 * diag);
          if (project_on_bisector(face, ch.e0, ch.e1, r, d, reach)) return r;
          return q;
        };
        pts.assign(1, path.front());
        double len = 0;
        for (std::size_t i = 1; i < path.size(); ++i) len += dist(path[i - 1], path[i]);
        double step = std::max(len / 8.0, 1e-9 * diag);
        for (std::size_t i = 1; i < path.size(); ++i) {
          double l = dist(path[i - 1], path[i]);
          int k = std::max(1, static_cast<int>(std::ceil(l / step)));
          for (int j = 1; j <= k; ++j) {
            Vec2 q = path[i - 1] + (path[i] - path[i - 1]) * (double(j) / k);
            if (!(i + 1 == path.size() && j == k)) q = project(q, path[i] - path[i - 1], std::max(l, step));
            pts.push_back(q);
          }
        }
        for (int pass = 0; pass < 30; ++pass) {
          np.assign(1, pts[0]);
          bool split = false;
          for (std::size_t i = 1; i < pts.size(); ++i) {
            Vec2 c = (pts[i - 1] + pts[i]) * 0.5;
            double l = dist(pts[i - 1], pts[i]);
            if (l > 1e-9 * diag) {
              Vec2 m = project(c, pts[i] - pts[i - 1], l);
              if (dist(m, c) > curve_tol) {
                np.push_back(m);
                split = true;
              }
            }
            np.push_back(pts[i]);
          }
          pts.swap(np);
          if (!split) break;
        }
        geo.reserve(pts.size());
        for (std::size_t i = 0; i < pts.size(); ++i) {
          double r = i == 0 ? nodes[ch_nodes.front()].r : i + 1 == pts.size() ? nodes[ch_nodes.back()].r : radius_at(pts[i]);
          push(pts[i], r);
        }
      }
      me.geometry = std::move(geo);
    } catch (...) {
#pragma omp critical(medial_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  }
  if (failure) std::rethrow_exception(failure);
  {
    std::vector<int> degree(mo.vertices.size(), 0);  // each list allocated once, at its size
    for (const MedialEdge& e : mo.edges) {
      ++degree[e.v0];
      ++degree[e.v1];
    }
    for (std::size_t vi = 0; vi < mo.vertices.size(); ++vi) mo.vertices[vi].edges.reserve(degree[vi]);
  }
  for (std::size_t ci = 0; ci < mo.edges.size(); ++ci) {
    mo.vertices[mo.edges[ci].v0].edges.push_back(static_cast<int>(ci));
    mo.vertices[mo.edges[ci].v1].edges.push_back(static_cast<int>(ci));
  }
  progress("refine", 0.75);

  // ---------------------------------------------------------------- 10. vertices: defining, touching
  // Each vertex independently (in parallel): its defining entities are those of its edges and
  // cells, and the ends of touched edges, that lie at distance r.
#pragma omp parallel
  {
    std::vector<ObjectRef> ents;  // reused: this loop runs once per medial vertex
    std::vector<ObjectRef> defining;  // collected here, then stored at their size (one allocation)
    std::vector<TouchingPoint> touching;
#pragma omp for schedule(dynamic, 512)
  for (long long nl = 0; nl < static_cast<long long>(nodes.size()); ++nl) {
    const std::size_t n = static_cast<std::size_t>(nl);
    int vi = vertex_of_node[n];
    if (vi < 0) continue;
    try {
      MedialVertex& v = mo.vertices[vi];
      ents.clear();
      for (int ei : v.edges)
        for (const ObjectRef& r : mo.edges[ei].defining) ents.push_back(r);
      for (int ci : nodes[n].cells) {
        ents.push_back(ctx.cells[ci].entity);
        if (ctx.cells[ci].joint >= 0) ents.push_back({EntityKind::Vertex, face.vertices[ctx.cells[ci].joint].id});
      }
      for (std::size_t k = 0, m = ents.size(); k < m; ++k)  // the ends of touched edges (joints)
        if (ents[k].kind == EntityKind::Edge) {
          const ObjectEdge& oe = face.edges[face.edge_index(ents[k].id)];
          ents.push_back({EntityKind::Vertex, face.vertices[oe.v0].id});
          ents.push_back({EntityKind::Vertex, face.vertices[oe.v1].id});
        }
      std::sort(ents.begin(), ents.end());
      ents.erase(std::unique(ents.begin(), ents.end()), ents.end());
      Vec2 p = v.point.xy();
      double touch_tol = 1e-7 * diag + 1e-6 * v.radius;
      defining.assign(v.defining.begin(), v.defining.end());
      touching.assign(v.touching.begin(), v.touching.end());
      for (const ObjectRef& r : ents) {
        ClosestPoint c = face.closest(r, p);
        if (std::fabs(c.distance - v.radius) > touch_tol) continue;  // a neighbour's cell, not touched
        defining.push_back(r);
        bool dup = false;
        for (const auto& t : touching) dup = dup || dist(t.point.xy(), c.point) <= 1e-9 * diag;
        if (!dup) touching.push_back({r, Vec3(c.point), c.parameter, 0});
      }
      v.defining.assign(defining.begin(), defining.end());
      v.touching.assign(touching.begin(), touching.end());
    } catch (...) {
#pragma omp critical(medial_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  }
  if (failure) std::rethrow_exception(failure);

  // ---------------------------------------------------------------- 11. primary flags
  // Each edge its own flag (in parallel).
#pragma omp parallel for schedule(dynamic, 4096)
  for (long long el = 0; el < static_cast<long long>(mo.edges.size()); ++el) {
    try {
      MedialEdge& e = mo.edges[static_cast<std::size_t>(el)];
      for (int vi : {e.v0, e.v1}) {
        const MedialVertex& v = mo.vertices[vi];
        if (v.radius > 1e-12 * diag) continue;
        for (const ObjectRef& r : v.defining)
          if (r.kind == EntityKind::Vertex && face.interior_angle(r.id) < M_PI - 1e-12) e.primary = false;
      }
    } catch (...) {
#pragma omp critical(medial_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  mo.build_index();
  st.seconds_refine = seconds_since(t0);
  if (stats) *stats = st;
  return mo;
}

// The object entities whose distance from a medial point is below its radius: a disc that is not
// empty. Only the entities defining the vertices within two edges are asked (O(1) per point): a
// wrong topology from the pieces of an arc comes from a near-tie of neighbouring vertices.
// Appends the defining entities and the intruder of every such disc to `involved`.
std::size_t count_non_empty_discs(const MedialObject& mo, double tol, std::vector<ObjectRef>& involved) {
  const Face& face = *mo.face;
  std::size_t bad = 0;
  std::vector<ObjectRef> near;
  auto gather = [&](int v0) {
    near.clear();
    for (int e1 : mo.vertices[v0].edges) {
      int v1 = mo.edges[e1].v0 == v0 ? mo.edges[e1].v1 : mo.edges[e1].v0;
      for (int e2 : mo.vertices[v1].edges) {
        int v2 = mo.edges[e2].v0 == v1 ? mo.edges[e2].v1 : mo.edges[e2].v0;
        for (int v : {v1, v2})
          near.insert(near.end(), mo.vertices[v].defining.begin(), mo.vertices[v].defining.end());
      }
    }
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
  };
  auto check = [&](Vec2 p, double r, const std::vector<ObjectRef>& defining) {
    for (const ObjectRef& x : near) {
      if (std::find(defining.begin(), defining.end(), x) != defining.end()) continue;
      if (face.closest(x, p).distance < r - tol) {
        ++bad;
        involved.insert(involved.end(), defining.begin(), defining.end());
        involved.push_back(x);
        return;
      }
    }
  };
  for (std::size_t vi = 0; vi < mo.vertices.size(); ++vi) {
    gather(static_cast<int>(vi));
    check(mo.vertices[vi].point.xy(), mo.vertices[vi].radius, mo.vertices[vi].defining);
  }
  for (const MedialEdge& e : mo.edges) {
    gather(e.v0);
    for (const MedialSample& s : e.geometry) check(s.p.xy(), s.r, e.defining);
  }
  return bad;
}

}  // namespace

MedialObject compute_medial_axis_2d(const FacePtr& face_ptr, const MedialAxis2DOptions& options,
                                    MedialAxis2DStats* stats) {
  if (!face_ptr) throw InvalidArgument("compute_medial_axis_2d: null face");
  const Face& face = *face_ptr;
  constexpr double kMaxSag = 1e-4;  // pieces of an arc within this of it, relative to the diagonal
  std::vector<double> edge_sag(face.edges.size(), kMaxSag);
  MedialObject mo = compute_once(face_ptr, options, stats, edge_sag);
  // Straight faces are exact. With arcs, the circumscribed pieces can order the vertices of a
  // near-tie (four entities almost on one circle, closer together than the pieces' sagitta)
  // differently from the exact axis; a disc there is not empty. Such faces are computed again
  // with the arcs involved cut 100x finer, twice at most; the result with fewer such discs is kept.
  bool curved = std::any_of(face.edges.begin(), face.edges.end(),
                            [](const ObjectEdge& e) { return e.kind == CurveKind::Arc; });
  if (curved) {
    const double tol = 1e-7 * face.diagonal();
    std::vector<ObjectRef> involved;
    std::size_t bad = count_non_empty_discs(mo, tol, involved);
    for (int retry = 0; retry < 2 && bad > 0; ++retry) {
      std::vector<char> refine(face.edges.size(), 0);
      for (const ObjectRef& r : involved) {
        if (r.kind == EntityKind::Edge) {
          refine[face.edge_index(r.id)] = 1;
        } else if (r.kind == EntityKind::Vertex) {
          int vi = face.vertex_index(r.id);
          for (std::size_t i = 0; i < face.edges.size(); ++i)
            if (face.edges[i].v0 == vi || face.edges[i].v1 == vi) refine[i] = 1;
        }
      }
      bool any = false;
      for (std::size_t i = 0; i < face.edges.size(); ++i)
        if (refine[i] && face.edges[i].kind == CurveKind::Arc) {
          edge_sag[i] *= 1e-2;
          any = true;
        }
      if (!any) break;
      MedialAxis2DStats st2;
      MedialObject again = compute_once(face_ptr, options, stats ? &st2 : nullptr, edge_sag);
      std::vector<ObjectRef> involved2;
      std::size_t bad2 = count_non_empty_discs(again, tol, involved2);
      if (stats) {
        ++stats->arc_retries;
        stats->sites = st2.sites;
        stats->voronoi_edges = st2.voronoi_edges;
        stats->seconds_sites += st2.seconds_sites;
        stats->seconds_voronoi += st2.seconds_voronoi;
        stats->seconds_extract += st2.seconds_extract;
        stats->seconds_refine += st2.seconds_refine;
      }
      if (bad2 >= bad) break;
      mo = std::move(again);
      bad = bad2;
      involved = std::move(involved2);
    }
  }
  if (options.progress) options.progress("done", 1);
  return mo;
}

}  // namespace medmesh
