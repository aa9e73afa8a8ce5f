// Coplanar cut merging (see coplanar_cuts.hpp).
#include "subdivide/coplanar_cuts.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/linestring.hpp>
#include <boost/geometry/geometries/multi_linestring.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>

#include "core/errors.hpp"

namespace medmesh::subdivide {
namespace {

namespace bg = boost::geometry;
using P2 = bg::model::d2::point_xy<double>;
using Poly = bg::model::polygon<P2>;
using Multi = bg::model::multi_polygon<Poly>;

struct Rect {
  std::size_t cut = 0;  // index into the input
  Vec3 n;               // unit normal, sign fixed so that parallel planes share it
  double offset = 0;    // dot(n, x) on the plane
  Vec3 corner[4];
};

// The sign of a normal made unique: its largest component positive.
Vec3 canonical(Vec3 n) {
  const double ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  const double big = ax >= ay && ax >= az ? n.x : (ay >= az ? n.y : n.z);
  return big < 0 ? -n : n;
}

// The rectangle seen along n (in the frame of n).
Poly project(const Rect& r, const Vec3& n) {
  const auto [u, v] = plane_axes(n);
  Poly p;
  for (const Vec3& c : r.corner) p.outer().push_back(P2(dot(c, u), dot(c, v)));
  p.outer().push_back(p.outer().front());
  bg::correct(p);
  return p;
}

bool parallel(const Rect& a, const Rect& b, double tol) { return 1 - dot(a.n, b.n) <= tol; }

// Overlap with an area above min_area, or with touch_length > 0 contact along a side of at least
// that length too (two rectangles meeting only at a corner would make a pinched union).
bool overlap(const Poly& a, const Poly& b, double min_area, double touch_length = 0) {
  Multi both;
  bg::intersection(a, b, both);
  if (bg::area(both) > min_area) return true;
  if (!(touch_length > 0)) return false;
  bg::model::linestring<P2> ring(a.outer().begin(), a.outer().end());
  bg::model::multi_linestring<bg::model::linestring<P2>> shared;
  bg::intersection(ring, b, shared);
  return bg::length(shared) >= touch_length;
}

}  // namespace

CoplanarCutResult merge_coplanar_cuts(const std::vector<PlannedCut>& cuts, const std::function<bool(const Vec3&)>& inside,
                                      const CoplanarCutOptions& options) {
  if (!(options.distance_tolerance > 0)) throw InvalidArgument("merge_coplanar_cuts: distance_tolerance must be > 0");
  CoplanarCutResult out;
  std::vector<Rect> rects;
  for (std::size_t i = 0; i < cuts.size(); ++i) {
    const CutSheet& c = cuts[i].sheet;
    if (!c.straight || c.section || !c.cap_curves.empty() || c.directrix.size() < 2) continue;
    const Vec3 p0 = c.directrix.front(), p1 = c.directrix.back();
    const Vec3 n = cross(p1 - p0, c.extrusion);
    if (!(norm(n) > 0)) continue;
    Rect r;
    r.cut = i;
    r.n = canonical(normalized(n));
    r.offset = dot(r.n, p0);
    r.corner[0] = p0, r.corner[1] = p1, r.corner[2] = p1 + c.extrusion, r.corner[3] = p0 + c.extrusion;
    rects.push_back(r);
  }
  // Snapping, thickest regions first: a cut moves onto the nearest parallel plane already placed
  // that overlaps it and lies within the larger radius (the placed one's).
  std::vector<std::size_t> order(rects.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return cuts[rects[a].cut].radius > cuts[rects[b].cut].radius; });
  if (options.snap) {
    std::vector<std::size_t> placed;
    for (std::size_t k : order) {
      Rect& r = rects[k];
      const double rr = cuts[r.cut].radius;
      const Poly mine = project(r, r.n);
      const double area = bg::area(mine);
      std::size_t best = rects.size();
      double best_d = INFINITY;
      for (std::size_t p : placed) {
        const Rect& q = rects[p];
        if (!parallel(r, q, options.parallel_tolerance)) continue;
        const double d = std::fabs(q.offset - r.offset);
        if (d <= options.distance_tolerance || d > std::max(rr, cuts[q.cut].radius) || d >= best_d) continue;
        if (!overlap(mine, project(q, r.n), 1e-6 * area)) continue;
        best = p, best_d = d;
      }
      if (best < rects.size()) {
        const Vec3 shift = r.n * (rects[best].offset - r.offset);
        const Vec3 centre = (r.corner[0] + r.corner[2]) * 0.5 + shift;
        if (inside(centre)) {
          for (Vec3& c : r.corner) c = c + shift;
          r.offset = rects[best].offset;
          ++out.snapped;
        }
      }
      placed.push_back(k);
    }
  }
  // Groups of cuts in one plane that touch or overlap (union-find over pairs).
  std::vector<std::size_t> root(rects.size());
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](std::size_t a) {
    while (root[a] != a) a = root[a] = root[root[a]];
    return a;
  };
  for (std::size_t a = 0; a < rects.size(); ++a)
    for (std::size_t b = a + 1; b < rects.size(); ++b) {
      if (!parallel(rects[a], rects[b], options.parallel_tolerance) ||
          std::fabs(rects[a].offset - rects[b].offset) > options.distance_tolerance)
        continue;
      const Poly pa = project(rects[a], rects[a].n), pb = project(rects[b], rects[a].n);
      const double scale = std::sqrt(std::min(bg::area(pa), bg::area(pb)));
      if (overlap(pa, pb, 1e-9 * scale * scale, 1e-6 * scale)) root[find(b)] = find(a);
    }
  std::vector<std::vector<std::size_t>> groups(rects.size());
  for (std::size_t a = 0; a < rects.size(); ++a) groups[find(a)].push_back(a);
  // Each cut's replacement: itself (possibly moved), a merged section, or nothing (merged away).
  std::vector<int> state(cuts.size(), 0);  // 0 unchanged, 1 moved, 2 first of a merged group, 3 merged away
  std::vector<CutSheet> replacement(cuts.size());
  for (const Rect& r : rects) {
    const CutSheet& c = cuts[r.cut].sheet;
    const Vec3 shift = r.corner[0] - c.directrix.front();
    if (norm(shift) > 0) {
      CutSheet m = c;
      for (Vec3& p : m.directrix) p = p + shift;
      replacement[r.cut] = std::move(m);
      state[r.cut] = 1;
    }
  }
  for (const auto& g : groups) {
    if (g.size() < 2) continue;
    const Vec3 n = rects[g.front()].n;
    const double offset = rects[g.front()].offset;
    Multi u;
    for (std::size_t a : g) {
      Multi next;
      bg::union_(u, project(rects[a], n), next);
      u = std::move(next);
    }
    // Several pieces or a pinch: no one section polygon; left as they are. Holes (the feet cuts of
    // a box's four walls: a ring) are cut out of the section.
    if (u.size() != 1 || !bg::is_valid(u.front())) continue;
    // Boost.Geometry may round the union's corners (its robustness rescaling, ~1e-8 relative): each
    // corner is put back on the exact point it stands for, a rectangle's corner or the crossing of
    // two rectangles' sides.
    std::vector<P2> exact;
    std::vector<std::array<P2, 4>> sides;
    double extent = 0;
    for (std::size_t a : g) {
      const Poly q = project(rects[a], n);
      std::array<P2, 4> c{q.outer()[0], q.outer()[1], q.outer()[2], q.outer()[3]};
      for (const P2& p : c) exact.push_back(p), extent = std::max({extent, std::fabs(p.x()), std::fabs(p.y())});
      sides.push_back(c);
    }
    for (std::size_t a = 0; a < sides.size(); ++a)
      for (std::size_t b = a + 1; b < sides.size(); ++b)
        for (int i = 0; i < 4; ++i)
          for (int j = 0; j < 4; ++j) {
            const P2 &p = sides[a][i], &p2 = sides[a][(i + 1) % 4], &q = sides[b][j], &q2 = sides[b][(j + 1) % 4];
            const double rx = p2.x() - p.x(), ry = p2.y() - p.y(), sx = q2.x() - q.x(), sy = q2.y() - q.y();
            const double den = rx * sy - ry * sx;
            if (std::fabs(den) <= 1e-12 * std::hypot(rx, ry) * std::hypot(sx, sy)) continue;
            const double t = ((q.x() - p.x()) * sy - (q.y() - p.y()) * sx) / den;
            if (t >= -1e-9 && t <= 1 + 1e-9) exact.push_back(P2(p.x() + t * rx, p.y() + t * ry));
          }
    Poly& shape = u.front();
    auto snap = [&](auto& points) {
      for (P2& c : points) {
        const P2* best = nullptr;
        double bd = 1e-6 * std::max(extent, 1.0);
        for (const P2& e : exact)
          if (const double d = std::hypot(e.x() - c.x(), e.y() - c.y()); d <= bd) bd = d, best = &e;
        if (best) c = *best;
      }
    };
    snap(shape.outer());
    for (auto& inner : shape.inners()) snap(inner);
    const auto [eu, ev] = plane_axes(n);
    auto to_3d = [&, eu = eu, ev = ev](const auto& closed) {
      std::vector<Vec3> ring;
      const std::size_t m = closed.size() - 1;  // closed ring: last point repeats the first
      for (std::size_t i = 0; i < m; ++i) {
        // Drop points in line with their neighbours (the rectangles' edges meeting end to end).
        const P2 &a = closed[(i + m - 1) % m], &b = closed[i], &c = closed[(i + 1) % m];
        const double cr = (b.x() - a.x()) * (c.y() - b.y()) - (b.y() - a.y()) * (c.x() - b.x());
        const double scale = std::hypot(b.x() - a.x(), b.y() - a.y()) * std::hypot(c.x() - b.x(), c.y() - b.y());
        if (std::fabs(cr) <= 1e-9 * scale) continue;
        ring.push_back(eu * b.x() + ev * b.y() + n * offset);
      }
      return ring;
    };
    std::vector<Vec3> ring = to_3d(shape.outer());
    if (ring.size() < 3) continue;
    std::vector<std::vector<Vec3>> holes;
    bool holes_ok = true;
    for (const auto& inner : shape.inners()) {
      holes.push_back(to_3d(inner));
      holes_ok = holes_ok && holes.back().size() >= 3;
    }
    if (!holes_ok) continue;
    std::vector<std::size_t> members;
    for (std::size_t a : g) members.push_back(rects[a].cut);
    std::sort(members.begin(), members.end());
    CutSheet sec;
    sec.section = true;
    sec.directrix = std::move(ring);
    sec.holes = std::move(holes);
    replacement[members.front()] = std::move(sec);
    state[members.front()] = 2;
    for (std::size_t k = 1; k < members.size(); ++k) state[members[k]] = 3;
    out.merged += static_cast<int>(members.size());
    ++out.sections;
  }
  std::vector<std::vector<std::size_t>> group_of(cuts.size());
  for (const auto& g : groups)
    for (std::size_t a : g)
      for (std::size_t b : g) group_of[rects[a].cut].push_back(rects[b].cut);
  for (std::size_t i = 0; i < cuts.size(); ++i) {
    if (state[i] == 3) continue;
    out.cuts.push_back(state[i] == 0 ? cuts[i].sheet : std::move(replacement[i]));
    std::vector<std::size_t> m{i};
    if (state[i] == 2) {
      m = group_of[i];
      std::sort(m.begin(), m.end());
    }
    out.members.push_back(std::move(m));
  }
  return out;
}

}  // namespace medmesh::subdivide
