#include "support/box_medial.hpp"

#include <algorithm>
#include <array>

#include "support/analytic_solids.hpp"

namespace medmesh::test {
namespace {

ObjectRef F(int id) { return {EntityKind::Face, id}; }

struct Builder {
  MedialObject& mo;
  double L, W, H;

  // Distance to the box boundary: the radius at a point of the medial surface.
  double radius(Vec3 p) const { return std::max(0.0, std::min({p.x, L - p.x, p.y, W - p.y, p.z, H - p.z})); }

  int vertex(Vec3 p, std::vector<ObjectRef> defining) {
    MedialVertex v;
    v.point = p;
    v.radius = radius(p);
    v.defining = std::move(defining);
    mo.vertices.push_back(v);
    return static_cast<int>(mo.vertices.size()) - 1;
  }

  int edge(int v0, int v1, std::vector<ObjectRef> defining, bool primary, int m) {
    MedialEdge e;
    e.v0 = v0;
    e.v1 = v1;
    e.primary = primary;
    e.kind = BisectorKind::Line;
    e.defining = std::move(defining);
    Vec3 a = mo.vertices[v0].point, b = mo.vertices[v1].point;
    for (int i = 0; i <= m; ++i) {
      Vec3 p = i == 0 ? a : i == m ? b : a + (b - a) * (double(i) / m);
      e.geometry.push_back({p, radius(p)});
    }
    mo.edges.push_back(e);
    int id = static_cast<int>(mo.edges.size()) - 1;
    mo.vertices[v0].edges.push_back(id);
    mo.vertices[v1].edges.push_back(id);
    return id;
  }

  // A planar sheet over 3 or 4 corners (in order), triangulated by an n x n grid.
  int face(std::vector<Vec3> c, std::vector<ObjectRef> defining, bool primary, std::vector<int> edges, int n) {
    MedialFace f;
    f.primary = primary;
    f.defining = std::move(defining);
    f.edges = std::move(edges);
    if (c.size() == 4) {
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          double s = double(i) / n, t = double(j) / n;
          Vec3 p = c[0] * ((1 - s) * (1 - t)) + c[1] * (s * (1 - t)) + c[2] * (s * t) + c[3] * ((1 - s) * t);
          f.points.push_back({p, radius(p)});
        }
      auto id = [n](int i, int j) { return j * (n + 1) + i; };
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          f.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
          f.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    } else {
      // Triangle: points c0 + (c1 - c0) i / n + (c2 - c0) j / n, i + j <= n.
      std::vector<std::vector<int>> id(n + 1, std::vector<int>(n + 1, -1));
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i + j <= n; ++i) {
          Vec3 p = c[0] + (c[1] - c[0]) * (double(i) / n) + (c[2] - c[0]) * (double(j) / n);
          id[i][j] = static_cast<int>(f.points.size());
          f.points.push_back({p, radius(p)});
        }
      for (int j = 0; j < n; ++j)
        for (int i = 0; i + j < n; ++i) {
          f.triangles.push_back({id[i][j], id[i + 1][j], id[i][j + 1]});
          if (i + j + 1 < n) f.triangles.push_back({id[i + 1][j], id[i + 1][j + 1], id[i][j + 1]});
        }
    }
    mo.faces.push_back(std::move(f));
    return static_cast<int>(mo.faces.size()) - 1;
  }
};

}  // namespace

BoxMedial make_box_medial(double L, double W, double H, int n, int m) {
  BoxMedial out;
  out.L = L;
  out.W = W;
  out.H = H;
  MedialObject& mo = out.mo;
  mo.dimension = 3;
  mo.solid = make_box_solid(L, W, H);
  mo.tolerance = 1e-12 * mo.solid->diagonal();
  Builder b{mo, L, W, H};
  const double h = H / 2;
  const double xs[2] = {0, L}, ys[2] = {0, W}, zs[2] = {0, H};
  const double as[2] = {h, L - h}, bs[2] = {h, W - h};
  auto xface = [](int i) { return F(1 + i); };
  auto yface = [](int j) { return F(3 + j); };
  auto zface = [](int k) { return F(5 + k); };

  // Medial vertices: the 4 inner ones (four nearest faces), then the 8 box corners (radius 0).
  int inner[2][2], corner[2][2][2];
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) inner[i][j] = b.vertex({as[i], bs[j], h}, {xface(i), yface(j), zface(0), zface(1)});
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i)
        corner[i][j][k] = b.vertex({xs[i], ys[j], zs[k]}, {{EntityKind::Vertex, 1 + i + 2 * j + 4 * k}});
  out.inner_vertex = inner[0][0];

  // Medial edges: the primary sheet's sides, then the corner edges.
  int side_y[2], side_x[2], cedge[2][2][2];
  for (int i = 0; i < 2; ++i) side_y[i] = b.edge(inner[i][0], inner[i][1], {xface(i), zface(0), zface(1)}, true, m);
  for (int j = 0; j < 2; ++j) side_x[j] = b.edge(inner[0][j], inner[1][j], {yface(j), zface(0), zface(1)}, true, m);
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i)
        cedge[i][j][k] = b.edge(corner[i][j][k], inner[i][j], {xface(i), yface(j), zface(k)}, false, m);
  out.side_edge_y = side_y[0];
  out.side_edge_x = side_x[0];
  out.corner_edge = cedge[0][0][0];

  // Medial faces.
  out.primary_face = b.face({{h, h, h}, {L - h, h, h}, {L - h, W - h, h}, {h, W - h, h}}, {zface(0), zface(1)}, true,
                            {side_y[0], side_y[1], side_x[0], side_x[1]}, n);
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 2; ++i) {  // flaps to the edges along y
      int f = b.face({{xs[i], 0, zs[k]}, {as[i], h, h}, {as[i], W - h, h}, {xs[i], W, zs[k]}}, {xface(i), zface(k)},
                     false, {cedge[i][0][k], side_y[i], cedge[i][1][k]}, n);
      if (i == 0 && k == 0) out.y_edge_flap = f;
    }
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j) {  // flaps to the edges along x
      int f = b.face({{0, ys[j], zs[k]}, {h, bs[j], h}, {L - h, bs[j], h}, {L, ys[j], zs[k]}}, {yface(j), zface(k)},
                     false, {cedge[0][j][k], side_x[j], cedge[1][j][k]}, n);
      if (j == 0 && k == 0) out.x_edge_flap = f;
    }
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {  // flaps to the edges along z
      int f = b.face({{xs[i], ys[j], 0}, {as[i], bs[j], h}, {xs[i], ys[j], H}}, {xface(i), yface(j)}, false,
                     {cedge[i][j][0], cedge[i][j][1]}, n);
      if (i == 0 && j == 0) out.z_edge_flap = f;
    }
  for (std::size_t f = 0; f < mo.faces.size(); ++f)
    for (int e : mo.faces[f].edges) mo.edges[e].faces.push_back(static_cast<int>(f));

  // Touching points of the vertices: the closest point on each defining face.
  for (MedialVertex& v : mo.vertices)
    for (const ObjectRef& d : v.defining) {
      TouchingPoint t;
      t.entity = d;
      if (d.kind == EntityKind::Face) {
        SurfacePoint sp = mo.solid->geometry->closest_point(d.id, v.point);
        t.point = sp.point;
        t.parameter = sp.u;
        t.parameter_v = sp.v;
      } else {
        t.point = v.point;
      }
      v.touching.push_back(t);
    }
  mo.build_index();
  return out;
}

}  // namespace medmesh::test
