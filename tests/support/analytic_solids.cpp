#include "support/analytic_solids.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "core/errors.hpp"

namespace medmesh::test {

namespace {

struct PlaneFace {
  int id;
  int axis;     // 0, 1, 2
  bool upper;   // at the upper bound of the axis
};

/// Exact geometry of a box: closest point on each (bounded) face rectangle.
class BoxGeometry final : public SurfaceGeometry {
 public:
  BoxGeometry(Vec3 hi) : hi_(hi) {}
  SurfacePoint closest_point(int face_id, const Vec3& p) const override {
    if (face_id < 1 || face_id > 6) throw InvalidArgument("box has no face " + std::to_string(face_id));
    int axis = (face_id - 1) / 2;
    bool upper = (face_id - 1) % 2 == 1;
    double c[3] = {p.x, p.y, p.z}, h[3] = {hi_.x, hi_.y, hi_.z};
    for (int k = 0; k < 3; ++k) c[k] = std::clamp(c[k], 0.0, h[k]);
    c[axis] = upper ? h[axis] : 0.0;
    SurfacePoint s;
    s.point = {c[0], c[1], c[2]};
    double nn[3] = {0, 0, 0};
    nn[axis] = upper ? 1 : -1;
    s.normal = {nn[0], nn[1], nn[2]};
    s.u = c[(axis + 1) % 3];
    s.v = c[(axis + 2) % 3];
    s.distance = dist(p, s.point);
    return s;
  }
  Vec3 point_at(int face_id, double u, double v, Vec3* normal) const override {
    if (face_id < 1 || face_id > 6) throw InvalidArgument("box has no face " + std::to_string(face_id));
    int axis = (face_id - 1) / 2;
    bool upper = (face_id - 1) % 2 == 1;
    double c[3], h[3] = {hi_.x, hi_.y, hi_.z};
    c[axis] = upper ? h[axis] : 0.0;
    c[(axis + 1) % 3] = u;
    c[(axis + 2) % 3] = v;
    if (normal) {
      double nn[3] = {0, 0, 0};
      nn[axis] = upper ? 1 : -1;
      *normal = {nn[0], nn[1], nn[2]};
    }
    return {c[0], c[1], c[2]};
  }

 private:
  Vec3 hi_;
};

}  // namespace

SolidPtr make_box_solid(double lx, double ly, double lz, int n) {
  auto s = std::make_shared<Solid>();
  s->id = 1;
  s->source = "analytic box";
  s->box_lo = {0, 0, 0};
  s->box_hi = {lx, ly, lz};
  s->volume = lx * ly * lz;
  const double h[3] = {lx, ly, lz};
  s->geometry = std::make_shared<BoxGeometry>(s->box_hi);

  // Vertices: id 1 + (i + 2 j + 4 k) for corner (i, j, k) in {0, 1}^3.
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) s->vertices.push_back({1 + i + 2 * j + 4 * k, {i * lx, j * ly, k * lz}});
  // Edges: along each axis a, at each of the 4 combinations of the other two coordinates.
  int eid = 1;
  for (int a = 0; a < 3; ++a) {
    int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int jb = 0; jb < 2; ++jb)
      for (int jc = 0; jc < 2; ++jc) {
        SolidEdge e;
        e.id = eid++;
        int idx0[3], idx1[3];
        idx0[a] = 0; idx1[a] = 1;
        idx0[b] = idx1[b] = jb;
        idx0[c] = idx1[c] = jc;
        e.v0 = 1 + idx0[0] + 2 * idx0[1] + 4 * idx0[2];
        e.v1 = 1 + idx1[0] + 2 * idx1[1] + 4 * idx1[2];
        e.faces = {1 + 2 * b + jb, 1 + 2 * c + jc};
        e.polyline = {s->vertices[e.v0 - 1].point, s->vertices[e.v1 - 1].point};
        e.dihedral = 3.14159265358979323846 / 2;
        s->edges.push_back(e);
      }
  }
  for (int f = 1; f <= 6; ++f) {
    SolidFace face;
    face.id = f;
    face.kind = SurfaceKind::Plane;
    int axis = (f - 1) / 2;
    face.area = h[(axis + 1) % 3] * h[(axis + 2) % 3];
    for (const auto& e : s->edges)
      if (e.faces[0] == f || e.faces[1] == f) {
        face.edges.push_back(e.id);
        for (int v : {e.v0, e.v1})
          if (std::find(face.vertices.begin(), face.vertices.end(), v) == face.vertices.end())
            face.vertices.push_back(v);
      }
    std::sort(face.vertices.begin(), face.vertices.end());
    s->faces.push_back(face);
  }

  // Conformal boundary grid: nodes keyed by integer grid coordinates (0..n on each axis).
  std::map<std::array<int, 3>, int> node_of;
  auto node = [&](std::array<int, 3> g) {
    auto [it, fresh] = node_of.emplace(g, static_cast<int>(s->boundary.nodes.size()));
    if (fresh) s->boundary.nodes.push_back({g[0] * lx / n, g[1] * ly / n, g[2] * lz / n});
    return it->second;
  };
  for (int f = 1; f <= 6; ++f) {
    int axis = (f - 1) / 2;
    bool upper = (f - 1) % 2 == 1;
    int b = (axis + 1) % 3, c = (axis + 2) % 3;  // (b, c, axis) is right-handed
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        auto g = [&](int di, int dj) {
          std::array<int, 3> q{};
          q[axis] = upper ? n : 0;
          q[b] = i + di;
          q[c] = j + dj;
          return node(q);
        };
        int a00 = g(0, 0), a10 = g(1, 0), a11 = g(1, 1), a01 = g(0, 1);
        // Counter-clockwise seen from outside: +axis side keeps (b, c) order, -axis side reverses.
        if (upper) {
          s->boundary.triangles.push_back({a00, a10, a11});
          s->boundary.triangles.push_back({a00, a11, a01});
        } else {
          s->boundary.triangles.push_back({a00, a11, a10});
          s->boundary.triangles.push_back({a00, a01, a11});
        }
        s->boundary.triangle_face.push_back(f);
        s->boundary.triangle_face.push_back(f);
      }
  }
  return s;
}

}  // namespace medmesh::test
