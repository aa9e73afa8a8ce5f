// Medial decomposition of a solid into kernels (see solid_decomposition.hpp).
#include "subdivide/solid_decomposition.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>

#include "core/errors.hpp"
#include "core/temp_files.hpp"
#include "geometry/point_grid.hpp"
#include "geometry/triangle_bvh.hpp"
#include "io/solid_reader.hpp"
#include "medial/medial_surface_3d.hpp"
#include "subdivide/coplanar_cuts.hpp"
#include "subdivide/occ_cuts.hpp"
#include "subdivide/seam_split.hpp"
#include "subdivide/sweep_recognition.hpp"
#include "toolkit/toolkit.hpp"

namespace medmesh::subdivide {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Generalised winding number of the closed boundary triangulation at p (van Oosterom &
// Strackee's solid angle per triangle): ~1 inside, ~0 outside, robust near the surface.
bool inside_solid(const Solid& s, const Vec3& p) {
  double sum = 0;
  const auto& N = s.boundary.nodes;
  for (const auto& t : s.boundary.triangles) {
    const Vec3 a = N[t[0]] - p, b = N[t[1]] - p, c = N[t[2]] - p;
    const double la = norm(a), lb = norm(b), lc = norm(c);
    const double num = dot(a, cross(b, c));
    const double den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
    sum += 2 * std::atan2(num, den);
  }
  return sum / (4 * kPi) > 0.5;
}

struct Plane {
  Vec3 n;         // outward unit normal of the object face
  double offset;  // dot(n, x) on the face
};

// One cut-out region under construction.
struct Region {
  ExtrudedRegion info;
  Plane a{}, b{};
  std::set<int> faces;
  // Coaxial regions: the axis (point, direction), the two radii and the axial range both span.
  Vec3 axis_c, axis_d;
  double r_in = 0, r_out = 0, t0 = 0, t1 = 0;
};

}  // namespace

double sheet_taper(const MedialFace& f) {
  // Each node stands for a third of its triangles' area: a sheet's rims, where the radius leaves
  // the wall's, keep more nodes per area than its middle (coarsening collapses fewer edges there),
  // so counting nodes alone over-weights them, and by how much depends on the triangulation.
  const std::size_t n = f.points.size();
  if (n == 0) return 0;
  std::vector<double> w(n, 0);
  for (const auto& t : f.triangles) {
    const double a = norm(cross(f.points[t[1]].p - f.points[t[0]].p, f.points[t[2]].p - f.points[t[0]].p)) / 6;
    for (int v : t) w[static_cast<std::size_t>(v)] += a;
  }
  std::vector<std::pair<double, double>> rw;  // (radius, weight)
  double total = 0;
  for (std::size_t v = 0; v < n; ++v) rw.push_back({f.points[v].r, w[v]}), total += w[v];
  std::sort(rw.begin(), rw.end());
  if (!(total > 0)) return 0;
  auto at = [&](double q) {  // the radius below which the share q of the area lies
    double sum = 0;
    for (const auto& [r, wt] : rw)
      if ((sum += wt) >= q * total) return r;
    return rw.back().first;
  };
  const double lo = at(0.05), hi = at(0.95);
  return hi > 0 ? lo / hi : 0;
}

namespace {

bool is_face_pair(const std::vector<ObjectRef>& d) {
  return d.size() == 2 && d[0].kind == EntityKind::Face && d[1].kind == EntityKind::Face && d[0].id != d[1].id;
}

// The centre of the circle through `pts` (in the plane normal to `n`), if every point lies on it
// within rel_tol of its radius (Kasa's algebraic least-squares fit; at least 5 points).
bool fit_circle(const std::vector<Vec3>& pts, Vec3 n, double rel_tol, Vec3& centre) {
  if (pts.size() < 5) return false;
  const auto [u, v] = plane_axes(n);
  const Vec3 o = pts.front();
  // Minimise sum (x^2 + y^2 + D x + E y + F)^2: normal equations of the 3 unknowns.
  double A[3][4] = {};
  for (const Vec3& p : pts) {
    const double x = dot(p - o, u), y = dot(p - o, v), row[3] = {x, y, 1}, rhs = -(x * x + y * y);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) A[i][j] += row[i] * row[j];
      A[i][3] += row[i] * rhs;
    }
  }
  for (int i = 0; i < 3; ++i) {  // Gauss-Jordan with partial pivoting
    int piv = i;
    for (int k = i + 1; k < 3; ++k)
      if (std::fabs(A[k][i]) > std::fabs(A[piv][i])) piv = k;
    if (std::fabs(A[piv][i]) < 1e-300) return false;
    for (int j = 0; j < 4; ++j) std::swap(A[i][j], A[piv][j]);
    for (int k = 0; k < 3; ++k) {
      if (k == i) continue;
      const double f = A[k][i] / A[i][i];
      for (int j = i; j < 4; ++j) A[k][j] -= f * A[i][j];
    }
  }
  const double D = A[0][3] / A[0][0], E = A[1][3] / A[1][1], F = A[2][3] / A[2][2];
  const double cx = -D / 2, cy = -E / 2, r2 = cx * cx + cy * cy - F;
  if (!(r2 > 0)) return false;
  const double r = std::sqrt(r2);
  const Vec3 c = o + u * cx + v * cy;
  for (const Vec3& p : pts) {
    const Vec3 d = p - c;
    if (std::fabs(norm(d - n * dot(d, n)) - r) > rel_tol * r || std::fabs(dot(d, n)) > rel_tol * r) return false;
  }
  centre = c;
  return true;
}

/// A cylindrical face that is a full ring: axis point `c` and unit direction `d`, its radius, and
/// the range [t0, t1] of dot(x - c, d) it spans, bounded by circles across the axis at t0 and t1
/// (its other edges only seams).
struct RingFit {
  bool ok = false;
  Vec3 c, d;
  double radius = 0, t0 = 0, t1 = 0;
};

/// Fits the ring of object face `face_id` from its boundary-mesh nodes `pts` (boundary_nodes_by_face) and their
/// exact normals (normal to the axis on a cylinder); ok false for a face that is not such a ring.
RingFit fit_ring(const Solid& s, int face_id, const std::vector<Vec3>& pts) {
  RingFit out;
  const int fi = s.face_index(face_id);
  if (fi < 0 || s.faces[fi].kind != SurfaceKind::Cylinder) return out;
  if (pts.size() < 8) return out;
  const double diag = s.diagonal(), tol = 1e-6 * diag;
  // The axis: across two normals as far apart as can be; every normal across it.
  std::vector<Vec3> nrm;
  const std::size_t stride = std::max<std::size_t>(1, pts.size() / 64);
  for (std::size_t k = 0; k < pts.size(); k += stride) nrm.push_back(normalized(s.geometry->closest_point(face_id, pts[k]).normal));
  Vec3 d;
  double best = 0;
  for (const Vec3& n : nrm)
    if (norm(cross(nrm.front(), n)) > best) best = norm(cross(nrm.front(), n)), d = cross(nrm.front(), n);
  if (best < 0.1) return out;
  d = normalized(d);
  for (const Vec3& n : nrm)
    if (std::fabs(dot(n, d)) > 1e-6) return out;
  // One direction for either sense (the same axis from both faces of a region).
  const double big = std::fabs(d.x) >= std::fabs(d.y) && std::fabs(d.x) >= std::fabs(d.z) ? d.x : (std::fabs(d.y) >= std::fabs(d.z) ? d.y : d.z);
  if (big < 0) d = d * -1.0;
  std::vector<Vec3> flat;
  for (const Vec3& p : pts) flat.push_back(p - d * dot(p, d));
  Vec3 c;
  if (!fit_circle(flat, d, 1e-6, c)) return out;
  double r = 0, t0 = INFINITY, t1 = -INFINITY;
  std::vector<double> angle;
  const Vec3 u = normalized(flat.front() - c), v = cross(d, u);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    r += dist(flat[k], c);
    const double t = dot(pts[k] - c, d);
    t0 = std::min(t0, t), t1 = std::max(t1, t);
    angle.push_back(std::atan2(dot(flat[k] - c, v), dot(flat[k] - c, u)));
  }
  r /= static_cast<double>(pts.size());
  // All round: no gap of a sixth of a turn between the nodes' angles.
  std::sort(angle.begin(), angle.end());
  double gap = angle.front() + 2 * kPi - angle.back();
  for (std::size_t k = 1; k < angle.size(); ++k) gap = std::max(gap, angle[k] - angle[k - 1]);
  if (gap > kPi / 3) return out;
  // Its edges: circles at t0 or t1, or seams.
  for (int eid : s.faces[fi].edges) {
    const int ei = s.edge_index(eid);
    if (ei < 0) return out;
    const SolidEdge& e = s.edges[ei];
    if (e.faces.size() == 2 && e.faces[0] == e.faces[1]) continue;  // a seam
    bool at0 = true, at1 = true;
    for (const Vec3& p : e.polyline) {
      const double t = dot(p - c, d);
      at0 = at0 && std::fabs(t - t0) <= 1e3 * tol;
      at1 = at1 && std::fabs(t - t1) <= 1e3 * tol;
    }
    if (!at0 && !at1) return out;
  }
  out.ok = true;
  out.c = c, out.d = d, out.radius = r, out.t0 = t0, out.t1 = t1;
  return out;
}

/// Whether rings a and b share their axis (within 1e-6 of the diagonal).
bool coaxial(const RingFit& a, const RingFit& b, double diag) {
  if (!a.ok || !b.ok || norm(cross(a.d, b.d)) > 1e-6) return false;
  const Vec3 w = b.c - a.c;
  return norm(w - a.d * dot(w, a.d)) <= 1e-6 * diag;
}

class Decomposer {
 public:
  Decomposer(const Solid& s, const MedialObject& mo, const DecompositionOptions& o, DecompositionReport& r)
      : s_(s), mo_(mo), o_(o), r_(r) {
    diag_ = s.diagonal();
  }

  /// The planned cuts. `unmerged`, if given, gets for each of them the cuts it was merged from
  /// (coplanar_cuts.hpp; empty for a cut that was not merged).
  std::vector<CutSheet> plan(std::vector<std::vector<CutSheet>>* unmerged = nullptr) {
    find_regions();
    std::vector<CutSheet> cuts;
    std::vector<double> radius;  // of each cut's region
    for (Region& reg : regions_) {
      if (reg.info.thin && reg.info.planar_parallel) plan_region(reg, cuts);
      if (reg.info.thin && reg.info.coaxial) plan_coaxial(reg, cuts);
      radius.resize(cuts.size(), 0.5 * reg.info.thickness);
      r_.regions.push_back(reg.info);
    }
    if (!o_.merge_coplanar_cuts || cuts.size() < 2) return cuts;
    // Cuts of different regions in one plane (the feet of crossing ribs) become one face.
    std::vector<PlannedCut> planned;
    for (std::size_t i = 0; i < cuts.size(); ++i) planned.push_back({cuts[i], radius[i]});
    CoplanarCutOptions co;
    co.distance_tolerance = 1e-6 * diag_;
    CoplanarCutResult merged = merge_coplanar_cuts(planned, [&](const Vec3& p) { return inside_solid(s_, p); }, co);
    if (unmerged)
      for (const auto& m : merged.members) {
        unmerged->emplace_back();
        if (m.size() > 1)
          for (std::size_t i : m) unmerged->back().push_back(cuts[i]);
      }
    r_.snapped_cuts = merged.snapped;
    r_.merged_cuts = merged.merged;
    if (merged.sections > 0)
      r_.notes.push_back(std::to_string(merged.merged) + " coplanar cuts merged into " + std::to_string(merged.sections) +
                         " section" + (merged.sections == 1 ? "" : "s") +
                         (merged.snapped > 0 ? " (" + std::to_string(merged.snapped) + " moved onto a parallel cut's plane)" : ""));
    return merged.cuts;
  }

 private:
  Plane plane_of(int face, const Vec3& near) const {
    SurfacePoint sp = s_.geometry->closest_point(face, near);
    Plane p;
    p.n = normalized(sp.normal);
    p.offset = dot(p.n, sp.point);
    return p;
  }

  void find_regions() {
    std::map<std::pair<int, int>, int> index;
    for (std::size_t f = 0; f < mo_.faces.size(); ++f) {
      const MedialFace& mf = mo_.faces[f];
      std::vector<ObjectRef> d = toolkit::defining_entities(mo_, {EntityKind::Face, static_cast<int>(f)});
      if (!is_face_pair(d) || mf.points.empty() || mf.triangles.empty()) continue;
      ++r_.candidate_faces;
      if (!mf.primary) continue;  // a flap: the faces meet at a convex edge, no extruded region
      auto key = std::minmax(d[0].id, d[1].id);
      auto [it, fresh] = index.try_emplace({key.first, key.second}, static_cast<int>(regions_.size()));
      if (fresh) {
        Region reg;
        reg.info.face_a = key.first;
        reg.info.face_b = key.second;
        regions_.push_back(std::move(reg));
      }
      Region& reg = regions_[it->second];
      reg.info.medial_faces.push_back(static_cast<int>(f));
      reg.faces.insert(static_cast<int>(f));
    }
    for (Region& reg : regions_) {
      // Aspect and taper of the region's largest medial face (small pieces beside it are noise).
      double best_area = -1;
      for (int f : reg.info.medial_faces) {
        const double area = toolkit::face_area(mo_, f);
        if (area > best_area) {
          best_area = area;
          reg.info.aspect_ratio = toolkit::face_aspect_ratio(mo_, f);
          reg.info.taper = sheet_taper(mo_.faces[f]);
        }
      }
      reg.info.thin = reg.info.taper >= o_.min_taper && (o_.thin_ratio <= 0 || reg.info.aspect_ratio < o_.thin_ratio);
      if (!reg.info.thin) {
        reg.info.note = reg.info.taper < o_.min_taper ? "tapered" : "not thin";
        continue;
      }
      const int fa = s_.face_index(reg.info.face_a), fb = s_.face_index(reg.info.face_b);
      const Vec3 near = mo_.faces[reg.info.medial_faces.front()].points.front().p;
      if (fa >= 0 && fb >= 0 && s_.faces[fa].kind == SurfaceKind::Cylinder && s_.faces[fb].kind == SurfaceKind::Cylinder) {
        classify_coaxial(reg);
        continue;
      }
      if (fa < 0 || fb < 0 || s_.faces[fa].kind != SurfaceKind::Plane || s_.faces[fb].kind != SurfaceKind::Plane) {
        reg.info.note = "defining faces not planar: not cut";
        continue;
      }
      reg.a = plane_of(reg.info.face_a, near);
      reg.b = plane_of(reg.info.face_b, near);
      if (dot(reg.a.n, reg.b.n) > -std::cos(o_.parallel_tolerance)) {
        reg.info.note = "defining faces not parallel: not cut";
        continue;
      }
      reg.info.planar_parallel = true;
      reg.info.thickness = std::abs(reg.a.offset + reg.b.offset);  // n_b = -n_a
    }
  }

  // A region between two cylinders: coaxial full rings over a common axial range longer than
  // twice the wall (else a ring too short to sweep), or a note why it is not cut.
  void classify_coaxial(Region& reg) const {
    auto nodes = boundary_nodes_by_face(s_, {reg.info.face_a, reg.info.face_b});  // a face without triangles: none, no fit
    const RingFit a = fit_ring(s_, reg.info.face_a, nodes[reg.info.face_a]), b = fit_ring(s_, reg.info.face_b, nodes[reg.info.face_b]);
    if (!a.ok || !b.ok) {
      reg.info.note = "cylinders not full rings bounded by circles across the axis: not cut";
      return;
    }
    if (!coaxial(a, b, diag_)) {
      reg.info.note = "cylinders not coaxial: not cut";
      return;
    }
    const double shift = dot(b.c - a.c, a.d);  // b's axial range in a's coordinate
    const double t0 = std::max(a.t0, b.t0 + shift), t1 = std::min(a.t1, b.t1 + shift);
    const double wall = std::fabs(a.radius - b.radius);
    if (!(t1 - t0 > 2 * wall) || !(wall > 1e-6 * diag_)) {
      reg.info.note = "coaxial cylinders overlap along less than twice the wall: not cut";
      return;
    }
    reg.info.coaxial = true;
    reg.info.thickness = wall;
    reg.axis_c = a.c, reg.axis_d = a.d;
    reg.r_in = std::min(a.radius, b.radius), reg.r_out = std::max(a.radius, b.radius);
    reg.t0 = t0, reg.t1 = t1;
  }

  // The cuts of a coaxial region: at each end of its axial range where the solid goes on (a
  // junction: material just beyond the end, all round), the section across the axis one radius
  // inside the end, if that plane meets only the ring there (nothing inside the inner cylinder,
  // nothing just outside the outer one). Ends at the solid's boundary get no cut.
  void plan_coaxial(Region& reg, std::vector<CutSheet>& cuts) {
    const double wall = reg.info.thickness, r = 0.5 * wall, mid_r = 0.5 * (reg.r_in + reg.r_out);
    const Vec3 c = reg.axis_c, d = reg.axis_d;
    const auto [u, v] = plane_axes(d);
    auto at = [&](double rho, double phi, double t) { return c + d * t + (u * std::cos(phi) + v * std::sin(phi)) * rho; };
    constexpr int kRound = 8;
    for (int end = 0; end < 2; ++end) {
      const double t_end = end == 0 ? reg.t0 : reg.t1, inward = end == 0 ? 1 : -1;
      int beyond = 0;
      for (int k = 0; k < kRound; ++k) beyond += inside_solid(s_, at(mid_r, 2 * kPi * k / kRound, t_end - inward * 0.25 * r)) ? 1 : 0;
      if (beyond == 0) {
        ++reg.info.end_edges;
        continue;
      }
      if (beyond < kRound) {
        r_.notes.push_back("coaxial region of faces " + std::to_string(reg.info.face_a) + " and " + std::to_string(reg.info.face_b) +
                           ": a junction at only part of an end, not cut there");
        continue;
      }
      ++reg.info.junction_edges;
      const double t_cut = t_end + inward * r;
      // The plane must cross the ring alone: no material inside the inner cylinder nor within
      // half a wall outside the outer one (the section would cut into it).
      const double outer = reg.r_out + r;
      bool alone = true;
      for (int k = 0; k < 12 && alone; ++k) {
        const double phi = 2 * kPi * (k + 0.5) / 12;
        alone = !inside_solid(s_, at(reg.r_out + 0.5 * r, phi, t_cut));
        for (double f : {0.0, 0.35, 0.7, 0.95})
          if (alone && (f > 0 || k == 0)) alone = !inside_solid(s_, at(f * (reg.r_in - 0.25 * r), phi, t_cut));
      }
      if (!alone) {
        r_.notes.push_back("coaxial region of faces " + std::to_string(reg.info.face_a) + " and " + std::to_string(reg.info.face_b) +
                           ": its cut plane meets other material, not cut");
        continue;
      }
      CutSheet cut;
      cut.section = true;
      constexpr int kSides = 64;  // a polygon round the outer cylinder, within `outer`
      const double R = outer / std::cos(kPi / kSides);
      for (int k = 0; k < kSides; ++k) cut.directrix.push_back(at(R, 2 * kPi * k / kSides, t_cut));
      cuts.push_back(cut);
      ++reg.info.cuts;
    }
  }

  // Extends `end` along `dir` (in the mid-plane) until it is out of the solid, plus a margin.
  // Returns false if it never leaves within the diagonal.
  bool extend_out(Vec3& end, const Vec3& dir, double step) const {
    if (!inside_solid(s_, end)) return true;
    for (double t = step; t <= diag_ + step; t += step) {
      const Vec3 p = end + dir * t;
      if (!inside_solid(s_, p)) {
        end = end + dir * (t + step);
        return true;
      }
    }
    return false;
  }

  // The rim of a region: the boundary loops of the union of its medial faces' triangulations
  // (they follow the bounding medial edges, and exist where the medial edges were not found).
  struct Rim {
    std::vector<Vec3> p;
    std::vector<char> vertex;  // p[i] is a vertex of the faces' edge polylines (on the exact curve)
    bool closed = false;
    bool hole = false;         // an inner ring of the overlap (the region lies outside it)
  };
  // A closed rim moved by `by` into the region: Boost.Geometry's buffer of the ring (mitred
  // corners), which does not fold at concave corners as moving each point would. Points on the
  // mid-plane; empty if the buffer fails or vanishes.
  std::vector<Vec3> offset_ring(const std::vector<Vec3>& ring, const Vec3& n, double mid, double by, bool hole) const {
    namespace bg = boost::geometry;
    using P2 = bg::model::d2::point_xy<double>;
    using Poly = bg::model::polygon<P2>;
    const auto [u, v] = plane_axes(n);
    Poly poly;
    for (const Vec3& p : ring) poly.outer().push_back(P2(dot(p, u), dot(p, v)));
    poly.outer().push_back(poly.outer().front());
    bg::correct(poly);
    bg::model::multi_polygon<Poly> out;
    bg::strategy::buffer::distance_symmetric<double> distance(hole ? by : -by);
    bg::strategy::buffer::side_straight side;
    bg::strategy::buffer::join_miter join;
    bg::strategy::buffer::end_flat end;
    bg::strategy::buffer::point_square point;
    bg::buffer(poly, out, distance, side, join, end, point);
    std::vector<Vec3> q;
    if (out.empty()) return q;
    std::size_t best = 0;
    for (std::size_t i = 1; i < out.size(); ++i)
      if (bg::area(out[i]) > bg::area(out[best])) best = i;
    const auto& r = out[best].outer();
    for (std::size_t i = 0; i + 1 < r.size(); ++i) q.push_back(u * r[i].x() + v * r[i].y() + n * mid);
    return q;
  }

  // The closed boundary loops of a planar face, from its edges' polylines.
  std::vector<std::vector<Vec3>> face_loops(int face_id) const {
    std::vector<std::vector<Vec3>> loops;
    const int fi = s_.face_index(face_id);
    if (fi < 0) return loops;
    std::vector<const SolidEdge*> edges;
    for (int e : s_.faces[fi].edges) {
      const int ei = s_.edge_index(e);
      if (ei >= 0 && s_.edges[ei].polyline.size() >= 2) edges.push_back(&s_.edges[ei]);
    }
    std::vector<char> used(edges.size(), 0);
    for (std::size_t k = 0; k < edges.size(); ++k) {
      if (used[k]) continue;
      used[k] = 1;
      std::vector<Vec3> loop = edges[k]->polyline;
      const int start = edges[k]->v0;
      int at = edges[k]->v1;
      while (at != start && at >= 0) {
        bool found = false;
        for (std::size_t j = 0; j < edges.size() && !found; ++j) {
          if (used[j]) continue;
          if (edges[j]->v0 == at || edges[j]->v1 == at) {
            used[j] = 1;
            found = true;
            std::vector<Vec3> pl = edges[j]->polyline;
            if (edges[j]->v0 != at) std::reverse(pl.begin(), pl.end());
            loop.insert(loop.end(), pl.begin() + 1, pl.end());
            at = edges[j]->v0 == at ? edges[j]->v1 : edges[j]->v0;
          }
        }
        if (!found) break;
      }
      if (loop.size() >= 3) loops.push_back(std::move(loop));
    }
    return loops;
  }

  // The rim of a region between two planar parallel faces: the boundary of the overlap of the two
  // faces seen along their normal. This is where the region's bounding medial edges lie at its
  // junctions (under the re-entrant edges where other material meets the faces); the medial face's
  // own triangulation is too ragged at its rim for cut curves.
  std::vector<Rim> rims(const Region& reg, double step) const {
    namespace bg = boost::geometry;
    using P2 = bg::model::d2::point_xy<double>;
    using Poly = bg::model::polygon<P2>;
    using Multi = bg::model::multi_polygon<Poly>;
    const Vec3 n = reg.a.n;
    const auto [u, v] = plane_axes(n);
    const double mid = 0.5 * (reg.a.offset - reg.b.offset);
    auto face_poly = [&](int face) {
      Multi out;
      std::vector<std::vector<Vec3>> loops = face_loops(face);
      if (loops.empty()) return out;
      std::vector<bg::model::ring<P2>> rings;
      std::vector<double> areas;
      for (const auto& l : loops) {
        bg::model::ring<P2> r;
        for (const Vec3& p : l) r.push_back(P2(dot(p, u), dot(p, v)));
        if (!(r.front().x() == r.back().x() && r.front().y() == r.back().y())) r.push_back(r.front());
        areas.push_back(std::abs(bg::area(r)));
        rings.push_back(std::move(r));
      }
      const std::size_t outer = std::max_element(areas.begin(), areas.end()) - areas.begin();
      Poly poly;
      poly.outer() = rings[outer];
      for (std::size_t i = 0; i < rings.size(); ++i)
        if (i != outer) poly.inners().push_back(rings[i]);
      bg::correct(poly);
      out.push_back(poly);
      return out;
    };
    Multi a = face_poly(reg.info.face_a), b = face_poly(reg.info.face_b), both;
    std::vector<Rim> out;
    if (a.empty() || b.empty()) return out;
    bg::intersection(a, b, both);
    auto add = [&](const bg::model::ring<P2>& ring, bool hole) {
      Rim r;
      r.closed = true;
      r.hole = hole;
      for (std::size_t i = 0; i + 1 < ring.size(); ++i) {
        const Vec3 p = u * ring[i].x() + v * ring[i].y() + n * mid;
        const Vec3 q = u * ring[i + 1].x() + v * ring[i + 1].y() + n * mid;
        const int k = std::max(1, static_cast<int>(std::ceil(dist(p, q) / step)));
        for (int j = 0; j < k; ++j) {
          r.p.push_back(p + (q - p) * (static_cast<double>(j) / k));
          r.vertex.push_back(j == 0);
        }
      }
      if (r.p.size() >= 3) out.push_back(std::move(r));
    };
    for (const Poly& p : both) {
      add(p.outer(), false);
      for (const auto& h : p.inners()) add(h, true);
    }
    return out;
  }

  // Douglas-Peucker split of a polyline into pieces within `tol`; returns the vertex indices.
  static void split(const std::vector<Vec3>& q, std::size_t a, std::size_t b, double tol, std::vector<std::size_t>& cut) {
    const Vec3 d = normalized(q[b] - q[a]);
    double worst = -1;
    std::size_t at = a;
    for (std::size_t i = a + 1; i < b; ++i) {
      const Vec3 v = q[i] - q[a];
      const double dev = norm(v - d * dot(v, d));
      if (dev > worst) worst = dev, at = i;
    }
    if (worst > tol) {
      split(q, a, at, tol, cut);
      cut.push_back(at);
      split(q, at, b, tol, cut);
    }
  }

  // Points where a polyline turns only because it is a chain of chords: the nodes inside the edge
  // polylines of curved edges (not their ends), for straight_pieces.
  struct ChordNodes {
    std::vector<Vec3> points;
    PointGrid grid;
    double tol;
    explicit ChordNodes(double t) : grid(t), tol(t) {}
    void add(const Vec3& p) {
      grid.add(p, static_cast<int>(points.size()));
      points.push_back(p);
    }
    bool contains(const Vec3& p) const {
      bool hit = false;
      grid.near(p, [&](int k) { hit = hit || dist(points[static_cast<std::size_t>(k)], p) <= tol; });
      return hit;
    }
  };

  // Straight pieces of the offset curve (index ranges), if it is a polygon of a few sides meeting
  // at real corners; empty if it is a curve. A corner at one of `chords` (a circle meshed at 8 per
  // circle is an octagon turning by 45 degrees there) is no real corner: the rim is then a curve,
  // as at finer meshes.
  static std::vector<std::pair<std::size_t, std::size_t>> straight_pieces(const std::vector<Vec3>& q, bool closed,
                                                                          double tol, const ChordNodes& chords) {
    std::vector<std::size_t> v{0};
    if (q.size() < 2) return {};
    std::vector<Vec3> w = q;
    if (closed) w.push_back(q.front());
    split(w, 0, w.size() - 1, tol, v);
    v.push_back(w.size() - 1);
    for (std::size_t i = closed ? 0 : 1; i + 1 < v.size(); ++i)
      if (chords.contains(w[v[i]])) return {};
    std::vector<std::pair<std::size_t, std::size_t>> pieces;
    for (std::size_t i = 0; i + 1 < v.size(); ++i) pieces.push_back({v[i], v[i + 1]});
    if (pieces.size() > 16) return {};
    auto dir = [&](const std::pair<std::size_t, std::size_t>& p) { return normalized(w[p.second] - w[p.first]); };
    const double corner = std::cos(25.0 * kPi / 180.0);
    for (std::size_t i = 0; i + 1 < pieces.size(); ++i)
      if (dot(dir(pieces[i]), dir(pieces[i + 1])) > corner) return {};  // a gentle turn: a curve
    if (closed && pieces.size() > 1 && dot(dir(pieces.back()), dir(pieces.front())) > corner) return {};
    if (closed && pieces.size() < 3) return {};
    return pieces;
  }

  void plan_region(Region& reg, std::vector<CutSheet>& cuts) {
    const double t = reg.info.thickness, r = 0.5 * t;  // the radius on a sheet between parallel planes
    const Vec3 n = reg.a.n;
    const double mid = 0.5 * (reg.a.offset - reg.b.offset);  // dot(n, x) on the mid-plane
    auto to_mid = [&](Vec3 p) { return p - n * (dot(n, p) - mid); };
    const double eps = std::max(o_.overshoot * t, 1e-6 * diag_);
    // The directrix lies on face b's plane, moved out by eps; the extrusion crosses to eps beyond a.
    auto to_b = [&](Vec3 p) { return p - reg.b.n * (dot(reg.b.n, p) - reg.b.offset) + reg.b.n * eps; };
    const Vec3 extrusion = -reg.b.n * (t + 2 * eps);
    const double step = std::clamp(0.25 * t, 1e-3 * diag_, 0.01 * diag_);
    const int before = static_cast<int>(cuts.size());
    // The nodes inside the edge polylines of the two faces that are not straight (on the
    // mid-plane, where the rim lies): straight_pieces takes no corner there.
    ChordNodes chords(1e-7 * diag_);
    for (int face : {reg.info.face_a, reg.info.face_b}) {
      const int fi = s_.face_index(face);
      if (fi < 0) continue;
      for (int e : s_.faces[static_cast<std::size_t>(fi)].edges) {
        const int ei = s_.edge_index(e);
        if (ei < 0) continue;
        const std::vector<Vec3>& pl = s_.edges[static_cast<std::size_t>(ei)].polyline;
        if (pl.size() < 3) continue;
        const bool closed = pl.front() == pl.back();
        const Vec3 d = closed ? Vec3{} : normalized(pl.back() - pl.front());
        for (std::size_t k = 1; k + 1 < pl.size(); ++k) {
          const Vec3 x = pl[k] - pl.front();
          if (closed || norm(x - d * dot(x, d)) > 1e-6 * diag_) chords.add(to_mid(pl[k]));
        }
      }
    }
    for (Rim& rim : rims(reg, step)) {
      std::vector<Vec3> P;
      for (const Vec3& p : rim.p) P.push_back(to_mid(p));
      double length = 0;
      for (std::size_t i = 1; i < P.size(); ++i) length += dist(P[i - 1], P[i]);
      if (P.size() < 3 || length < t) continue;  // a speck of the triangulation
      const std::size_t m = P.size();
      // Per node: the direction into the sheet, and whether the solid goes on beyond the rim
      // (a junction: cut) or ends there (the region ends at the solid's boundary: no cut).
      std::vector<Vec3> in(m);
      std::vector<char> junction(m);
      for (std::size_t i = 0; i < m; ++i) {
        const std::size_t a = rim.closed ? (i + m - 1) % m : (i == 0 ? 0 : i - 1);
        const std::size_t b = rim.closed ? (i + 1) % m : std::min(i + 1, m - 1);
        // The rims are oriented with the overlap on their right (Boost.Geometry's clockwise outer
        // rings, counter-clockwise holes, seen from +n).
        in[i] = normalized(cross(P[b] - P[a], n));
        // Just beyond the rim: material (a junction) or not (a wall or a hole: an end).
        junction[i] = inside_solid(s_, P[i] - in[i] * (0.25 * r)) ? 1 : 0;
      }
      for (std::size_t i = 0; i < m; ++i) {  // a lone node unlike both neighbours is noise
        const std::size_t a = rim.closed ? (i + m - 1) % m : (i == 0 ? 1 : i - 1);
        const std::size_t b = rim.closed ? (i + 1) % m : (i + 1 < m ? i + 1 : m - 2);
        if (junction[a] == junction[b] && junction[i] != junction[a]) junction[i] = junction[a];
      }
      std::size_t ends = 0;
      for (char j : junction) ends += j ? 0 : 1;
      reg.info.end_edges += ends > 0 ? 1 : 0;
      if (ends == m) continue;
      // Runs of junction nodes (the whole rim if it is closed and all junction).
      std::vector<std::pair<std::vector<std::size_t>, bool>> runs;
      if (ends == 0 && rim.closed) {
        std::vector<std::size_t> all(m);
        for (std::size_t i = 0; i < m; ++i) all[i] = i;
        runs.push_back({all, true});
      } else {
        std::size_t first = 0;
        if (rim.closed)
          while (junction[first]) ++first;  // start at an end node so runs do not wrap
        std::vector<std::size_t> cur;
        for (std::size_t k = 0; k < m; ++k) {
          const std::size_t i = rim.closed ? (first + k) % m : k;
          if (junction[i]) cur.push_back(i);
          else if (!cur.empty()) runs.push_back({std::move(cur), false}), cur.clear();
        }
        if (!cur.empty()) runs.push_back({std::move(cur), false});
      }
      for (auto& [idx, closed] : runs) {
        ++reg.info.junction_edges;
        if (closed) {  // start a closed run at its sharpest corner, so no straight side wraps round
          std::size_t best = 0;
          double sharpest = 2;
          for (std::size_t k = 0; k < idx.size(); ++k) {
            const Vec3 a = P[idx[(k + idx.size() - 1) % idx.size()]], b = P[idx[k]], c = P[idx[(k + 1) % idx.size()]];
            const double cosine = dot(normalized(b - a), normalized(c - b));
            if (cosine < sharpest) sharpest = cosine, best = k;
          }
          std::rotate(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(best), idx.end());
        }
        std::vector<Vec3> R, Q;
        for (std::size_t i : idx) R.push_back(P[i]), Q.push_back(P[i] + in[i] * r);
        double len = 0;
        for (std::size_t i = 1; i < Q.size(); ++i) len += dist(Q[i - 1], Q[i]);
        if (Q.size() < 2 || len < 0.5 * t) continue;
        const double tol = std::max({0.05 * t, 2 * mo_.tolerance, 1e-6 * diag_});
        // Straight sides of the rim (exact where the faces' edges are lines): each side's line moved
        // one radius into the region.
        auto pieces = straight_pieces(R, closed, tol, chords);
        if (!pieces.empty()) {
          std::vector<Vec3> W = R;
          if (closed) W.push_back(R.front());
          // A closed polygonal rim, a junction all round (under a rib or a flat-sided boss): the
          // sides moved one radius in meet at corners, and cutting each side from corner to corner
          // walls the junction in. Extending each side until it leaves the solid would instead cut
          // the rest of the region into strips, whose sweeps need not agree on their shared faces.
          if (closed && pieces.size() >= 3) {
            std::vector<Vec3> q, d;
            for (auto [a, b] : pieces) {
              d.push_back(normalized(W[b] - W[a]));
              q.push_back(W[a] + normalized(cross(d.back(), n)) * r);
            }
            const std::size_t m = pieces.size();
            std::vector<Vec3> corner(m);
            bool ok = true;
            for (std::size_t k = 0; k < m && ok; ++k) {
              // Side k-1 and side k: q1 + s d1 = q2 + u d2 (coplanar lines), s from the cross products.
              const std::size_t j = (k + m - 1) % m;
              const Vec3 c = cross(d[j], d[k]);
              if (norm(c) < 1e-3) ok = false;  // two sides in line: no corner to meet at
              else corner[k] = q[j] + d[j] * (dot(cross(q[k] - q[j], d[k]), c) / dot(c, c));
              ok = ok && inside_solid(s_, corner[k]);
            }
            for (std::size_t k = 0; k < m && ok; ++k) ok = dist(corner[k], corner[(k + 1) % m]) > 0.5 * t;
            if (ok) {
              for (std::size_t k = 0; k < m; ++k) {
                CutSheet cs;
                cs.directrix = {to_b(corner[k]), to_b(corner[(k + 1) % m])};
                cs.straight = true;
                cs.extrusion = extrusion;
                cuts.push_back(std::move(cs));
                ++r_.straight_cuts;
              }
              continue;
            }
          }
          for (auto [a, b] : pieces) {
            if (dist(W[a], W[b]) < 0.5 * t) continue;  // a speck between two corners
            const Vec3 dir = normalized(W[b] - W[a]);
            const Vec3 into = normalized(cross(dir, n));
            Vec3 q0 = W[a] + into * r, q1 = W[b] + into * r;
            if (!inside_solid(s_, 0.5 * (q0 + q1))) continue;  // the offset left the solid: too narrow
            if (!extend_out(q0, -dir, step) || !extend_out(q1, dir, step)) continue;
            CutSheet cs;
            cs.directrix = {to_b(q0), to_b(q1)};
            cs.straight = true;
            cs.extrusion = extrusion;
            cuts.push_back(std::move(cs));
            ++r_.straight_cuts;
          }
          continue;
        }
        // A curve: a spline through at most ~48 of the offset points, taken at the vertices of the
        // edge polylines (on the exact curve; the points between them lie on chords, and a spline
        // through both wiggles).
        std::vector<std::size_t> on_curve;
        for (std::size_t k = 0; k < idx.size(); ++k)
          if (rim.vertex[idx[k]]) on_curve.push_back(k);
        if (on_curve.size() < (closed ? 8u : 4u)) {
          on_curve.resize(Q.size());
          for (std::size_t k = 0; k < Q.size(); ++k) on_curve[k] = k;
        }
        std::vector<Vec3> pts;
        {
          const std::size_t qm = on_curve.size(), keep = std::min<std::size_t>(qm, 48);
          for (std::size_t k = 0; k < keep; ++k) {
            std::size_t i = closed ? k * qm / keep : (keep == 1 ? 0 : k * (qm - 1) / (keep - 1));
            i = on_curve[i];
            if (pts.empty() || dist(pts.back(), Q[i]) > 1e-6 * diag_) pts.push_back(Q[i]);
          }
          if (!closed && dist(pts.back(), Q.back()) > 1e-6 * diag_) pts.push_back(Q.back());
          if (!closed && dist(pts.front(), Q.front()) > 1e-6 * diag_) pts.insert(pts.begin(), Q.front());
        }
        // Corners (turns over 30 degrees, e.g. where a rib meets a boss): moving each point folds
        // the curve at a concave corner and a spline through a corner overshoots, so the cut follows
        // the rim's buffer (Boost.Geometry) as a polyline of planar pieces instead.
        auto has_corner = [&](const std::vector<Vec3>& c) {
          for (std::size_t k = 0; k < c.size() && c.size() >= 3; ++k) {
            if (!closed && (k == 0 || k + 1 == c.size())) continue;
            const Vec3 a = c[(k + c.size() - 1) % c.size()], b = c[k], d = c[(k + 1) % c.size()];
            if (dot(normalized(b - a), normalized(d - b)) < std::cos(30.0 * kPi / 180.0)) return true;
          }
          return false;
        };
        const bool sharp = has_corner(pts);
        if (sharp && closed) {
          std::vector<Vec3> ring;
          for (const Vec3& p : offset_ring(R, n, mid, r, rim.hole))
            if (ring.empty() || dist(ring.back(), p) > 1e-6 * diag_) ring.push_back(p);
          if (ring.size() > 2 && dist(ring.front(), ring.back()) <= 1e-6 * diag_) ring.pop_back();
          if (ring.size() >= 3) pts = std::move(ring);
        }
        std::size_t inside = 0;
        for (const Vec3& p : pts) inside += inside_solid(s_, p) ? 1 : 0;
        if (pts.size() < (closed ? 3u : 2u) || inside * 2 < pts.size()) continue;
        if (!closed) {
          Vec3 a = pts.front(), b = pts.back();
          const Vec3 da = normalized(pts[0] - pts[1]), db = normalized(pts.back() - pts[pts.size() - 2]);
          if (!extend_out(a, da, step) || !extend_out(b, db, step)) continue;
          if (dist(a, pts.front()) > 1e-9 * diag_) pts.insert(pts.begin(), a);
          if (dist(b, pts.back()) > 1e-9 * diag_) pts.push_back(b);
        }
        CutSheet cs;
        for (const Vec3& p : pts) cs.directrix.push_back(to_b(p));
        cs.closed = closed;
        cs.polyline = sharp;
        // A rim round a cylinder (a boss, a hole) is offset into a circle: cut on the exact circle.
        if (!sharp) {
          Vec3 c;
          if (fit_circle(cs.directrix, normalized(extrusion), 2e-3, c)) {
            cs.circular = true;
            cs.centre = c;
          }
        }
        cs.extrusion = extrusion;
        cuts.push_back(std::move(cs));
        ++(closed ? r_.closed_cuts : r_.curved_cuts);
      }
    }
    reg.info.cuts = static_cast<int>(cuts.size()) - before;
    if (reg.info.junction_edges == 0) reg.info.note = "ends at the solid's boundary all round: no cut";
    else if (reg.info.cuts == 0) reg.info.note = "no cut could be placed inside the region";
  }

  const Solid& s_;
  const MedialObject& mo_;
  const DecompositionOptions& o_;
  DecompositionReport& r_;
  double diag_ = 0;
  std::vector<Region> regions_;
};

std::string new_brep_path(const DecompositionOptions& o) {
  namespace fs = std::filesystem;
  static std::atomic<int> counter{0};
  const std::string name = "medmesh-kernels-" + std::to_string(::getpid()) + "-" + std::to_string(++counter) + ".brep";
  return o.work_dir.empty() ? temp_file_path(name) : (fs::path(o.work_dir) / name).string();
}

// The kernels of the BREP file: volumes, schemes and the face map back to the input solid.
void fill_kernels(const Solid& solid, KernelModel& km) {
  std::vector<Solid> kernels;
  try {
    kernels = read_solids(km.brep_path);
  } catch (const InputError& e) {  // our own temporary file: name the kernel, not the file
    std::string why = e.what();
    if (why.rfind(km.brep_path + ": ", 0) == 0) why = why.substr(km.brep_path.size() + 2);
    throw InternalError("the kernels could not be read back (" + why + ")");
  }
  const double tol = 1e-5 * solid.diagonal();
  km.kernels.clear();
  km.original_face.clear();
  for (const Solid& k : kernels) {
    SolidKernel sk;
    sk.volume = k.id;
    sk.volume_value = k.volume;
    // Each face: a point inside it (the centroid of its largest boundary triangle, put onto the
    // face), matched to the input face it lies on.
    std::map<int, std::pair<double, Vec3>> best;  // face -> (area, centroid)
    for (std::size_t t = 0; t < k.boundary.triangles.size(); ++t) {
      const auto& tr = k.boundary.triangles[t];
      const Vec3 a = k.boundary.nodes[tr[0]], b = k.boundary.nodes[tr[1]], c = k.boundary.nodes[tr[2]];
      const double area = 0.5 * norm(cross(b - a, c - a));
      auto& slot = best[k.boundary.triangle_face[t]];
      if (area > slot.first) slot = {area, (a + b + c) / 3.0};
    }
    for (const auto& [f, ac] : best) {
      if (km.original_face.count(f)) continue;
      const Vec3 p = k.geometry->closest_point(f, ac.second).point;
      int match = -1;
      double d_best = tol;
      for (const SolidFace& of : solid.faces) {
        const double d = solid.geometry->closest_point(of.id, p).distance;
        if (d < d_best) d_best = d, match = of.id;
      }
      if (match >= 0) km.original_face[f] = match;
    }
    SweepRecognition sw = recognise_sweep(k);
    sk.not_sweep = sw.reason;
    if (sw.sweepable) {
      sk.scheme = KernelScheme::Sweep;
      auto src = km.original_face.find(sw.sweep.source_face), dst = km.original_face.find(sw.sweep.target_face);
      sk.source_face = src == km.original_face.end() ? -1 : src->second;
      sk.target_face = dst == km.original_face.end() ? -1 : dst->second;
    }
    km.kernels.push_back(sk);
  }
}

// Junction caps: in a tet kernel, the loops where one of its planar faces that lies on the
// input solid (a plate's face under a rib or a boss) meets faces rising from it (the rib's or the
// boss's walls). A cap on each loop splits the kernel into the piece in the plate (a sweep whose
// source side is the face and the cap) and the piece standing on it. One cap per loop found.
// sections = false: caps on closed loops only; true: sections only (largest face first), across
// every face with a rim, open or closed (an open box's floor: the cap on its loop lies on the
// floor, and the walls stand outside it).
// Only planes of `plate_faces` (input faces of thin regions: the plates).
// Tet kernels that share a face with a plate's sweep kernel only, of at most 24 faces or of no more
// volume than those plates.
std::vector<CutSheet> plan_junction_caps(const Solid& solid, const KernelModel& km, bool sections,
                                         const std::set<int>& plate_faces) {
  std::vector<CutSheet> caps;
  std::vector<std::pair<double, CutSheet>> by_area;
  // Only kernels next to a plate: a sweep between the two faces of a thin region.
  auto is_plate = [&](const SolidKernel& sk) {
    return sk.scheme == KernelScheme::Sweep && plate_faces.count(sk.source_face) && plate_faces.count(sk.target_face);
  };
  if (std::none_of(km.kernels.begin(), km.kernels.end(), is_plate)) return caps;
  const std::vector<Solid> kernels = read_solids(km.brep_path);
  const double eps = 1e-6 * solid.diagonal();
  for (const SolidKernel& sk : km.kernels) {
    if (sk.scheme != KernelScheme::Tet) continue;
    const Solid* K = nullptr;
    for (const Solid& k : kernels)
      if (k.id == sk.volume) K = &k;
    if (!K) continue;
    // A junction block is next to a plate and small: of few faces, or (where many walls meet, as
    // at a crossing of ribs: 27 faces) of no more volume than the plates next to it; a kernel of
    // many faces and more volume is a part's body.
    double plates_next = 0;
    for (const SolidKernel& pk : km.kernels)
      if (is_plate(pk))
        for (const Solid& k : kernels)
          if (k.id == pk.volume && std::any_of(k.faces.begin(), k.faces.end(), [&](const SolidFace& f) {
                return std::any_of(K->faces.begin(), K->faces.end(), [&](const SolidFace& g) { return g.id == f.id; });
              }))
            plates_next += pk.volume_value;
    if (!(plates_next > 0) || (K->faces.size() > 24 && sk.volume_value > plates_next)) continue;
    // Boundary nodes per face (for "which side of the plane a face lies on").
    std::map<int, std::vector<Vec3>> face_nodes = boundary_nodes_by_face(*K);
    for (const SolidFace& F : K->faces) {
      if (F.kind != SurfaceKind::Plane || !km.original_face.count(F.id) || face_nodes[F.id].empty()) continue;
      if (!plate_faces.count(km.original_face.at(F.id))) continue;
      const Vec3 p0 = face_nodes[F.id].front();
      const Vec3 n = normalized(K->geometry->closest_point(F.id, p0).normal);  // outward
      const double c = dot(n, p0);
      // Edges of F whose other face rises above F's plane (outside F's material side).
      std::vector<const SolidEdge*> rim;
      for (const SolidEdge& e : K->edges) {
        if (std::find(e.faces.begin(), e.faces.end(), F.id) == e.faces.end() || e.faces.size() != 2 || e.faces[0] == e.faces[1])
          continue;
        const int g = e.faces[0] == F.id ? e.faces[1] : e.faces[0];
        bool above = false;
        for (const Vec3& q : face_nodes[g]) above |= dot(n, q) - c > 100 * eps;
        if (above && !e.polyline.empty()) rim.push_back(&e);
      }
      // Chained into closed loops by their end vertices.
      std::vector<char> used(rim.size(), 0);
      for (std::size_t i = 0; i < rim.size(); ++i) {
        if (used[i]) continue;
        used[i] = 1;
        std::vector<const SolidEdge*> loop{rim[i]};
        const int start = rim[i]->v0;
        int end = rim[i]->v1;
        bool closed = rim[i]->v0 == rim[i]->v1;
        while (!closed) {
          bool grown = false;
          for (std::size_t j = 0; j < rim.size() && !grown; ++j) {
            if (used[j] || (rim[j]->v0 != end && rim[j]->v1 != end)) continue;
            used[j] = 1;
            loop.push_back(rim[j]);
            end = rim[j]->v0 == end ? rim[j]->v1 : rim[j]->v0;
            grown = true;
          }
          if (!grown) break;
          closed = end == start;
        }
        if (!closed) continue;
        CutSheet cap;
        for (const SolidEdge* e : loop) cap.cap_curves.push_back(e->polyline[e->polyline.size() / 2]);
        if (!sections) caps.push_back(std::move(cap));
      }
      // A rim that does not close (walls of the plate that run on into the rib, as at the corner of
      // an L), or a closed one whose cap lies on the face (the floor of an open box, whose walls
      // stand round the loop, outside it): the solid's section by the plane, within the box of the
      // kernel's part above it.
      if (sections && !rim.empty()) {
        const auto [u, v] = plane_axes(n);
        double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
        for (const Vec3& q : K->boundary.nodes)
          if (dot(n, q) - c > 100 * eps) {
            u0 = std::min(u0, dot(q, u)), u1 = std::max(u1, dot(q, u));
            v0 = std::min(v0, dot(q, v)), v1 = std::max(v1, dot(q, v));
          }
        if (!(u1 > u0) || !(v1 > v0)) continue;
        const Vec3 o = n * c;
        CutSheet sec;
        sec.section = true;
        sec.directrix = {o + u * u0 + v * v0, o + u * u1 + v * v0, o + u * u1 + v * v1, o + u * u0 + v * v1};
        by_area.emplace_back(F.area, std::move(sec));
      }
    }
  }
  std::stable_sort(by_area.begin(), by_area.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (auto& [a, c] : by_area) caps.push_back(std::move(c));
  return caps;
}

double hex_volume(const KernelModel& km) {
  double v = 0;
  for (const auto& k : km.kernels) v += k.scheme != KernelScheme::Tet ? k.volume_value : 0;
  return v;
}

void name_kernels(KernelModel& km) {
  for (std::size_t i = 0; i < km.kernels.size(); ++i)
    km.kernels[i].name = "kernel " + std::to_string(i + 1) + " (" + to_string(km.kernels[i].scheme) + ")";
}

double volume_error(const KernelModel& km) {
  double sum = 0;
  for (const auto& k : km.kernels) sum += k.volume_value;
  return std::abs(sum - km.solid_volume) / km.solid_volume;
}

void check_cad_source(const Solid& solid) {
  std::string ext = std::filesystem::path(solid.source).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (!is_solid_file(solid.source) || ext == ".stl")
    throw InputError(solid.source + ": subdivide needs a CAD solid (STEP, BREP or IGES); an STL has no BREP to cut");
}

// The kernels and the report as they are, their BREP copied aside: a try that is not kept goes
// back to them (restore), one that is kept drops the copy (keep). `ok` false: no copy, no try.
struct Checkpoint {
  KernelModel& km;
  DecompositionReport& rep;
  const KernelModel km0;
  const DecompositionReport rep0;
  const std::string aside;
  bool ok = false;
  Checkpoint(KernelModel& k, DecompositionReport& r, const std::string& suffix)
      : km(k), rep(r), km0(k), rep0(r), aside(k.brep_path + suffix) {
    std::error_code ec;
    std::filesystem::copy_file(km.brep_path, aside, std::filesystem::copy_options::overwrite_existing, ec);
    ok = !ec;
  }
  void keep() const {
    std::error_code ec;
    std::filesystem::remove(aside, ec);
  }
  void restore() const {
    km = km0;
    rep = rep0;
    std::error_code ec;
    std::filesystem::rename(aside, km.brep_path, ec);
  }
};

}  // namespace

KernelModel decompose_solid(const Solid& solid, const MedialObject& medial, const DecompositionOptions& options,
                            DecompositionReport* report) {
  if (medial.dimension != 3) throw InvalidArgument("decompose_solid: the medial object is not a medial surface");
  if (!(options.thin_ratio >= 0) || !(options.min_taper >= 0 && options.min_taper <= 1) ||
      !(options.parallel_tolerance >= 0) || !(options.overshoot > 0 && options.overshoot < 1) ||
      !(options.fragment_time_limit > 0))
    throw InvalidArgument("decompose_solid: thin_ratio >= 0, min_taper in [0, 1], overshoot in (0, 1), fragment_time_limit > 0");
  if (!solid.geometry) throw InvalidArgument("decompose_solid: the solid has no surface geometry");
  check_cad_source(solid);
  const auto start = std::chrono::steady_clock::now();
  DecompositionReport local;
  DecompositionReport& rep = report ? *report : local;
  rep = DecompositionReport{};
  KernelModel km;
  km.solid_id = solid.id;
  km.solid_volume = solid.volume;
  km.brep_path = new_brep_path(options);

  auto whole = [&](KernelScheme scheme, const std::string& why) {
    if (!why.empty()) rep.fallback_reason = why;
    if (scheme == KernelScheme::Tet && !options.whole_when_uncut) {
      std::error_code ec;
      std::filesystem::remove(km.brep_path, ec);
      km.kernels.clear();
      km.original_face.clear();
      return;
    }
    fragment_solid(solid.source, solid.id, {}, km.brep_path, options.fragment_time_limit);
    fill_kernels(solid, km);
    for (auto& k : km.kernels) {
      if (scheme == KernelScheme::Tet) {
        k.scheme = KernelScheme::Tet;
        k.source_face = k.target_face = -1;
      }
    }
  };

  const SweepRecognition sweep = recognise_sweep(solid);
  if (sweep.sweepable) {
    rep.whole_sweep = true;
    whole(KernelScheme::Sweep, "");
  } else {
    // One try with a set of cuts: fragment, read the kernels back, check the volumes; "" when it holds.
    // A try that its caller keeps only if the fragment splits the solid in a new way (`splits_more`
    // of the fragment's result) ends after the fragment when it does not: reading the kernels back
    // (a surface mesh of each) is most of a try (i04o_m4: 3 of its 4 s of cutting).
    std::vector<int> last_dropped;  // cuts the last attempt left out (occ_cuts.hpp)
    std::vector<int> last_applied;  // cuts that split the solid in the last attempt
    std::string out_of_time;        // set when a fragment ran past its time limit: no more tries
    bool split_nothing = false;     // the last attempt's fragment left the solid in one piece
    std::vector<int> last_trimmable;  // cuts the last attempt dropped that have pieces that split
    bool trim_mode = false;           // every try keeps the splitting pieces of its cuts (try_trimmed)
    using Filter = std::function<bool(const FragmentResult&)>;
    auto attempt = [&](const std::vector<CutSheet>& cuts, const Filter& splits_more = {}, bool trim = false) -> std::string {
      std::string why;
      last_trimmable.clear();
      last_dropped.clear();
      last_applied.clear();
      split_nothing = false;
      km.kernels.clear();
      km.original_face.clear();
      if (!out_of_time.empty()) return out_of_time;
      try {
        FragmentResult fr = fragment_solid(solid.source, solid.id, cuts, km.brep_path, options.fragment_time_limit, trim || trim_mode);
        last_trimmable = fr.trimmable_cuts;
        last_dropped = fr.dropped_cuts;
        last_applied = fr.applied_cuts;
        rep.cuts_applied = static_cast<int>(fr.applied_cuts.size());
        rep.cuts_dropped = static_cast<int>(cuts.size() - fr.applied_cuts.size());
        rep.cuts_trimmed = static_cast<int>(fr.trimmed_cuts.size());
        if (splits_more && !splits_more(fr)) {
          why = "no further cut splits the solid";
        } else if (fr.volumes <= 1 && !options.whole_when_uncut) {
          // One piece: the kernel would be the solid itself, which the caller does not want
          // (whole_when_uncut); reading it back would cost a surface mesh (i18o_s22: 0.3 s).
          split_nothing = true;
        } else {
          fill_kernels(solid, km);
          if (km.kernels.empty()) why = "the cut solid has no volume";
          // A lost or doubled piece shows far above this; OpenCASCADE's volume integration on
          // curved faces alone differs by 1e-6 to 1e-4: a plate with a cylindrical boss 1.24e-6, an
          // L-bracket 60 x 40 x 50 with a hole of radius 4 through its 5 thick base 7.1e-5 above
          // the exact 21000 - 80 pi, its kernels 2.3e-5 below it (9.4e-5 apart).
          else if (volume_error(km) > 5e-4) {
            std::ostringstream m;
            m << "the kernels' volumes differ from the solid's by " << volume_error(km) << " (relative)";
            why = m.str();
          }
        }
      } catch (const TimeLimitError& e) {
        why = out_of_time = std::string("cutting failed: ") + e.what();
      } catch (const Error& e) {
        why = std::string("cutting failed: ") + e.what();
      } catch (const std::exception& e) {
        why = std::string("cutting failed: ") + e.what();
      }
      if (!why.empty()) {
        std::error_code ec;
        std::filesystem::remove(km.brep_path, ec);
        km.kernels.clear();
        km.original_face.clear();
      }
      return why;
    };
    std::string why;
    std::vector<CutSheet> cuts;
    std::vector<std::vector<CutSheet>> unmerged;
    try {
      Decomposer d(solid, medial, options, rep);
      cuts = d.plan(&unmerged);
    } catch (const Error& e) {
      why = std::string("planning the cuts failed: ") + e.what();
    }
    rep.cuts_planned = static_cast<int>(cuts.size());
    // Nothing to cut: the whole solid, which is no sweep (above), so no plate kernel either and
    // no junction cap (plan_junction_caps caps next to plate sweeps only).
    const bool uncut = why.empty() && cuts.empty() && !options.whole_when_uncut;
    if (uncut) whole(KernelScheme::Tet, "");
    else if (why.empty()) why = attempt(cuts);
    // A merged cut left out as a whole (a piece of it inside a kernel): its members on their own
    // instead, as they were before merging, where some of them may still split the solid.
    if (why.empty() && unmerged.size() == cuts.size()) {
      std::vector<CutSheet> split;
      bool any = false;
      for (std::size_t i = 0; i < cuts.size(); ++i) {
        const bool dropped = std::count(last_dropped.begin(), last_dropped.end(), static_cast<int>(i)) > 0;
        if (dropped && !unmerged[i].empty()) {
          split.insert(split.end(), unmerged[i].begin(), unmerged[i].end());
          any = true;
        } else {
          split.push_back(cuts[i]);
        }
      }
      if (any) {
        const KernelModel merged_km = km;
        const DecompositionReport merged_rep = rep;
        if (attempt(split).empty() && hex_volume(km) > hex_volume(merged_km) * (1 + 1e-9)) {
          cuts = std::move(split);
          rep.cuts_planned = static_cast<int>(cuts.size());
          rep.notes.push_back("a merged coplanar cut did not split the solid: its cuts taken one by one");
        } else if (!attempt(cuts).empty()) {
          why = "the merged cuts could not be applied again";
        } else {
          rep.notes = merged_rep.notes;
        }
      }
    }
    // Cuts dropped that have pieces that split the solid (run on past their region into a wider
    // flange): the cuts again with those pieces kept (trim_mode: every later try too), where the
    // whole cuts split nothing, or at the end where tet kernels are left; kept if the hex volume grows.
    const bool could_trim = why.empty() && options.trim_cuts && !last_trimmable.empty();
    auto try_trimmed = [&](const std::vector<CutSheet>& set) {
      const Checkpoint cp(km, rep, ".before-trim");
      const bool nothing_before = split_nothing;
      if (!cp.ok) return;
      // A fragment that trims nothing gives the kernels already had: no read-back.
      const Filter trims = [](const FragmentResult& fr) { return !fr.trimmed_cuts.empty(); };
      if (attempt(set, trims, true).empty() && !split_nothing && hex_volume(km) > hex_volume(cp.km0) * (1 + 1e-9)) {
        cp.keep();
        trim_mode = true;
        rep.notes.push_back(std::to_string(rep.cuts_trimmed) + " cut" + (rep.cuts_trimmed == 1 ? "" : "s") +
                            " kept in part: the pieces that split the solid");
        return;
      }
      cp.restore();
      split_nothing = nothing_before;
    };
    if (could_trim && split_nothing) try_trimmed(cuts);
    // All cuts together failed (a sliver face OCC or the mesher cannot take): keep the cuts one by
    // one, each only if the kernels with it still hold (a few cuts only: each try re-cuts and
    // re-reads the part; at most 12 tries, and no time limit, so that the result does not depend
    // on the machine's speed).
    if (!why.empty() && cuts.size() > 1 && cuts.size() <= 12) {
      std::vector<CutSheet> kept;
      int applied = 0;
      for (const CutSheet& c : cuts) {
        kept.push_back(c);
        const Filter more = [&](const FragmentResult& fr) { return static_cast<int>(fr.applied_cuts.size()) > applied; };
        if (attempt(kept, more).empty() && rep.cuts_applied > applied) applied = rep.cuts_applied;
        else kept.pop_back();  // it fails, or it splits nothing
      }
      if (!kept.empty()) {
        const std::string first = why;
        why = attempt(kept);
        if (why.empty()) {
          rep.cuts_dropped = static_cast<int>(cuts.size()) - rep.cuts_applied;
          rep.notes.push_back(std::to_string(kept.size()) + " of " + std::to_string(cuts.size()) +
                              " cuts kept one by one (all together: " + first + ")");
        }
      }
    }
    std::vector<CutSheet> kept_caps;  // junction caps kept (below)
    auto any_tet = [&] {
      return std::any_of(km.kernels.begin(), km.kernels.end(), [](const SolidKernel& k) { return k.scheme == KernelScheme::Tet; });
    };
    if (!why.empty()) {
      rep.cuts_applied = 0;
      rep.cuts_trimmed = 0;
      rep.cuts_dropped = rep.cuts_planned;
      whole(KernelScheme::Tet, why);
    } else if (split_nothing) {
      // The cuts split nothing: the solid stays whole, as when no cut is planned (no plate
      // kernel, so no junction cap either).
      whole(KernelScheme::Tet, "the planned cuts split nothing");
    } else if (options.junction_caps && !uncut) {
      // Junctions left to tets: cap them where a rib or a boss meets its plate, each set kept when
      // the hex share grows (the kernels are cut again from the input with the caps added). First
      // the caps on closed loops, all at once; then, while tet kernels are left, the sections all at
      // once, then one at a time, largest plate face first (a few tries: each re-cuts the part).
      auto try_caps = [&](const std::vector<CutSheet>& extra) -> bool {
        const Checkpoint cp(km, rep, ".before-caps");
        if (!cp.ok) return false;
        std::vector<CutSheet> all = cuts;
        all.insert(all.end(), kept_caps.begin(), kept_caps.end());
        all.insert(all.end(), extra.begin(), extra.end());
        // Caps that all drop out (or only lie on the solid's faces) leave the kernels as they were.
        const int first_extra = static_cast<int>(cuts.size() + kept_caps.size());
        const Filter a_cap_splits = [&](const FragmentResult& fr) {
          return std::any_of(fr.applied_cuts.begin(), fr.applied_cuts.end(), [&](int c) { return c >= first_extra; });
        };
        const std::string w = attempt(all, a_cap_splits);
        if (w.empty() && hex_volume(km) > hex_volume(cp.km0) * (1 + 1e-9)) {
          cp.keep();
          // Only the caps that split the solid: a cap on the loop where a tube's inner wall meets
          // the plate lies on the plate's face inside the tube, and splits nothing.
          const std::size_t first = cuts.size() + kept_caps.size();
          for (std::size_t k = 0; k < extra.size(); ++k)
            if (std::count(last_applied.begin(), last_applied.end(), static_cast<int>(first + k)) > 0)
              kept_caps.push_back(extra[k]);
          return true;
        }
        cp.restore();
        return false;
      };
      int tries = 0;
      std::set<int> plate_faces;
      for (const ExtrudedRegion& r : rep.regions)
        if (r.thin) plate_faces.insert(r.face_a), plate_faces.insert(r.face_b);
      try {
        if (std::vector<CutSheet> loops = plan_junction_caps(solid, km, false, plate_faces); !loops.empty()) {
          ++tries;
          try_caps(loops);
        }
        if (any_tet())
          if (std::vector<CutSheet> all = plan_junction_caps(solid, km, true, plate_faces); !all.empty()) {
            ++tries;
            try_caps(all);
          }
        for (int round = 0; round < 4 && tries < 6 && any_tet(); ++round) {
          bool grown = false;
          for (const CutSheet& sec : plan_junction_caps(solid, km, true, plate_faces)) {
            if (tries >= 6) break;
            ++tries;
            if ((grown = try_caps({sec}))) break;
          }
          if (!grown) break;
        }
      } catch (const Error& e) {
        rep.notes.push_back(std::string("junction caps: ") + e.what());
      }
      // A merged feet cut above a cap (crossing ribs: the ribs' feet cut one radius above the
      // plate, the crossing capped on the plate) may now only split one sweep into two stacked
      // ones. Each such cut is left out when that joins kernels (fewer of them) at no loss of hex
      // share (a few tries: each re-cuts the part). (It was added when stacked sweeps meshed their
      // shared face twice and could disagree; the kernel mesher now sweeps the upper one from the
      // lower one's quads, and one kernel fewer still saves a sweep.)
      int removed = 0;
      // A planar cut parallel to a kept cap: every point of the cap at one height along its normal.
      auto parallel_to_a_cap = [&](const CutSheet& c) {
        if (c.directrix.size() < 3) return false;
        Vec3 n{};
        for (std::size_t k = 1; k + 1 < c.directrix.size(); ++k)
          n = n + cross(c.directrix[k] - c.directrix[0], c.directrix[k + 1] - c.directrix[0]);
        if (!(norm(n) > 0)) return false;
        n = normalized(n);
        for (const CutSheet& cap : kept_caps) {
          const std::vector<Vec3>& pts = cap.cap_curves.empty() ? cap.directrix : cap.cap_curves;
          bool level = !pts.empty();
          for (const Vec3& p : pts) level = level && std::abs(dot(n, p - pts.front())) <= 1e-6 * solid.diagonal();
          if (level) return true;
        }
        return false;
      };
      try {
        for (std::size_t i = 0; !kept_caps.empty() && unmerged.size() == cuts.size() && i < cuts.size() && tries < 10; ++i) {
          if (unmerged[i].empty() || !parallel_to_a_cap(cuts[i])) continue;  // merged sections over a cap only
          ++tries;
          const Checkpoint cp(km, rep, ".before-removal");
          if (!cp.ok) break;
          std::vector<CutSheet> fewer;
          for (std::size_t j = 0; j < cuts.size(); ++j)
            if (j != i) fewer.push_back(cuts[j]);
          std::vector<CutSheet> all = fewer;
          all.insert(all.end(), kept_caps.begin(), kept_caps.end());
          if (attempt(all).empty() && km.kernels.size() < cp.km0.kernels.size() &&
              hex_volume(km) >= hex_volume(cp.km0) * (1 - 1e-9)) {
            cp.keep();
            cuts = std::move(fewer);
            unmerged.erase(unmerged.begin() + static_cast<std::ptrdiff_t>(i));
            --i;
            ++removed;
            continue;
          }
          cp.restore();
        }
      } catch (const Error& e) {
        rep.notes.push_back(std::string("leaving out merged cuts: ") + e.what());
      }
      if (removed > 0) {
        rep.cuts_planned = static_cast<int>(cuts.size() + kept_caps.size());
        rep.notes.push_back(std::to_string(removed) + " merged cut" + (removed == 1 ? "" : "s") +
                            " left out above the caps (the sweeps on both sides are one)");
      }
      rep.junction_caps = static_cast<int>(kept_caps.size());
      if (!kept_caps.empty())
        rep.notes.push_back(std::to_string(kept_caps.size()) + " junction cap" + (kept_caps.size() == 1 ? "" : "s") +
                            " where a rib or boss meets its plate");
      else if (!out_of_time.empty())
        rep.notes.push_back("junction caps left out (" + out_of_time + "; no further tries)");
      else if (tries > 0)
        rep.notes.push_back("junction caps left out (no more hex)");
    }
    if (could_trim && !trim_mode && !split_nothing && why.empty() && any_tet()) {
      std::vector<CutSheet> all = cuts;
      all.insert(all.end(), kept_caps.begin(), kept_caps.end());
      try_trimmed(all);
      // The caps that still split the solid once the cuts are trimmed.
      if (trim_mode && !kept_caps.empty())
        rep.junction_caps = static_cast<int>(std::count_if(last_applied.begin(), last_applied.end(), [&](int c) {
          return c >= static_cast<int>(cuts.size());
        }));
    }
  }
  // Thin regions the kernels were cut around: a sweep kernel between the two faces of a region.
  for (auto& k : km.kernels) {
    if (k.scheme != KernelScheme::Sweep) continue;
    for (const ExtrudedRegion& r : rep.regions)
      if (r.thin && ((k.source_face == r.face_a && k.target_face == r.face_b) ||
                     (k.source_face == r.face_b && k.target_face == r.face_a)))
        k.medial_face = r.medial_faces.front();
  }
  name_kernels(km);
  rep.volume_error = km.kernels.empty() ? 0 : volume_error(km);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return km;
}

KernelModel decompose_at_seams(const Solid& solid, const DecompositionOptions& options, DecompositionReport* report) {
  if (!solid.geometry) throw InvalidArgument("decompose_at_seams: the solid has no surface geometry");
  check_cad_source(solid);
  const auto start = std::chrono::steady_clock::now();
  DecompositionReport local;
  DecompositionReport& rep = report ? *report : local;
  rep = DecompositionReport{};
  KernelModel km;
  km.solid_id = solid.id;
  km.solid_volume = solid.volume;
  auto none = [&](const std::string& why) {
    std::error_code ec;
    if (!km.brep_path.empty()) std::filesystem::remove(km.brep_path, ec);
    km.kernels.clear();
    km.original_face.clear();
    km.brep_path.clear();
    rep.fallback_reason = why;
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return km;
  };
  // A chain of sweeps at its smooth seams; else a prism with steps at its levels.
  std::vector<CutSheet> cuts = seam_sections(solid);
  if (cuts.empty() && options.levels) cuts = level_sections(solid);
  rep.cuts_planned = static_cast<int>(cuts.size());
  if (cuts.empty()) return none("no smooth planar seam and no levels of a prism");
  km.brep_path = new_brep_path(options);
  try {
    const FragmentResult fr = fragment_solid(solid.source, solid.id, cuts, km.brep_path, options.fragment_time_limit,
                                              /*trim_cuts=*/false);  // a section splits whole or not at all
    rep.cuts_applied = static_cast<int>(fr.applied_cuts.size());
    rep.cuts_dropped = static_cast<int>(cuts.size() - fr.applied_cuts.size());
    fill_kernels(solid, km);
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    return none(std::string("the seam sections could not be cut (") + e.what() + ")");
  }
  rep.volume_error = km.kernels.empty() ? 1 : volume_error(km);
  if (km.kernels.size() < 2) return none("the seam sections do not split the solid");
  if (rep.volume_error > 1e-5) return none("the pieces' volumes do not sum to the solid's");
  for (const auto& k : km.kernels)
    if (k.scheme != KernelScheme::Sweep) return none("a piece between the seam sections is no sweep (" + k.not_sweep + ")");
  name_kernels(km);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return km;
}

namespace {

// The walls between the candidate pairs of may_have_thin_regions: calls wall(t) for each pair that
// passes its bound (every facing pair when options.thin_ratio is 0) until it returns true.
template <class Wall>
void visit_candidate_walls(const Solid& solid, const DecompositionOptions& options, Wall&& wall) {
  const bool every = !(options.thin_ratio > 0);
  auto passes = [&](double t, double area) { return every || 0.5 * t / std::sqrt(area) < options.thin_ratio; };
  // Planar faces: area-weighted normal and centroid from the boundary triangles.
  struct Plane {
    Vec3 normal, centroid;
    double area = 0;
  };
  std::map<int, Plane> planes;
  for (const SolidFace& f : solid.faces)
    if (f.kind == SurfaceKind::Plane) planes[f.id];
  const auto& b = solid.boundary;
  for (std::size_t t = 0; t < b.triangles.size(); ++t) {
    const auto it = planes.find(b.triangle_face[t]);
    if (it == planes.end()) continue;
    const Vec3 p0 = b.nodes[static_cast<std::size_t>(b.triangles[t][0])];
    const Vec3 p1 = b.nodes[static_cast<std::size_t>(b.triangles[t][1])];
    const Vec3 p2 = b.nodes[static_cast<std::size_t>(b.triangles[t][2])];
    const Vec3 n = cross(p1 - p0, p2 - p0) * 0.5;
    const double a = norm(n);
    it->second.normal = it->second.normal + n;
    it->second.centroid = it->second.centroid + (p0 + p1 + p2) * (a / 3);
    it->second.area += a;
  }
  std::vector<Plane> list;
  for (auto& [id, p] : planes) {
    if (!(p.area > 0) || !(norm(p.normal) > 0)) continue;
    p.centroid = p.centroid / p.area;
    p.normal = normalized(p.normal);
    list.push_back(p);
  }
  for (std::size_t i = 0; i < list.size(); ++i)
    for (std::size_t j = i + 1; j < list.size(); ++j) {
      const Plane &a = list[i], &c = list[j];
      if (dot(a.normal, c.normal) > -std::cos(options.parallel_tolerance)) continue;  // not opposite
      const double t = -dot(c.centroid - a.centroid, a.normal);  // > 0: facing each other across material
      if (!(t > 0)) continue;
      if (passes(t, std::min(a.area, c.area)) && wall(t)) return;
    }
  // Coaxial cylinders: the same bound with t the difference of their radii.
  std::set<int> cylinders;
  for (const SolidFace& f : solid.faces)
    if (f.kind == SurfaceKind::Cylinder) cylinders.insert(f.id);
  const auto nodes = boundary_nodes_by_face(solid, cylinders);
  std::vector<std::pair<RingFit, double>> rings;
  for (const SolidFace& f : solid.faces)
    if (const auto it = nodes.find(f.id); it != nodes.end()) {
      RingFit r = fit_ring(solid, f.id, it->second);
      if (r.ok) rings.push_back({r, f.area});
    }
  for (std::size_t i = 0; i < rings.size(); ++i)
    for (std::size_t j = i + 1; j < rings.size(); ++j) {
      if (!coaxial(rings[i].first, rings[j].first, solid.diagonal())) continue;
      const double t = std::fabs(rings[i].first.radius - rings[j].first.radius);
      if (t > 0 && passes(t, std::min(rings[i].second, rings[j].second)) && wall(t)) return;
    }
}

}  // namespace

bool may_have_thin_regions(const Solid& solid, const DecompositionOptions& options) {
  if (!(options.thin_ratio > 0)) return true;
  bool any = false;
  visit_candidate_walls(solid, options, [&](double) { return any = true; });
  return any;
}

double thinnest_candidate_wall(const Solid& solid, const DecompositionOptions& options) {
  double thinnest = INFINITY;
  visit_candidate_walls(solid, options, [&](double t) {
    thinnest = std::min(thinnest, t);
    return false;
  });
  return thinnest;
}

KernelModel decompose_solid(const Solid& solid, const DecompositionOptions& options, DecompositionReport* report) {
  check_cad_source(solid);
  auto copy = std::make_shared<const Solid>(solid);
  MedialSurfaceOptions mo;
  mo.sample_step = options.sample_step;
  MedialObject medial = compute_medial_surface(copy, mo);
  if (!medial.solid) medial.solid = copy;
  return decompose_solid(*copy, medial, options, report);
}

}  // namespace medmesh::subdivide
