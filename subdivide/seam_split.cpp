// Sections at the smooth planar seams of a sweep path (see seam_split.hpp).
#include "subdivide/seam_split.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/errors.hpp"

namespace medmesh::subdivide {
namespace {

struct Plane {
  Vec3 n;      // unit normal
  double d;    // dot(n, x) on the plane
  std::vector<Vec3> points;  // the seams' polyline points
  std::map<int, int> degree;  // vertex -> seam curves of this plane ending there
};

// The plane of a polyline (Newell's normal of the closed point loop; for an open curve, of the
// loop closed by its chord), or false if the points do not lie in one plane within tol.
bool polyline_plane(const std::vector<Vec3>& pts, double tol, Vec3& n, double& d) {
  if (pts.size() < 3) return false;
  Vec3 c{}, nn{};
  for (const Vec3& p : pts) c = c + p;
  c = c / static_cast<double>(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) nn = nn + cross(pts[i] - c, pts[(i + 1) % pts.size()] - c);
  if (!(norm(nn) > 0)) return false;
  n = normalized(nn);
  d = dot(n, c);
  for (const Vec3& p : pts)
    if (std::fabs(dot(n, p) - d) > tol) return false;
  return true;
}

// 2D convex hull (Andrew's monotone chain) of points given in the plane's frame, counter-clockwise.
std::vector<std::array<double, 2>> hull(std::vector<std::array<double, 2>> p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto turn = [](const std::array<double, 2>& o, const std::array<double, 2>& a, const std::array<double, 2>& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  std::vector<std::array<double, 2>> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && turn(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && turn(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

}  // namespace

std::vector<CutSheet> seam_sections(const Solid& solid, const SeamSplitOptions& options) {
  if (!solid.geometry) throw InvalidArgument("seam_sections: the solid has no surface geometry");
  if (!(options.angle_tolerance >= 0) || !(options.distance_tolerance >= 0) || !(options.margin >= 0))
    throw InvalidArgument("seam_sections: negative tolerance or margin");
  const double tol = 10 * options.distance_tolerance * solid.diagonal();
  const double cos_tol = std::cos(options.angle_tolerance);
  std::vector<Plane> planes;
  for (const SolidEdge& e : solid.edges) {
    if (e.faces.size() != 2 || e.faces[0] == e.faces[1] || e.polyline.size() < 3) continue;
    Vec3 n;
    double d;
    if (!polyline_plane(e.polyline, tol, n, d)) continue;
    // Smooth across the curve, and both faces cross the plane at right angles along it.
    bool seam = true;
    for (std::size_t i = 0; seam && i < e.polyline.size(); ++i) {
      const Vec3 n0 = normalized(solid.geometry->closest_point(e.faces[0], e.polyline[i]).normal);
      const Vec3 n1 = normalized(solid.geometry->closest_point(e.faces[1], e.polyline[i]).normal);
      seam = dot(n0, n1) >= cos_tol && std::fabs(dot(n0, n)) <= options.angle_tolerance &&
             std::fabs(dot(n1, n)) <= options.angle_tolerance;
    }
    if (!seam) continue;
    auto same = std::find_if(planes.begin(), planes.end(), [&](const Plane& p) {
      return std::fabs(std::fabs(dot(p.n, n)) - 1) <= options.angle_tolerance && std::fabs(dot(p.n, e.polyline.front()) - p.d) <= tol;
    });
    if (same == planes.end()) {
      planes.push_back({n, d, e.polyline, {}});
      same = planes.end() - 1;
    } else {
      same->points.insert(same->points.end(), e.polyline.begin(), e.polyline.end());
    }
    if (e.v0 >= 0 && e.v0 != e.v1) ++same->degree[e.v0], ++same->degree[e.v1];
  }
  std::vector<CutSheet> out;
  for (const Plane& p : planes) {
    // The section's whole boundary must be seams: closed loops of them (each vertex on two),
    // else it would cut across faces (a fillet's arcs ending on straight edges).
    bool closed = true;
    for (const auto& [v, n] : p.degree) closed = closed && n == 2;
    if (!closed) continue;
    // The hull in the plane's frame, grown about its centroid.
    const Vec3 u = normalized(std::fabs(p.n.x) < 0.9 ? cross(p.n, Vec3{1, 0, 0}) : cross(p.n, Vec3{0, 1, 0}));
    const Vec3 v = cross(p.n, u);
    std::vector<std::array<double, 2>> q;
    for (const Vec3& x : p.points) q.push_back({dot(x, u), dot(x, v)});
    const auto h = hull(q);
    if (h.size() < 3) continue;
    double cu = 0, cv = 0, size = 0;
    for (const auto& a : h) cu += a[0], cv += a[1];
    cu /= static_cast<double>(h.size());
    cv /= static_cast<double>(h.size());
    for (const auto& a : h) size = std::max(size, std::hypot(a[0] - cu, a[1] - cv));
    CutSheet c;
    c.section = true;
    for (const auto& a : h) {
      const double s = 1 + options.margin + tol / std::max(size, 1e-300);
      const double x = cu + (a[0] - cu) * s, y = cv + (a[1] - cv) * s;
      c.directrix.push_back(p.n * p.d + u * x + v * y);
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace medmesh::subdivide
