#include "support/analytic_solids.hpp"

#include <cmath>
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

namespace medmesh::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Unit vector in the xy plane from the z axis towards p (x if p is on the axis).
Vec3 radial(const Vec3& p) {
  double l = std::hypot(p.x, p.y);
  return l > 0 ? Vec3{p.x / l, p.y / l, 0} : Vec3{1, 0, 0};
}

class CylinderGeometry final : public SurfaceGeometry {
 public:
  CylinderGeometry(double r, double h) : r_(r), h_(h) {}
  SurfacePoint closest_point(int face_id, const Vec3& p) const override {
    SurfacePoint s;
    Vec3 e = radial(p);
    double rho = std::hypot(p.x, p.y);
    if (face_id == 1) {
      double z = std::clamp(p.z, 0.0, h_);
      s.point = Vec3{e.x * r_, e.y * r_, z};
      s.normal = e;
      s.u = std::atan2(e.y, e.x);
      s.v = z;
    } else if (face_id == 2 || face_id == 3) {
      double z = face_id == 2 ? 0.0 : h_;
      double rr = std::min(rho, r_);
      s.point = Vec3{e.x * rr, e.y * rr, z};
      s.normal = Vec3{0, 0, face_id == 2 ? -1.0 : 1.0};
      s.u = s.point.x;
      s.v = s.point.y;
    } else {
      throw InvalidArgument("cylinder has no face " + std::to_string(face_id));
    }
    s.distance = dist(p, s.point);
    return s;
  }
  Vec3 point_at(int face_id, double u, double v, Vec3* normal) const override {
    if (face_id == 1) {
      if (normal) *normal = {std::cos(u), std::sin(u), 0};
      return {r_ * std::cos(u), r_ * std::sin(u), v};
    }
    if (face_id == 2 || face_id == 3) {
      if (normal) *normal = {0, 0, face_id == 2 ? -1.0 : 1.0};
      return {u, v, face_id == 2 ? 0.0 : h_};
    }
    throw InvalidArgument("cylinder has no face " + std::to_string(face_id));
  }

 private:
  double r_, h_;
};

class SphereGeometry final : public SurfaceGeometry {
 public:
  explicit SphereGeometry(double r) : r_(r) {}
  SurfacePoint closest_point(int face_id, const Vec3& p) const override {
    if (face_id != 1) throw InvalidArgument("sphere has no face " + std::to_string(face_id));
    SurfacePoint s;
    double l = norm(p);
    s.normal = l > 0 ? p / l : Vec3{1, 0, 0};
    s.point = s.normal * r_;
    s.u = std::atan2(s.normal.y, s.normal.x);
    s.v = std::asin(std::clamp(s.normal.z, -1.0, 1.0));
    s.distance = dist(p, s.point);
    return s;
  }
  Vec3 point_at(int face_id, double u, double v, Vec3* normal) const override {
    if (face_id != 1) throw InvalidArgument("sphere has no face " + std::to_string(face_id));
    Vec3 n{std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v)};
    if (normal) *normal = n;
    return n * r_;
  }

 private:
  double r_;
};

class TorusGeometry final : public SurfaceGeometry {
 public:
  TorusGeometry(double big, double small) : R_(big), r_(small) {}
  SurfacePoint closest_point(int face_id, const Vec3& p) const override {
    if (face_id != 1) throw InvalidArgument("torus has no face " + std::to_string(face_id));
    Vec3 e = radial(p);
    Vec3 c = e * R_;  // nearest point of the core circle
    Vec3 d = p - c;
    double l = norm(d);
    SurfacePoint s;
    s.normal = l > 0 ? d / l : e;
    s.point = c + s.normal * r_;
    s.u = std::atan2(e.y, e.x);
    s.v = std::atan2(s.normal.z, dot(s.normal, e));
    s.distance = dist(p, s.point);
    return s;
  }
  Vec3 point_at(int face_id, double u, double v, Vec3* normal) const override {
    if (face_id != 1) throw InvalidArgument("torus has no face " + std::to_string(face_id));
    Vec3 e{std::cos(u), std::sin(u), 0};
    Vec3 n = e * std::cos(v) + Vec3{0, 0, std::sin(v)};
    if (normal) *normal = n;
    return e * R_ + n * r_;
  }

 private:
  double R_, r_;
};

/// Builds a boundary mesh from parametric quads, merging nodes at the same position.
struct MeshBuilder {
  BoundaryMesh& m;
  std::map<std::array<long long, 3>, int> ids;
  double q;
  int node(const Vec3& p) {
    std::array<long long, 3> k{std::llround(p.x / q), std::llround(p.y / q), std::llround(p.z / q)};
    auto [it, fresh] = ids.emplace(k, static_cast<int>(m.nodes.size()));
    if (fresh) m.nodes.push_back(p);
    return it->second;
  }
  /// Triangle (a, b, c) as given (counter-clockwise seen from outside), unless degenerate.
  void tri(const Vec3& a, const Vec3& b, const Vec3& c, int face) {
    int i = node(a), j = node(b), k = node(c);
    if (i == j || j == k || i == k) return;
    m.triangles.push_back({i, j, k});
    m.triangle_face.push_back(face);
  }
  /// A parametric grid: f(u, v) over [0, 1]^2 with nu x nv cells, (u, v, outward) right-handed.
  template <class F>
  void grid(F f, int nu, int nv, int face) {
    for (int i = 0; i < nu; ++i)
      for (int j = 0; j < nv; ++j) {
        double u0 = double(i) / nu, u1 = double(i + 1) / nu, v0 = double(j) / nv, v1 = double(j + 1) / nv;
        tri(f(u0, v0), f(u1, v0), f(u1, v1), face);
        tri(f(u0, v0), f(u1, v1), f(u0, v1), face);
      }
  }
};

std::shared_ptr<Solid> bare_solid(const char* name, Vec3 lo, Vec3 hi, double volume) {
  auto s = std::make_shared<Solid>();
  s->id = 1;
  s->source = name;
  s->box_lo = lo;
  s->box_hi = hi;
  s->volume = volume;
  return s;
}

}  // namespace

SolidPtr make_cylinder_solid(double r, double h, int n) {
  auto s = bare_solid("analytic cylinder", {-r, -r, 0}, {r, r, h}, kPi * r * r * h);
  s->geometry = std::make_shared<CylinderGeometry>(r, h);
  s->faces = {{1, SurfaceKind::Cylinder, {1, 2}, {}, 2 * kPi * r * h},
              {2, SurfaceKind::Plane, {1}, {}, kPi * r * r},
              {3, SurfaceKind::Plane, {2}, {}, kPi * r * r}};
  for (int k = 0; k < 2; ++k) {
    SolidEdge e;
    e.id = k + 1;
    e.faces = {1, k == 0 ? 2 : 3};
    for (int i = 0; i <= n; ++i) {
      double t = 2 * kPi * i / n;
      e.polyline.push_back({r * std::cos(t), r * std::sin(t), k == 0 ? 0.0 : h});
    }
    e.dihedral = kPi / 2;
    s->edges.push_back(e);
  }
  MeshBuilder b{s->boundary, {}, 1e-9 * (r + h)};
  int nz = std::max(1, static_cast<int>(std::ceil(h / (2 * kPi * r / n))));
  int nr = std::max(1, n / 6);
  b.grid([&](double u, double v) { double t = 2 * kPi * u; return Vec3{r * std::cos(t), r * std::sin(t), h * v}; }, n, nz, 1);
  // Discs: rings; the top counter-clockwise seen from +z, the bottom from -z.
  b.grid([&](double u, double v) { double t = 2 * kPi * u, rr = r * (1 - v); return Vec3{rr * std::cos(t), rr * std::sin(t), h}; }, n, nr, 3);
  b.grid([&](double u, double v) { double t = -2 * kPi * u, rr = r * (1 - v); return Vec3{rr * std::cos(t), rr * std::sin(t), 0}; }, n, nr, 2);
  return s;
}

SolidPtr make_sphere_solid(double r, int n) {
  auto s = bare_solid("analytic sphere", {-r, -r, -r}, {r, r, r}, 4.0 / 3.0 * kPi * r * r * r);
  s->geometry = std::make_shared<SphereGeometry>(r);
  s->faces = {{1, SurfaceKind::Sphere, {}, {}, 4 * kPi * r * r}};
  MeshBuilder b{s->boundary, {}, 1e-9 * r};
  b.grid([&](double u, double v) {
    double t = 2 * kPi * u, phi = -kPi / 2 + kPi * v;
    return Vec3{r * std::cos(phi) * std::cos(t), r * std::cos(phi) * std::sin(t), r * std::sin(phi)};
  }, n, n / 2, 1);
  return s;
}

SolidPtr make_torus_solid(double big_r, double small_r, int n) {
  double o = big_r + small_r;
  auto s = bare_solid("analytic torus", {-o, -o, -small_r}, {o, o, small_r}, 2 * kPi * kPi * big_r * small_r * small_r);
  s->geometry = std::make_shared<TorusGeometry>(big_r, small_r);
  s->faces = {{1, SurfaceKind::Torus, {}, {}, 4 * kPi * kPi * big_r * small_r}};
  MeshBuilder b{s->boundary, {}, 1e-9 * o};
  int nv = std::max(8, static_cast<int>(n * small_r / big_r));
  b.grid([&](double u, double v) {
    double t = 2 * kPi * u, w = 2 * kPi * v;
    Vec3 e{std::cos(t), std::sin(t), 0};
    return e * (big_r + small_r * std::cos(w)) + Vec3{0, 0, small_r * std::sin(w)};
  }, n, nv, 1);
  return s;
}

}  // namespace medmesh::test
