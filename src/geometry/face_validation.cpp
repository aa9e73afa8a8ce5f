// Validity checks of a face (see face_validation.hpp).
//
// Intersections are found with the sweep-line test of M. I. Shamos and D. Hoey, "Geometric
// intersection problems", FOCS 1976: the boundary is cut into x-monotone pieces (segments and
// quarter-arcs), a vertical line sweeps over their end points, and only pieces that become
// neighbours in the vertical order are tested. That is O(n log n) whatever the shape (a bounding
// box method degrades to O(n^2) on jagged polygons whose long thin pieces all overlap in x).
// Pieces are tested exactly (segment/segment, line/circle, circle/circle) with the touch
// tolerance. The sweep also tells, at the leftmost point of each hole, which loop lies just below
// it, which settles whether the hole is inside the outer loop and outside the other holes.
#include "geometry/face_validation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <memory_resource>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.hpp"

namespace medmesh {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Angle of `a` measured from `start` in the direction of `sweep`, in [0, 2 pi).
double angle_from(double start, double a, double sweep) {
  double d = sweep >= 0 ? a - start : start - a;
  d = std::fmod(d, kTwoPi);
  if (d < 0) d += kTwoPi;
  return d;
}

bool finite(Vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

// The working frame: centred on the face and turned by an irrational-looking angle, so that the
// vertical and horizontal edges common in inputs are not vertical for the sweep.
struct Frame {
  Vec2 origin;
  double theta = 0.3183098861837907;  // 1 / pi radians
  double c = std::cos(theta), s = std::sin(theta);
  Vec2 to(Vec2 p) const {
    Vec2 d = p - origin;
    return {c * d.x - s * d.y, s * d.x + c * d.y};
  }
  Vec2 from(Vec2 q) const { return origin + Vec2{c * q.x + s * q.y, -s * q.x + c * q.y}; }
};

struct ArcPiece {
  Vec2 c;
  double r = 0, a0 = 0, sw = 0;
};

// An x-monotone piece of a loop, in the working frame. p0 -> p1 is loop order.
struct Piece {
  Vec2 p0, p1;
  int loop = 0;
  int seq = 0;    // position in its loop's piece sequence
  int edge = 0;   // index in Face::edges
  int arc = -1;   // index into the arc table, -1 for a straight piece
  bool upper = false;  // arcs: on the upper half of the circle
  Vec2 left() const { return (p0.x < p1.x || (p0.x == p1.x && p0.y <= p1.y)) ? p0 : p1; }
  Vec2 right() const { return (p0.x < p1.x || (p0.x == p1.x && p0.y <= p1.y)) ? p1 : p0; }
};

bool in_span(const ArcPiece& a, Vec2 q, double tol_angle) {
  double ang = std::atan2(q.y - a.c.y, q.x - a.c.x);
  double off = angle_from(a.a0, ang, a.sw);
  return off <= std::fabs(a.sw) + tol_angle || off >= kTwoPi - tol_angle;
}

struct Near {
  double distance = kInf;
  Vec2 point;
  void take(double d, Vec2 p) {
    if (d < distance) {
      distance = d;
      point = p;
    }
  }
};

Near closest_on_segment(Vec2 a, Vec2 b, Vec2 q) {
  Vec2 d = b - a;
  double l2 = norm2(d);
  double t = l2 > 0 ? std::clamp(dot(q - a, d) / l2, 0.0, 1.0) : 0.0;
  Near n;
  n.point = a + d * t;
  n.distance = dist(q, n.point);
  return n;
}

Near closest_on_arc(const ArcPiece& a, Vec2 p0, Vec2 p1, Vec2 q) {
  Near n;
  Vec2 d = q - a.c;
  double nd = norm(d);
  if (nd > 0 && in_span(a, q, 0)) n.take(std::fabs(nd - a.r), a.c + d * (a.r / nd));
  n.take(dist(q, p0), p0);
  n.take(dist(q, p1), p1);
  return n;
}

struct SweepState {
  double x = 0, y = 0;
};

// What the sweep keeps of a piece: its end points left to right (kept in the tree node itself,
// so that comparisons do not chase pointers).
struct Key {
  Vec2 l, r;
  int piece = 0;
  int arc = -1;
  bool upper = false;
};

// Vertical order of the pieces crossing the sweep line; ties (pieces through one point) are
// broken by the slope and then the curvature just to the right of the point.
struct Order {
  const std::vector<ArcPiece>* arcs;
  const SweepState* at;

  double y_of(const Key& p) const {
    const Vec2 l = p.l, r = p.r;
    const double x = at->x;
    if (l.x == r.x) return std::clamp(at->y, l.y, r.y);
    if (x <= l.x) return l.y;
    if (x >= r.x) return r.y;
    if (p.arc < 0) return l.y + (r.y - l.y) * ((x - l.x) / (r.x - l.x));
    const ArcPiece& a = (*arcs)[p.arc];
    double dx = x - a.c.x;
    double h = std::sqrt(std::max(0.0, a.r * a.r - dx * dx));
    return p.upper ? a.c.y + h : a.c.y - h;
  }
  double slope_of(const Key& p, double y) const {
    if (p.arc < 0) return p.l.x == p.r.x ? kInf : (p.r.y - p.l.y) / (p.r.x - p.l.x);
    const ArcPiece& a = (*arcs)[p.arc];
    double dx = at->x - a.c.x, dy = y - a.c.y;
    double s = p.upper ? 1.0 : -1.0;
    if (dy == 0 || (dy > 0) != p.upper) return (dx < 0 ? s : -s) * kInf;
    return -dx / dy;
  }
  double curvature_of(const Key& p, double y) const {
    if (p.arc < 0) return 0;
    const ArcPiece& a = (*arcs)[p.arc];
    double dy = y - a.c.y;
    if (dy == 0 || (dy > 0) != p.upper) return p.upper ? -kInf : kInf;
    return -a.r * a.r / (dy * dy * dy);
  }
  bool operator()(const Key& a, const Key& b) const {
    if (a.piece == b.piece) return false;
    double ya = y_of(a), yb = y_of(b);
    if (ya != yb) return ya < yb;
    double sa = slope_of(a, ya), sb = slope_of(b, yb);
    if (sa != sb) return sa < sb;
    double ka = curvature_of(a, ya), kb = curvature_of(b, yb);
    if (ka != kb) return ka < kb;
    return a.piece < b.piece;
  }
};

using Status = std::pmr::set<Key, Order>;

class Checker {
 public:
  Checker(const Face& face, const FaceValidationOptions& options) : face_(face), options_(options) {
    src_ = face.source.empty() ? std::string("face") : face.source;
  }

  void run();

 private:
  const Face& face_;
  const FaceValidationOptions& options_;
  std::string src_;
  double diag_ = 0, tol_ = 0;
  Frame frame_;
  std::vector<Piece> pieces_;
  std::vector<ArcPiece> arcs_;
  std::vector<int> loop_pieces_;  // piece count per loop
  std::string containment_error_;
  int zero_area_loop_ = -1;

  [[noreturn]] void fail(const std::string& what) const { throw InputError(src_ + ": " + what); }

  std::string point_text(Vec2 working) const {
    Vec2 p = frame_.from(working);
    double snap = 1e-9 * diag_;
    if (std::fabs(p.x) <= snap) p.x = 0;
    if (std::fabs(p.y) <= snap) p.y = 0;
    std::ostringstream o;
    o << "(" << p.x << ", " << p.y << ")";
    return o.str();
  }

  std::string edge_text(int ei) const {
    std::ostringstream o;
    o << "edge " << face_.edges[ei].id;
    return o.str();
  }

  void check_entities();
  void check_areas();
  void build_pieces();
  void sweep();
  void check_close_nodes();

  Near closest_on_piece(const Piece& p, Vec2 q) const {
    if (p.arc < 0) return closest_on_segment(p.p0, p.p1, q);
    return closest_on_arc(arcs_[p.arc], p.p0, p.p1, q);
  }
  Near distance(const Piece& a, const Piece& b) const;
  std::optional<Vec2> adjacent_overlap(const Piece& a, const Piece& b) const;
  void test_pair(int i, int j);
  [[noreturn]] void report_pair(const Piece& a, const Piece& b, Vec2 where) const;
  void classify_hole(int piece, Status::iterator it, const Status& status);
  bool inside_loop(int loop, Vec2 q) const;

};

// ------------------------------------------------------------------ entity checks

void Checker::check_entities() {
  if (face_.loops.empty()) fail("the face has no loops");
  const int nv = static_cast<int>(face_.vertices.size());
  const int ne = static_cast<int>(face_.edges.size());
  for (const auto& v : face_.vertices) {
    if (!finite(v.p)) {
      std::ostringstream o;
      o << "vertex " << v.id << " has a non-finite coordinate";
      fail(o.str());
    }
  }
  for (int ei = 0; ei < ne; ++ei) {
    const ObjectEdge& e = face_.edges[ei];
    if (e.v0 < 0 || e.v0 >= nv || e.v1 < 0 || e.v1 >= nv)
      throw InvalidArgument(src_ + ": " + edge_text(ei) + " refers to a vertex index out of range");
    if (e.kind == CurveKind::Arc) {
      if (!finite(e.center) || !std::isfinite(e.radius) || !std::isfinite(e.angle0) || !std::isfinite(e.sweep))
        fail(edge_text(ei) + " is an arc with a non-finite centre, radius or angle");
      if (!(e.radius > 0)) fail(edge_text(ei) + " is an arc with zero radius");
      if (e.sweep == 0) fail(edge_text(ei) + " is an arc with zero sweep");
      if (std::fabs(e.sweep) > kTwoPi * (1 + 1e-12)) fail(edge_text(ei) + " is an arc sweeping more than a full turn");
    } else if (e.kind == CurveKind::Polyline) {
      if (e.polyline.size() < 2) fail(edge_text(ei) + " is a polyline with fewer than 2 points");
      for (const Vec2& p : e.polyline)
        if (!finite(p)) fail(edge_text(ei) + " has a non-finite polyline point");
    }
  }
  for (std::size_t li = 0; li < face_.loops.size(); ++li) {
    const auto& l = face_.loops[li].edges;
    if (l.empty()) fail("loop " + std::to_string(li) + " is empty");
    for (int ei : l)
      if (ei < 0 || ei >= ne)
        throw InvalidArgument(src_ + ": loop " + std::to_string(li) + " refers to an edge index out of range");
    for (std::size_t k = 0; k < l.size(); ++k) {
      const ObjectEdge& a = face_.edges[l[k]];
      const ObjectEdge& b = face_.edges[l[(k + 1) % l.size()]];
      if (a.v1 != b.v0)
        fail("loop " + std::to_string(li) + " is not closed: " + edge_text(l[k]) + " does not end where " +
             edge_text(l[(k + 1) % l.size()]) + " starts");
    }
  }

  Box2 box = face_.bbox();
  diag_ = box.diagonal();
  // The diagonal overflows for coordinates near the double range (about 1e154 and beyond).
  if (!std::isfinite(diag_)) fail("the face's coordinates are too large (its size overflows a double)");
  tol_ = options_.touch_tolerance * diag_;
  frame_.origin = (box.lo + box.hi) * 0.5;

  // Geometry agrees with the vertices (arcs and polylines start and end on them).
  const double end_tol = 1e-5 * diag_;
  for (int ei = 0; ei < ne; ++ei) {
    const ObjectEdge& e = face_.edges[ei];
    Vec2 a = face_.vertices[e.v0].p, b = face_.vertices[e.v1].p;
    if (e.kind == CurveKind::Line) {
      if (a == b) fail(edge_text(ei) + " has zero length");
    } else if (e.kind == CurveKind::Arc) {
      Vec2 s = e.center + Vec2{std::cos(e.angle0), std::sin(e.angle0)} * e.radius;
      Vec2 t = e.center + Vec2{std::cos(e.angle0 + e.sweep), std::sin(e.angle0 + e.sweep)} * e.radius;
      if (dist(s, a) > end_tol || dist(t, b) > end_tol) fail(edge_text(ei) + " is an arc that does not end on its vertices");
      bool full = std::fabs(std::fabs(e.sweep) - kTwoPi) <= 1e-9;
      if ((e.v0 == e.v1) != full)
        fail(edge_text(ei) + (full ? " is a full circle between two different vertices"
                                   : " is an arc that starts and ends on the same vertex but is not a full circle"));
      if (e.radius <= 1e-12 * diag_) fail(edge_text(ei) + " is an arc with zero radius");
    } else {
      if (dist(e.polyline.front(), a) > end_tol || dist(e.polyline.back(), b) > end_tol)
        fail(edge_text(ei) + " is a polyline that does not end on its vertices");
    }
  }
}

// A loop of zero area is reported at once when it is flat (all its points on one line, like
// collinear points); otherwise (a bow tie whose two halves cancel) the sweep reports where it
// crosses itself, and the zero area is the fallback.
void Checker::check_areas() {
  for (std::size_t li = 0; li < face_.loops.size(); ++li) {
    double a = face_.loop_area(static_cast<int>(li));
    if (std::isfinite(a) && std::fabs(a) > 1e-12 * diag_ * diag_) continue;
    std::vector<Vec2> pts;
    bool curved = false;
    for (int ei : face_.loops[li].edges) {
      const ObjectEdge& e = face_.edges[ei];
      pts.push_back(face_.vertices[e.v0].p);
      pts.insert(pts.end(), e.polyline.begin(), e.polyline.end());
      curved = curved || e.kind == CurveKind::Arc;
    }
    Vec2 p0 = pts.front(), p1 = p0;
    for (const Vec2& p : pts)
      if (dist(p, p0) > dist(p1, p0)) p1 = p;
    bool flat = !curved;
    double len = dist(p0, p1);
    for (const Vec2& p : pts)
      if (flat && len > 0 && std::fabs(cross(p1 - p0, p - p0)) / len > 1e-9 * diag_) flat = false;
    if (!std::isfinite(a)) fail("loop " + std::to_string(li) + " has a non-finite area (coordinates too large)");
    if (flat) fail("loop " + std::to_string(li) + " has zero area");
    if (zero_area_loop_ < 0) zero_area_loop_ = static_cast<int>(li);
  }
}

// ------------------------------------------------------------------ pieces

void Checker::build_pieces() {
  loop_pieces_.assign(face_.loops.size(), 0);
  std::size_t estimate = 0;
  for (const auto& e : face_.edges)
    estimate += e.kind == CurveKind::Line ? 1 : e.kind == CurveKind::Polyline ? e.polyline.size() : 6;
  pieces_.reserve(estimate);
  auto add_segment = [&](Vec2 a, Vec2 b, int li, int ei) {
    if (a == b) return;
    Piece p;
    p.p0 = a;
    p.p1 = b;
    p.loop = li;
    p.seq = loop_pieces_[li]++;
    p.edge = ei;
    pieces_.push_back(p);
  };
  for (std::size_t lu = 0; lu < face_.loops.size(); ++lu) {
    const int li = static_cast<int>(lu);
    for (int ei : face_.loops[li].edges) {
      const ObjectEdge& e = face_.edges[ei];
      Vec2 a = frame_.to(face_.vertices[e.v0].p), b = frame_.to(face_.vertices[e.v1].p);
      if (e.kind == CurveKind::Line) {
        add_segment(a, b, li, ei);
      } else if (e.kind == CurveKind::Polyline) {
        Vec2 prev = a;
        for (std::size_t k = 1; k + 1 < e.polyline.size(); ++k) {
          Vec2 q = frame_.to(e.polyline[k]);
          add_segment(prev, q, li, ei);
          if (q != prev) prev = q;
        }
        add_segment(prev, b, li, ei);
      } else {
        // Cut at the quarter angles of the working frame, where the arc turns in x or y. A cut
        // closer than a few tolerances to an end is skipped (no tiny pieces).
        Vec2 c = frame_.to(e.center);
        double a0 = e.angle0 + frame_.theta, sw = e.sweep;
        double margin = 16 * tol_ / e.radius;
        std::vector<double> cuts;  // angles offsets from a0 along the sweep, in (0, |sw|)
        double span = std::fabs(sw);
        double dir = sw > 0 ? 1.0 : -1.0;
        for (int k = -12; k <= 12; ++k) {
          double q = k * (kPi / 2);
          double off = (q - a0) * dir;
          if (off > margin && off < span - margin) cuts.push_back(off);
        }
        std::sort(cuts.begin(), cuts.end());
        cuts.push_back(span);
        double from = 0;
        Vec2 start = a;
        for (std::size_t k = 0; k < cuts.size(); ++k) {
          double to = cuts[k];
          Vec2 end = k + 1 == cuts.size() ? b
                                          : c + Vec2{std::cos(a0 + dir * to), std::sin(a0 + dir * to)} * e.radius;
          if (start != end) {
            ArcPiece ap{c, e.radius, a0 + dir * from, dir * (to - from)};
            Piece p;
            p.p0 = start;
            p.p1 = end;
            p.loop = li;
            p.seq = loop_pieces_[li]++;
            p.edge = ei;
            p.arc = static_cast<int>(arcs_.size());
            double mid = ap.a0 + 0.5 * ap.sw;
            p.upper = std::sin(mid) >= 0;
            arcs_.push_back(ap);
            pieces_.push_back(p);
          }
          start = end;
          from = to;
        }
      }
    }
  }
}

// ------------------------------------------------------------------ pair tests

Near Checker::distance(const Piece& a, const Piece& b) const {
  Near n;
  if (a.arc < 0 && b.arc < 0) {
    Vec2 p = a.p0, q = a.p1, r = b.p0, s = b.p1;
    double o1 = cross(q - p, r - p), o2 = cross(q - p, s - p);
    double o3 = cross(s - r, p - r), o4 = cross(s - r, q - r);
    if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) {
      double t = cross(r - p, s - r) / cross(q - p, s - r);
      n.take(0, p + (q - p) * t);
      return n;
    }
    for (Vec2 e : {r, s}) {
      Near m = closest_on_segment(p, q, e);
      n.take(m.distance, m.point);
    }
    for (Vec2 e : {p, q}) {
      Near m = closest_on_segment(r, s, e);
      n.take(m.distance, e);
    }
    return n;
  }
  if (a.arc >= 0 && b.arc < 0) return distance(b, a);
  if (a.arc < 0) {  // segment a, arc b
    const ArcPiece& arc = arcs_[b.arc];
    Vec2 p = a.p0, u = a.p1 - a.p0;
    double l2 = norm2(u);
    double tf = dot(arc.c - p, u) / l2;
    Vec2 f = p + u * tf;
    double h = dist(f, arc.c);
    if (h <= arc.r) {
      double w = std::sqrt(std::max(0.0, arc.r * arc.r - h * h) / l2);
      for (double t : {tf - w, tf + w}) {
        if (t >= 0 && t <= 1) {
          Vec2 x = p + u * t;
          if (in_span(arc, x, 0)) {
            n.take(0, x);
            return n;
          }
        }
      }
    }
    if (tf >= 0 && tf <= 1 && h > 0 && in_span(arc, f, 0)) n.take(std::fabs(h - arc.r), f);
    for (Vec2 e : {a.p0, a.p1}) {
      Near m = closest_on_arc(arc, b.p0, b.p1, e);
      n.take(m.distance, e);
    }
    for (Vec2 e : {b.p0, b.p1}) {
      Near m = closest_on_segment(a.p0, a.p1, e);
      n.take(m.distance, m.point);
    }
    return n;
  }
  // two arcs
  const ArcPiece& A = arcs_[a.arc];
  const ArcPiece& B = arcs_[b.arc];
  Vec2 d = B.c - A.c;
  double dd = norm(d);
  if (dd > 0) {
    if (dd <= A.r + B.r && dd >= std::fabs(A.r - B.r)) {
      double m = (dd * dd + A.r * A.r - B.r * B.r) / (2 * dd);
      double h = std::sqrt(std::max(0.0, A.r * A.r - m * m));
      Vec2 mid = A.c + d * (m / dd);
      for (double sgn : {-1.0, 1.0}) {
        Vec2 x = mid + perp(d) * (sgn * h / dd);
        if (in_span(A, x, 0) && in_span(B, x, 0)) {
          n.take(0, x);
          return n;
        }
      }
    }
    Vec2 u = d / dd;
    for (double sgn : {-1.0, 1.0}) {
      Vec2 x = A.c + u * (sgn * A.r);
      if (in_span(A, x, 0)) n.take(closest_on_arc(B, b.p0, b.p1, x).distance, x);
      Vec2 y = B.c + u * (sgn * B.r);
      if (in_span(B, y, 0)) {
        Near m = closest_on_arc(A, a.p0, a.p1, y);
        n.take(m.distance, m.point);
      }
    }
  } else {
    for (Vec2 e : {b.p0, b.p1})
      if (in_span(A, e, 0)) n.take(std::fabs(A.r - B.r), e);
    for (Vec2 e : {a.p0, a.p1})
      if (in_span(B, e, 0)) n.take(std::fabs(A.r - B.r), e);
  }
  for (Vec2 e : {a.p0, a.p1}) {
    Near m = closest_on_arc(B, b.p0, b.p1, e);
    n.take(m.distance, e);
  }
  for (Vec2 e : {b.p0, b.p1}) {
    Near m = closest_on_arc(A, a.p0, a.p1, e);
    n.take(m.distance, m.point);
  }
  return n;
}

// Consecutive pieces a -> b (a.p1 == b.p0 = P): do they meet anywhere but at P?
std::optional<Vec2> Checker::adjacent_overlap(const Piece& a, const Piece& b) const {
  const Vec2 P = a.p1;
  // The far end of one lies on the other (a spike going back on itself, a loop closing early).
  {
    Near m = closest_on_piece(a, b.p1);
    if (m.distance <= tol_ && dist(m.point, P) > tol_) return m.point;
    m = closest_on_piece(b, a.p0);
    if (m.distance <= tol_ && dist(m.point, P) > tol_) return m.point;
  }
  if (a.arc < 0 && b.arc < 0) return std::nullopt;
  if (a.arc < 0 || b.arc < 0) {
    // Line and circle through P: the second intersection is P + t d with t = -2 d.(P - c) / |d|^2.
    const Piece& arcp = a.arc < 0 ? b : a;
    const ArcPiece& arc = arcs_[arcp.arc];
    Vec2 far = a.arc < 0 ? a.p0 : b.p1;
    Vec2 d = far - P;
    double l = norm(d);
    if (l == 0) return std::nullopt;
    double t = -2 * dot(d, P - arc.c) / (l * l);
    Vec2 q = P + d * t;
    if (t * l > tol_ && t <= 1 + tol_ / l && in_span(arc, q, tol_ / arc.r)) return q;
    return std::nullopt;
  }
  const ArcPiece& A = arcs_[a.arc];
  const ArcPiece& B = arcs_[b.arc];
  Vec2 d = B.c - A.c;
  double dd = norm(d);
  if (dd <= tol_ && std::fabs(A.r - B.r) <= tol_) {
    // The same circle: b retraces a when it turns the other way.
    if ((A.sw > 0) != (B.sw > 0)) {
      const ArcPiece& shorter = std::fabs(A.sw) * A.r < std::fabs(B.sw) * B.r ? A : B;
      double ang = shorter.a0 + 0.5 * shorter.sw;
      return shorter.c + Vec2{std::cos(ang), std::sin(ang)} * shorter.r;
    }
    return std::nullopt;
  }
  if (dd == 0) return std::nullopt;
  // Two circles through P meet again at P mirrored in the line of centres.
  Vec2 u = d / dd;
  Vec2 foot = A.c + u * dot(P - A.c, u);
  Vec2 q = foot * 2 - P;
  if (dist(q, P) > tol_ && in_span(A, q, tol_ / A.r) && in_span(B, q, tol_ / B.r)) return q;
  return std::nullopt;
}

void Checker::report_pair(const Piece& a, const Piece& b, Vec2 where) const {
  std::ostringstream o;
  if (a.loop == b.loop) {
    o << "loop " << a.loop << " self-intersects near " << point_text(where);
  } else if (a.loop == 0 || b.loop == 0) {
    o << "loop " << std::max(a.loop, b.loop) << " (a hole) touches or crosses the outer loop near "
      << point_text(where);
  } else {
    o << "loops " << std::min(a.loop, b.loop) << " and " << std::max(a.loop, b.loop)
      << " (holes) overlap or touch near " << point_text(where);
  }
  fail(o.str());
}

void Checker::test_pair(int i, int j) {
  const Piece& a = pieces_[i];
  const Piece& b = pieces_[j];
  if (a.loop == b.loop) {
    const int m = loop_pieces_[a.loop];
    if (m <= 2) return;  // two pieces closing a loop meet at both ends; a zero area was caught before
    if (a.edge == b.edge && a.arc >= 0 && b.arc >= 0) return;  // parts of one arc never cross
    if (b.seq == a.seq + 1 || (a.seq == m - 1 && b.seq == 0)) {
      if (auto q = adjacent_overlap(a, b)) report_pair(a, b, *q);
      return;
    }
    if (a.seq == b.seq + 1 || (b.seq == m - 1 && a.seq == 0)) {
      if (auto q = adjacent_overlap(b, a)) report_pair(a, b, *q);
      return;
    }
  }
  Near n = distance(a, b);
  if (n.distance <= tol_) report_pair(a, b, n.point);
}

// ------------------------------------------------------------------ the sweep

void Checker::classify_hole(int piece, Status::iterator it, const Status& status) {
  if (!containment_error_.empty()) return;
  const int hole = pieces_[piece].loop;
  // The first piece below the hole's leftmost point that belongs to another loop.
  const Piece* below = nullptr;
  while (it != status.begin()) {
    --it;
    if (pieces_[it->piece].loop != hole) {
      below = &pieces_[it->piece];
      break;
    }
  }
  std::ostringstream o;
  if (!below) {
    o << "loop " << hole << " (a hole) lies outside the outer loop";
    containment_error_ = o.str();
    return;
  }
  // Outer loop counter-clockwise: above a rightward piece is inside. Holes clockwise: above a
  // leftward piece is inside the hole. A vertical piece (rare in the turned frame) has no
  // above; then count crossings.
  bool rightward = below->p1.x > below->p0.x;
  if (below->p1.x == below->p0.x) {
    bool inside = inside_loop(below->loop, pieces_[piece].left());
    rightward = below->loop == 0 ? inside : !inside;
  }
  if (below->loop == 0) {
    if (!rightward) {
      o << "loop " << hole << " (a hole) lies outside the outer loop";
      containment_error_ = o.str();
    }
  } else if (!rightward) {
    o << "loop " << hole << " (a hole) lies inside loop " << below->loop << " (another hole)";
    containment_error_ = o.str();
  }
}

// Even-odd test of a point against one loop (a ray towards +x; pieces are y-monotone).
bool Checker::inside_loop(int loop, Vec2 q) const {
  bool inside = false;
  for (const Piece& p : pieces_) {
    if (p.loop != loop || (p.p0.y > q.y) == (p.p1.y > q.y)) continue;
    double x;
    if (p.arc < 0) {
      x = p.p0.x + (q.y - p.p0.y) * (p.p1.x - p.p0.x) / (p.p1.y - p.p0.y);
    } else {
      const ArcPiece& a = arcs_[p.arc];
      double dy = q.y - a.c.y;
      double dx = std::sqrt(std::max(0.0, a.r * a.r - dy * dy));
      double mid = a.a0 + 0.5 * a.sw;
      x = std::cos(mid) >= 0 ? a.c.x + dx : a.c.x - dx;
    }
    if (x > q.x) inside = !inside;
  }
  return inside;
}

void Checker::sweep() {
  struct Event {
    double x, y;
    int piece;
    int type;  // 0 insert, 1 remove
  };
  std::vector<Event> events;
  events.reserve(2 * pieces_.size());
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    Vec2 l = pieces_[i].left(), r = pieces_[i].right();
    events.push_back({l.x, l.y, static_cast<int>(i), 0});
    events.push_back({r.x, r.y, static_cast<int>(i), 1});
  }
  std::sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    if (a.type != b.type) return a.type < b.type;
    return a.piece < b.piece;
  });

  SweepState at;
  std::pmr::unsynchronized_pool_resource pool;
  Status status(Order{&arcs_, &at}, &pool);
  std::vector<Status::iterator> where(pieces_.size(), status.end());
  std::vector<char> seen(face_.loops.size(), 0);
  for (const Event& ev : events) {
    at.x = ev.x;
    at.y = ev.y;
    if (ev.type == 0) {
      const Piece& p = pieces_[ev.piece];
      const Key key{p.left(), p.right(), ev.piece, p.arc, p.upper};
      // The loop neighbour sharing the left end point is, in a valid face, right next to the new
      // piece: when it is in the tree, it is a hint that makes the insertion O(1).
      const int m = loop_pieces_[p.loop];
      const int shared = key.l == p.p0 ? (p.seq == 0 ? ev.piece + m - 1 : ev.piece - 1)
                                       : (p.seq == m - 1 ? ev.piece - (m - 1) : ev.piece + 1);
      Status::iterator it;
      if (m > 1 && where[shared] != status.end()) {
        auto hint = where[shared];
        it = status.key_comp()(key, *hint) ? status.insert(hint, key) : status.insert(std::next(hint), key);
      } else {
        it = status.insert(key).first;
      }
      where[ev.piece] = it;
      if (it != status.begin()) test_pair(std::prev(it)->piece, ev.piece);
      if (std::next(it) != status.end()) test_pair(ev.piece, std::next(it)->piece);
      if (!seen[p.loop]) {
        seen[p.loop] = 1;
        if (p.loop > 0) classify_hole(ev.piece, it, status);
      }
    } else {
      auto it = where[ev.piece];
      auto next = std::next(it);
      bool has_prev = it != status.begin();
      int prev = has_prev ? std::prev(it)->piece : -1;
      status.erase(it);
      where[ev.piece] = status.end();
      if (has_prev && next != status.end()) test_pair(prev, next->piece);
    }
  }
}

// Piece end points closer than the tolerance that the sweep never held side by side (two
// corners kissing across a gap narrower than the tolerance).
void Checker::check_close_nodes() {
  if (!(tol_ > 0) || diag_ / tol_ > 1e15) return;
  struct Node {
    std::int64_t kx, ky;
    int piece;
  };
  std::vector<Node> nodes;
  nodes.reserve(pieces_.size());
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    Vec2 p = pieces_[i].p0;
    nodes.push_back({static_cast<std::int64_t>(std::floor(p.x / tol_)), static_cast<std::int64_t>(std::floor(p.y / tol_)),
                     static_cast<int>(i)});
  }
  auto key_less = [](const Node& a, const Node& b) { return a.kx != b.kx ? a.kx < b.kx : a.ky < b.ky; };
  std::sort(nodes.begin(), nodes.end(), key_less);
  auto check = [&](const Node& n, const Node& m) {
    const Piece& a = pieces_[n.piece];
    const Piece& b = pieces_[m.piece];
    if (dist(a.p0, b.p0) > tol_) return;
    if (a.loop == b.loop) {
      int count = loop_pieces_[a.loop];
      int d = std::abs(a.seq - b.seq);
      if (d <= 1 || d == count - 1) return;
    }
    report_pair(a, b, a.p0);
  };
  // Cells (kx, ky) and (kx, ky + 1) follow in the sorted order; cells (kx + 1, ky - 1..ky + 1)
  // are found by a second cursor that only moves forward.
  std::size_t cursor = 0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    for (std::size_t j = i + 1; j < nodes.size() && nodes[j].kx == n.kx && nodes[j].ky <= n.ky + 1; ++j)
      check(n, nodes[j]);
    Node from{n.kx + 1, n.ky - 1, 0};
    while (cursor < nodes.size() && key_less(nodes[cursor], from)) ++cursor;
    for (std::size_t j = cursor; j < nodes.size() && nodes[j].kx == n.kx + 1 && nodes[j].ky <= n.ky + 1; ++j)
      check(n, nodes[j]);
  }
}

void Checker::run() {
  check_entities();
  check_areas();
  build_pieces();
  sweep();
  check_close_nodes();
  if (zero_area_loop_ >= 0) fail("loop " + std::to_string(zero_area_loop_) + " has zero area");
  if (!containment_error_.empty()) fail(containment_error_);
}

}  // namespace

void validate_face(const Face& face, const FaceValidationOptions& options) {
  Checker(face, options).run();
}

}  // namespace medmesh
