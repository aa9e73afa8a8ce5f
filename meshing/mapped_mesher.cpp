#include "meshing/mapped_mesher.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>
#include <set>

#include "core/errors.hpp"
#include "meshing/cell_topology.hpp"
#include "meshing/quality.hpp"

namespace medmesh::meshing {
namespace {

// Corners of the logical cube, index i + 2 j + 4 k, and its edges and sides.
struct Cube {
  std::array<int, 8> corner{};        // vertex ids
  std::array<int, 6> side{};          // face ids, index 2 d + s (direction d, side s = 0/1)
};

const SolidEdge* edge_between(const Solid& s, int a, int b) {
  const SolidEdge* found = nullptr;
  for (const SolidEdge& e : s.edges)
    if ((e.v0 == a && e.v1 == b) || (e.v0 == b && e.v1 == a)) {
      if (found) return nullptr;  // two edges between the same corners: not a cube
      found = &e;
    }
  return found;
}

std::string build_cube(const Solid& s, Cube& c) {
  if (s.vertices.size() != 8 || s.edges.size() != 12 || s.faces.size() != 6)
    return std::to_string(s.faces.size()) + " faces, " + std::to_string(s.edges.size()) + " edges, " +
           std::to_string(s.vertices.size()) + " vertices (a logical cube has 6, 12, 8)";
  std::map<int, std::vector<int>> nb;
  for (const SolidEdge& e : s.edges) {
    if (e.v0 < 0 || e.v1 < 0 || e.v0 == e.v1) return "edge " + std::to_string(e.id) + " is closed";
    if (e.faces.size() != 2 || e.faces[0] == e.faces[1]) return "edge " + std::to_string(e.id) + " is a seam";
    nb[e.v0].push_back(e.v1);
    nb[e.v1].push_back(e.v0);
  }
  for (const auto& [v, n] : nb)
    if (n.size() != 3) return "vertex " + std::to_string(v) + " has " + std::to_string(n.size()) + " edges (not 3)";
  for (const SolidFace& f : s.faces)
    if (f.edges.size() != 4) return "face " + std::to_string(f.id) + " has " + std::to_string(f.edges.size()) + " edges (not 4)";
  auto adjacent = [&](int a, int b) { return std::count(nb[a].begin(), nb[a].end(), b) > 0; };
  auto common = [&](int a, int b, int not_this) {
    for (int x : nb[a])
      if (x != not_this && adjacent(b, x)) return x;
    return -1;
  };
  c.corner[0] = s.vertices[0].id;
  c.corner[1] = nb[c.corner[0]][0];
  c.corner[2] = nb[c.corner[0]][1];
  c.corner[4] = nb[c.corner[0]][2];
  c.corner[3] = common(c.corner[1], c.corner[2], c.corner[0]);
  c.corner[5] = common(c.corner[1], c.corner[4], c.corner[0]);
  c.corner[6] = common(c.corner[2], c.corner[4], c.corner[0]);
  c.corner[7] = c.corner[3] < 0 ? -1 : common(c.corner[3], c.corner[5], c.corner[1]);
  std::set<int> distinct(c.corner.begin(), c.corner.end());
  if (distinct.size() != 8 || distinct.count(-1)) return "its vertices and edges do not form a cube";
  for (int a = 0; a < 8; ++a)
    for (int d = 0; d < 3; ++d)
      if (!(a & (1 << d)) && !edge_between(s, c.corner[static_cast<std::size_t>(a)], c.corner[static_cast<std::size_t>(a | (1 << d))]))
        return "its vertices and edges do not form a cube";
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      std::set<int> want;
      for (int a = 0; a < 8; ++a)
        if (((a >> d) & 1) == side) want.insert(c.corner[static_cast<std::size_t>(a)]);
      int face = -1;
      for (const SolidFace& f : s.faces) {
        const std::set<int> fv(f.vertices.begin(), f.vertices.end());
        if (fv == want) {
          if (face >= 0) return "two faces have the same corners";
          face = f.id;
        }
      }
      if (face < 0) return "a side of the cube is not one face";
      c.side[static_cast<std::size_t>(2 * d + side)] = face;
    }
  return {};
}

Vec3 vertex_point(const Solid& s, int id) { return s.vertices[static_cast<std::size_t>(s.vertex_index(id))].point; }

}  // namespace

std::string logical_cube_problem(const Solid& solid) {
  Cube c;
  return build_cube(solid, c);
}

Mesh mapped_mesh(const Solid& solid, const MappedMeshOptions& options) {
  if (!(options.size > 0) || !std::isfinite(options.size)) throw InvalidArgument("mapped_mesh: the size must be positive");
  if (!solid.geometry) throw InvalidArgument("mapped_mesh: the solid has no geometry");
  Cube cube;
  if (const std::string why = build_cube(solid, cube); !why.empty())
    throw InputError("mapped_mesh: volume " + std::to_string(solid.id) + " is not a logical cube: " + why);
  auto corner = [&](int i, int j, int k) { return cube.corner[static_cast<std::size_t>(i + 2 * j + 4 * k)]; };
  auto polyline_length = [](const std::vector<Vec3>& p) {
    double l = 0;
    for (std::size_t i = 0; i + 1 < p.size(); ++i) l += dist(p[i], p[i + 1]);
    return l;
  };
  // Interval counts: the same on the 4 parallel edges of a direction, from the longest, or from
  // an edge with given nodes.
  std::array<int, 3> n{};
  auto given = [&](const SolidEdge& e) -> const std::vector<Vec3>* {
    const auto it = options.edge_nodes.find(e.id);
    return it != options.edge_nodes.end() && it->second.size() >= 2 ? &it->second : nullptr;
  };
  for (int d = 0; d < 3; ++d) {
    int fixed = 0;
    for (int a = 0; a < 8 && !fixed; ++a)
      if (!(a & (1 << d)))
        if (const auto* g = given(*edge_between(solid, cube.corner[static_cast<std::size_t>(a)], cube.corner[static_cast<std::size_t>(a | (1 << d))])))
          fixed = static_cast<int>(g->size()) - 1;
    if (fixed > 0) {
      n[static_cast<std::size_t>(d)] = fixed;
      continue;
    }
    double longest = 0;
    for (int a = 0; a < 8; ++a)
      if (!(a & (1 << d)))
        longest = std::max(longest, polyline_length(edge_between(solid, cube.corner[static_cast<std::size_t>(a)],
                                                                 cube.corner[static_cast<std::size_t>(a | (1 << d))])->polyline));
    n[static_cast<std::size_t>(d)] = std::max(1, static_cast<int>(std::lround(longest / options.size)));
  }
  const int ni = n[0], nj = n[1], nk = n[2];
  auto at = [&](int i, int j, int k) {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(ni + 1) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(nj + 1) * static_cast<std::size_t>(k));
  };
  std::vector<Vec3> X(at(ni, nj, nk) + 1);
  const SurfaceGeometry& geo = *solid.geometry;

  // Edges: even spacing along the polyline, pulled onto the curve by alternate projections on its faces.
  for (int a = 0; a < 8; ++a)
    for (int d = 0; d < 3; ++d) {
      if (a & (1 << d)) continue;
      const int b = a | (1 << d);
      const int va = cube.corner[static_cast<std::size_t>(a)], vb = cube.corner[static_cast<std::size_t>(b)];
      const SolidEdge& e = *edge_between(solid, va, vb);
      std::vector<Vec3> p = e.polyline;
      if (e.v0 != va) std::reverse(p.begin(), p.end());
      const double len = polyline_length(p);
      const int m = n[static_cast<std::size_t>(d)];
      std::array<int, 3> ijk{a & 1, (a >> 1) & 1, (a >> 2) & 1};
      for (int& x : ijk) x = x ? n[static_cast<std::size_t>(&x - ijk.data())] : 0;
      const std::vector<Vec3>* g = given(e);
      if (g && static_cast<int>(g->size()) != m + 1) g = nullptr;  // another count: even spacing
      std::size_t seg = 0;
      double done = 0;
      for (int t = 0; t <= m; ++t) {
        std::array<int, 3> q = ijk;
        q[static_cast<std::size_t>(d)] = t;
        Vec3 x;
        if (g) {
          x = (*g)[e.v0 == va ? static_cast<std::size_t>(t) : static_cast<std::size_t>(m - t)];
        } else if (t == 0) {
          x = vertex_point(solid, va);
        } else if (t == m) {
          x = vertex_point(solid, vb);
        } else {
          const double target = len * t / m;
          while (seg + 2 < p.size() && done + dist(p[seg], p[seg + 1]) < target) done += dist(p[seg], p[seg + 1]), ++seg;
          const double l = dist(p[seg], p[seg + 1]);
          x = p[seg] + (p[seg + 1] - p[seg]) * (l > 0 ? std::clamp((target - done) / l, 0.0, 1.0) : 0.0);
          for (int it = 0; it < 3; ++it)
            for (int f : e.faces) x = geo.closest_point(f, x).point;
        }
        X[at(q[0], q[1], q[2])] = x;
      }
    }
  // Sides: 2D transfinite interpolation of their edges, projected on the face.
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      const int p = (d + 1) % 3, q = (d + 2) % 3;
      const int np = n[static_cast<std::size_t>(p)], nq = n[static_cast<std::size_t>(q)];
      auto idx = [&](int a, int b) {
        std::array<int, 3> ijk{};
        ijk[static_cast<std::size_t>(d)] = side ? n[static_cast<std::size_t>(d)] : 0;
        ijk[static_cast<std::size_t>(p)] = a;
        ijk[static_cast<std::size_t>(q)] = b;
        return at(ijk[0], ijk[1], ijk[2]);
      };
      const int face = cube.side[static_cast<std::size_t>(2 * d + side)];
      for (int a = 1; a < np; ++a)
        for (int b = 1; b < nq; ++b) {
          const double u = static_cast<double>(a) / np, v = static_cast<double>(b) / nq;
          const Vec3 x = (1 - u) * X[idx(0, b)] + u * X[idx(np, b)] + (1 - v) * X[idx(a, 0)] + v * X[idx(a, nq)] -
                         ((1 - u) * (1 - v) * X[idx(0, 0)] + u * (1 - v) * X[idx(np, 0)] + (1 - u) * v * X[idx(0, nq)] +
                          u * v * X[idx(np, nq)]);
          X[idx(a, b)] = geo.closest_point(face, x).point;
        }
    }
  // Interior: the Boolean sum of the face projectors.
  for (int k = 1; k < nk; ++k)
    for (int j = 1; j < nj; ++j)
      for (int i = 1; i < ni; ++i) {
        const double u = static_cast<double>(i) / ni, v = static_cast<double>(j) / nj, w = static_cast<double>(k) / nk;
        const double U[2] = {1 - u, u}, V[2] = {1 - v, v}, W[2] = {1 - w, w};
        const int I[2] = {0, ni}, J[2] = {0, nj}, K[2] = {0, nk};
        Vec3 x{};
        for (int s = 0; s < 2; ++s) x = x + U[s] * X[at(I[s], j, k)] + V[s] * X[at(i, J[s], k)] + W[s] * X[at(i, j, K[s])];
        for (int s = 0; s < 2; ++s)
          for (int t = 0; t < 2; ++t)
            x = x - U[s] * V[t] * X[at(I[s], J[t], k)] - U[s] * W[t] * X[at(I[s], j, K[t])] - V[s] * W[t] * X[at(i, J[s], K[t])];
        for (int s = 0; s < 2; ++s)
          for (int t = 0; t < 2; ++t)
            for (int r = 0; r < 2; ++r) x = x + U[s] * V[t] * W[r] * X[at(I[s], J[t], K[r])];
        X[at(i, j, k)] = x;
      }

  Mesh m;
  m.dimension = 3;
  m.nodes = X;
  // Right-handed logical axes give positive hexes in Gmsh order; otherwise mirror j.
  const Vec3 c0 = vertex_point(solid, corner(0, 0, 0));
  const bool right = dot(cross(vertex_point(solid, corner(1, 0, 0)) - c0, vertex_point(solid, corner(0, 1, 0)) - c0),
                         vertex_point(solid, corner(0, 0, 1)) - c0) > 0;
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        std::array<int, 8> h{};
        for (int l = 0; l < 2; ++l) {
          const std::array<int, 4> q = right ? std::array<int, 4>{static_cast<int>(at(i, j, k + l)), static_cast<int>(at(i + 1, j, k + l)),
                                                                  static_cast<int>(at(i + 1, j + 1, k + l)), static_cast<int>(at(i, j + 1, k + l))}
                                             : std::array<int, 4>{static_cast<int>(at(i, j, k + l)), static_cast<int>(at(i, j + 1, k + l)),
                                                                  static_cast<int>(at(i + 1, j + 1, k + l)), static_cast<int>(at(i + 1, j, k + l))};
          for (int r = 0; r < 4; ++r) h[static_cast<std::size_t>(4 * l + r)] = q[static_cast<std::size_t>(r)];
        }
        m.add_cell(CellType::Hex8, h, options.kernel);
      }
  for (std::size_t c = 0; c < m.num_cells(); ++c)
    if (!(cell_scaled_jacobian(m, c) > 0))
      throw InternalError("mapped_mesh: hex " + std::to_string(c) + " of volume " + std::to_string(solid.id) + " is inverted");
  // Boundary facets: the outward faces of the hexes that lie on a side (all nodes on it).
  auto logical = [&](int node) {
    const int i = node % (ni + 1), j = (node / (ni + 1)) % (nj + 1), k = node / ((ni + 1) * (nj + 1));
    return std::array<int, 3>{i, j, k};
  };
  std::vector<int> ids;
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    const auto cell = m.cell(c);
    for (const LocalFacet& f : local_facets(CellType::Hex8)) {
      ids.clear();
      for (int r = 0; r < f.n; ++r) ids.push_back(cell[static_cast<std::size_t>(f.v[static_cast<std::size_t>(r)])]);
      for (int d = 0; d < 3; ++d)
        for (int side = 0; side < 2; ++side) {
          const int value = side ? n[static_cast<std::size_t>(d)] : 0;
          if (std::all_of(ids.begin(), ids.end(), [&](int v) { return logical(v)[static_cast<std::size_t>(d)] == value; }))
            m.add_facet(CellType::Quad4, ids, cube.side[static_cast<std::size_t>(2 * d + side)]);
        }
    }
  }
  return m;
}

}  // namespace medmesh::meshing
