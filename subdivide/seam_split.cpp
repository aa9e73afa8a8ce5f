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
    const auto [u, v] = plane_axes(p.n);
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

std::vector<CutSheet> level_sections(const Solid& solid, const SeamSplitOptions& options) {
  if (!solid.geometry) throw InvalidArgument("level_sections: the solid has no surface geometry");
  if (options.angle_tolerance < 0 || options.distance_tolerance < 0 || options.margin < 0)
    throw InvalidArgument("level_sections: negative tolerance or margin");
  const double tol = options.distance_tolerance * solid.diagonal();
  const double cos_tol = std::sin(options.angle_tolerance);  // |cos| of a right angle, within the tolerance
  // Each face's exact normals at its boundary nodes (a plane's at one of them).
  std::map<int, std::vector<Vec3>> nodes = boundary_nodes_by_face(solid);
  struct FaceNormals {
    const SolidFace* face;
    std::vector<Vec3> n;
  };
  std::vector<FaceNormals> faces;
  for (const SolidFace& f : solid.faces) {
    FaceNormals fn{&f, {}};
    for (const Vec3& p : nodes[f.id]) {
      fn.n.push_back(normalized(solid.geometry->closest_point(f.id, p).normal));
      if (f.kind == SurfaceKind::Plane) break;
    }
    if (fn.n.empty()) return {};
    faces.push_back(std::move(fn));
  }
  // Candidate directions: the planar faces' normals (up to sign), by total area.
  std::vector<std::pair<double, Vec3>> dirs;
  for (const FaceNormals& f : faces) {
    if (f.face->kind != SurfaceKind::Plane) continue;
    const Vec3 n = f.n.front();
    auto it = std::find_if(dirs.begin(), dirs.end(), [&](const auto& d) { return std::fabs(dot(d.second, n)) > 1 - 1e-9; });
    if (it == dirs.end()) dirs.push_back({f.face->area, n});
    else it->first += f.face->area;
  }
  std::stable_sort(dirs.begin(), dirs.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [area, d] : dirs) {
    std::vector<double> levels;  // heights of the planar faces across d
    bool prism = true;
    for (const FaceNormals& f : faces) {
      const bool across = f.face->kind == SurfaceKind::Plane && std::fabs(dot(f.n.front(), d)) > 1 - cos_tol;
      if (across) {
        levels.push_back(dot(d, nodes[f.face->id].front()));
        continue;
      }
      for (const Vec3& n : f.n) prism = prism && std::fabs(dot(n, d)) < cos_tol;
      if (!prism) break;
    }
    if (!prism) continue;
    // The solid's extent along d and across it (in the plane's axes), in one pass.
    const auto [u, v] = plane_axes(d);
    double lo = INFINITY, hi = -INFINITY, u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
    for (const Vec3& p : solid.boundary.nodes) {
      lo = std::min(lo, dot(d, p)), hi = std::max(hi, dot(d, p));
      u0 = std::min(u0, dot(u, p)), u1 = std::max(u1, dot(u, p));
      v0 = std::min(v0, dot(v, p)), v1 = std::max(v1, dot(v, p));
    }
    std::sort(levels.begin(), levels.end());
    std::vector<double> inner;
    for (double h : levels)
      if (h > lo + tol && h < hi - tol && (inner.empty() || h > inner.back() + tol)) inner.push_back(h);
    if (inner.empty() || inner.size() > 16) return {};
    // The rectangle over the solid's extent across d, grown by the margin.
    const double gu = options.margin * (u1 - u0) + tol, gv = options.margin * (v1 - v0) + tol;
    u0 -= gu, u1 += gu, v0 -= gv, v1 += gv;
    std::vector<CutSheet> cuts;
    for (double h : inner) {
      CutSheet c;
      c.section = true;
      const Vec3 o = d * h;
      c.directrix = {o + u * u0 + v * v0, o + u * u1 + v * v0, o + u * u1 + v * v1, o + u * u0 + v * v1};
      cuts.push_back(std::move(c));
    }
    return cuts;
  }
  return {};
}

}  // namespace medmesh::subdivide
