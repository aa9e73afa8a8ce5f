#include "subdivide/kernels_2d.hpp"

#include <algorithm>
#include <cmath>

namespace medmesh::subdivide {


Vec2 KernelCurve::point_at(const Face& face, double u) const {
  if (role == CurveRole::Cut) return polyline_point_at(polyline, u);
  return face.edges[edge_index].point_at(face, t0 + (t1 - t0) * std::clamp(u, 0.0, 1.0));
}

std::vector<CurveUse> Kernel::side(int j) const {
  std::vector<CurveUse> out;
  int n = static_cast<int>(boundary.size()), k = num_sides();
  int a = corners[j], b = corners[(j + 1) % k];
  for (int i = a;; i = (i + 1) % n) {
    if (i == b && !out.empty()) break;
    out.push_back(boundary[i]);
    if (static_cast<int>(out.size()) > n) break;
  }
  return out;
}

std::vector<Vec2> Subdivision2D::use_polyline(const CurveUse& u, int min_points) const {
  const KernelCurve& c = curves[u.curve];
  std::vector<Vec2> pts;
  if (c.role == CurveRole::Cut) {
    pts = c.polyline;
    if (static_cast<int>(pts.size()) < min_points) {
      pts.clear();
      for (int i = 0; i < min_points; ++i) pts.push_back(c.point_at(*face, double(i) / (min_points - 1)));
    }
  } else {
    const ObjectEdge& e = face->edges[c.edge_index];
    int n = min_points;
    if (e.kind == CurveKind::Arc)
      n = std::max(n, 1 + static_cast<int>(std::ceil(std::abs(e.sweep * (c.t1 - c.t0)) / (3.0 * M_PI / 180.0))));
    if (e.kind == CurveKind::Polyline) n = std::max(n, static_cast<int>(e.polyline.size()));
    for (int i = 0; i < n; ++i) pts.push_back(c.point_at(*face, double(i) / (n - 1)));
  }
  pts.front() = nodes[c.node0].p;
  pts.back() = nodes[c.node1].p;
  if (u.reversed) std::reverse(pts.begin(), pts.end());
  return pts;
}

std::vector<Vec2> Subdivision2D::boundary_polygon(const std::vector<CurveUse>& uses) const {
  std::vector<Vec2> poly;
  for (const CurveUse& u : uses) {
    auto p = use_polyline(u);
    poly.insert(poly.end(), p.begin(), p.end() - 1);
  }
  return poly;
}

double Subdivision2D::total_area() const {
  double a = 0;
  for (const auto& k : kernels) a += k.area;
  return a;
}

int Subdivision2D::num_cuts() const {
  return static_cast<int>(std::count_if(curves.begin(), curves.end(),
                                        [](const KernelCurve& c) { return c.role == CurveRole::Cut; }));
}

}  // namespace medmesh::subdivide
