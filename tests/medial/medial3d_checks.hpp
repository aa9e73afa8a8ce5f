// Invariants of a 3D medial object (issue 4, item 8), measured against the solid's exact
// geometry and its boundary mesh, for the tests and the benchmark.
#pragma once
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "geometry/solid.hpp"
#include "medial/medial_object.hpp"

namespace medmesh::test {

/// Generalised winding number of p with respect to the closed boundary mesh (1 inside, 0 outside).
inline double winding_number(const BoundaryMesh& m, const Vec3& p) {
  double sum = 0;
  for (const auto& t : m.triangles) {
    Vec3 a = m.nodes[t[0]] - p, b = m.nodes[t[1]] - p, c = m.nodes[t[2]] - p;
    double la = norm(a), lb = norm(b), lc = norm(c);
    double num = dot(a, cross(b, c));
    double den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
    sum += 2 * std::atan2(num, den);
  }
  return sum / (4 * 3.14159265358979323846);
}

/// Distance from p to the solid's boundary: the nearest exact closest point over all faces.
inline double boundary_distance(const Solid& s, const Vec3& p) {
  double best = INFINITY;
  for (const auto& f : s.faces) best = std::min(best, s.geometry->closest_point(f.id, p).distance);
  return best;
}

/// The same distance, faster over many points: faces are tried nearest bounding box first and
/// the search stops at boxes farther than the best distance. Boxes come from the boundary mesh,
/// grown by 1% of the diagonal (curved faces bulge past their mesh by far less).
class BoundaryDistance {
 public:
  explicit BoundaryDistance(const Solid& s) : s_(s), margin_(0.01 * s.diagonal()) {
    for (const auto& f : s.faces) index_[f.id] = static_cast<int>(ids_.size()), ids_.push_back(f.id);
    lo_.assign(ids_.size(), Vec3{INFINITY, INFINITY, INFINITY});
    hi_.assign(ids_.size(), Vec3{-INFINITY, -INFINITY, -INFINITY});
    for (std::size_t t = 0; t < s.boundary.triangles.size(); ++t) {
      auto it = index_.find(s.boundary.triangle_face[t]);
      if (it == index_.end()) continue;
      for (int v : s.boundary.triangles[t]) {
        const Vec3& q = s.boundary.nodes[v];
        Vec3& lo = lo_[it->second];
        Vec3& hi = hi_[it->second];
        lo = {std::min(lo.x, q.x), std::min(lo.y, q.y), std::min(lo.z, q.z)};
        hi = {std::max(hi.x, q.x), std::max(hi.y, q.y), std::max(hi.z, q.z)};
      }
    }
  }
  double operator()(const Vec3& p) const {
    std::vector<std::pair<double, int>> order;
    for (std::size_t k = 0; k < ids_.size(); ++k) {
      if (!(lo_[k].x <= hi_[k].x)) {  // a face without triangles: always tried
        order.push_back({0, static_cast<int>(k)});
        continue;
      }
      double dx = std::max({lo_[k].x - p.x, 0.0, p.x - hi_[k].x});
      double dy = std::max({lo_[k].y - p.y, 0.0, p.y - hi_[k].y});
      double dz = std::max({lo_[k].z - p.z, 0.0, p.z - hi_[k].z});
      order.push_back({std::max(0.0, std::sqrt(dx * dx + dy * dy + dz * dz) - margin_), static_cast<int>(k)});
    }
    std::sort(order.begin(), order.end());
    double best = INFINITY;
    for (const auto& [lower, k] : order) {
      if (lower >= best) break;
      best = std::min(best, s_.geometry->closest_point(ids_[k], p).distance);
    }
    return best;
  }

 private:
  const Solid& s_;
  double margin_;
  std::vector<int> ids_;
  std::map<int, int> index_;
  std::vector<Vec3> lo_, hi_;
};

struct MedialSample3D {
  Vec3 p;
  double r;
  int face = -1;  // medial face index, or -1 for edge and vertex samples
};

inline std::vector<MedialSample3D> all_samples(const MedialObject& mo) {
  std::vector<MedialSample3D> out;
  for (std::size_t f = 0; f < mo.faces.size(); ++f)
    for (const auto& s : mo.faces[f].points) out.push_back({s.p, s.r, static_cast<int>(f)});
  for (const auto& e : mo.edges)
    for (const auto& s : e.geometry) out.push_back({s.p, s.r, -1});
  for (const auto& v : mo.vertices) out.push_back({v.point, v.radius, -1});
  return out;
}

struct InvariantReport {
  int checked = 0;
  int outside = 0;             // medial samples outside the solid
  double worst_radius = 0;     // max |distance to boundary - r| / diagonal
  double worst_sheet = 0;      // max |distance to a defining face - r| / diagonal (sheet samples)
  int interior_points = 0;
  double worst_cover = 0;      // max over interior points of (distance to nearest ball) / step
  int bad_sheets = 0;          // sheets without exactly two distinct defining faces
};

/// Checks every medial edge and vertex sample, `n` random medial face samples and `m` random
/// interior points.
inline InvariantReport check_invariants(const MedialObject& mo, double step, int n = 300, int m = 200,
                                        unsigned seed = 1) {
  const Solid& s = *mo.solid;
  const double diag = s.diagonal();
  InvariantReport rep;
  const BoundaryDistance distance(s);
  for (const auto& f : mo.faces)
    if (f.defining.size() != 2 || f.defining[0] == f.defining[1]) ++rep.bad_sheets;
  std::vector<MedialSample3D> all = all_samples(mo);
  std::mt19937 rng(seed);
  // Edge and vertex samples are few and where the construction is most fragile: all of them.
  std::vector<std::size_t> pick, face_pick;
  for (std::size_t i = 0; i < all.size(); ++i) (all[i].face < 0 ? pick : face_pick).push_back(i);
  std::shuffle(face_pick.begin(), face_pick.end(), rng);
  if (face_pick.size() > static_cast<std::size_t>(n)) face_pick.resize(n);
  pick.insert(pick.end(), face_pick.begin(), face_pick.end());
  for (std::size_t k : pick) {
    const auto& q = all[k];
    ++rep.checked;
    // Inside: the boundary mesh approximates curved faces, so points within 1e-3 of the diagonal
    // of the boundary count as on it.
    if (q.r > 1e-3 * diag && winding_number(s.boundary, q.p) < 0.5) ++rep.outside;
    rep.worst_radius = std::max(rep.worst_radius, std::fabs(distance(q.p) - q.r) / diag);
    if (q.face >= 0)
      for (const auto& d : mo.faces[q.face].defining)
        rep.worst_sheet =
            std::max(rep.worst_sheet, std::fabs(s.geometry->closest_point(d.id, q.p).distance - q.r) / diag);
  }
  std::uniform_real_distribution<double> ux(s.box_lo.x, s.box_hi.x), uy(s.box_lo.y, s.box_hi.y),
      uz(s.box_lo.z, s.box_hi.z);
  for (int tries = 0; rep.interior_points < m && tries < 100 * m; ++tries) {
    Vec3 p{ux(rng), uy(rng), uz(rng)};
    if (winding_number(s.boundary, p) < 0.5) continue;
    ++rep.interior_points;
    double best = INFINITY;
    for (const auto& q : all) best = std::min(best, dist(p, q.p) - q.r);
    rep.worst_cover = std::max(rep.worst_cover, std::max(0.0, best) / step);
  }
  return rep;
}

}  // namespace medmesh::test
