// The tet mesher (meshing/tet_mesher.hpp): boxes of triangles and of quads (pyramids), a cavity,
// star-shaped random polyhedra, bad boundaries, a solid, and a round trip through the writers read
// back by meshio (Debian's /usr/bin/python3). Every result is checked against invariants computed
// here: enclosed volume, face sharing, kept boundary, positive cells.
#include <gtest/gtest.h>

#include <set>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "meshing/cell_topology.hpp"
#include "meshing/mesh.hpp"
#include "meshing/mesh_writers.hpp"
#include "meshing/quality.hpp"
#include "meshing/tet_mesher.hpp"
#include "support/analytic_solids.hpp"

namespace medmesh::meshing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ------------------------------------------------------------------ inputs

// Adds the surface of the box lo..hi to m, every face an n x n grid, shared nodes; face entity
// ids as Gmsh's addBox (1..6: x-, x+, y-, y+, z-, z+) plus entity_offset. Faces whose bit is set
// in quad_faces (bit = id - 1) are quads, the others triangles. inward = true flips every facet
// (a cavity's shell, oriented out of the material).
void add_box(Mesh& m, Vec3 lo, Vec3 hi, int n, unsigned quad_faces, bool inward = false, int entity_offset = 0) {
  std::map<std::array<int, 3>, int> node;
  auto id = [&](std::array<int, 3> g) {
    auto [it, fresh] = node.try_emplace(g, -1);
    if (fresh) {
      const double t[3] = {double(g[0]) / n, double(g[1]) / n, double(g[2]) / n};
      it->second = m.add_node({lo.x + (hi.x - lo.x) * t[0], lo.y + (hi.y - lo.y) * t[1], lo.z + (hi.z - lo.z) * t[2]});
    }
    return it->second;
  };
  for (int a = 0; a < 3; ++a)
    for (int side = 0; side < 2; ++side) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      const int entity = 2 * a + side + 1;
      const bool quads = quad_faces >> (entity - 1) & 1;
      for (int u = 0; u < n; ++u)
        for (int v = 0; v < n; ++v) {
          std::array<std::array<int, 3>, 4> g;
          const int uv[4][2] = {{u, v}, {u + 1, v}, {u + 1, v + 1}, {u, v + 1}};
          for (int k = 0; k < 4; ++k) {
            g[k][a] = side * n;
            g[k][b] = uv[k][0];
            g[k][c] = uv[k][1];
          }
          // (u, v) runs along (b, c): normal +e_a; reversed on the low side, and for a cavity.
          std::array<int, 4> q{id(g[0]), id(g[1]), id(g[2]), id(g[3])};
          if ((side == 0) != inward) std::reverse(q.begin(), q.end());
          if (quads) {
            m.add_facet(CellType::Quad4, q, entity + entity_offset);
          } else {
            const std::array<int, 3> t1{q[0], q[1], q[2]}, t2{q[0], q[2], q[3]};
            m.add_facet(CellType::Tri3, t1, entity + entity_offset);
            m.add_facet(CellType::Tri3, t2, entity + entity_offset);
          }
        }
    }
}

Mesh box(Vec3 lo, Vec3 hi, int n, unsigned quad_faces = 0) {
  Mesh m;
  m.dimension = 3;
  add_box(m, lo, hi, n, quad_faces);
  return m;
}

// Star-shaped polyhedron: an icosphere (subdivided `level` times) with every vertex moved to a
// random radius in [0.7, 1.3]; star-shaped around the origin, so never self-intersecting.
Mesh random_star(unsigned seed, int level) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
                                       {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (auto& p : v) p = normalized(p);
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto m = [&](int a, int b) {
      auto [it, fresh] = mid.try_emplace({std::min(a, b), std::max(a, b)}, -1);
      if (fresh) {
        it->second = static_cast<int>(v.size());
        v.push_back(normalized(v[a] + v[b]));
      }
      return it->second;
    };
    std::vector<std::array<int, 3>> g;
    for (auto [a, b, c] : f) {
      const int ab = m(a, b), bc = m(b, c), ca = m(c, a);
      g.push_back({a, ab, ca});
      g.push_back({b, bc, ab});
      g.push_back({c, ca, bc});
      g.push_back({ab, bc, ca});
    }
    f = g;
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> r(0.7, 1.3);
  Mesh out;
  out.dimension = 3;
  for (const auto& p : v) out.add_node(p * r(rng));
  for (std::size_t i = 0; i < f.size(); ++i) {
    // Outward: the icosahedron's faces are counter-clockwise seen from outside.
    out.add_facet(CellType::Tri3, f[i], static_cast<int>(i % 7));
  }
  return out;
}

double enclosed_volume(const Mesh& m) {
  double v = 0;
  for (std::size_t f = 0; f < m.num_facets(); ++f) {
    const auto ids = m.facet(f);
    for (std::size_t i = 1; i + 1 < ids.size(); ++i)
      v += dot(m.nodes[ids[0]], cross(m.nodes[ids[i]], m.nodes[ids[i + 1]])) / 6;
  }
  return v;
}

double cell_volume(const Mesh& m, std::size_t c) {
  const auto ids = m.cell(c);
  auto tet = [&](int a, int b, int d, int e) {
    const Vec3 p = m.nodes[ids[a]];
    return dot(m.nodes[ids[b]] - p, cross(m.nodes[ids[d]] - p, m.nodes[ids[e]] - p)) / 6;
  };
  if (m.cell_types[c] == CellType::Tet4) return tet(0, 1, 2, 3);
  if (m.cell_types[c] == CellType::Pyramid5) return tet(0, 1, 2, 4) + tet(0, 2, 3, 4);
  ADD_FAILURE() << "unexpected cell type " << to_string(m.cell_types[c]);
  return 0;
}

// ------------------------------------------------------------------ invariants

// Everything mesh_volume_tets promises, checked from scratch on (input, output).
void expect_valid(const Mesh& in, const Mesh& out, const TetMeshStats& st, int kernel = 0) {
  ASSERT_EQ(out.dimension, 3);
  ASSERT_GE(out.nodes.size(), in.nodes.size());
  for (std::size_t v = 0; v < in.nodes.size(); ++v) ASSERT_EQ(out.nodes[v], in.nodes[v]) << "node " << v;
  ASSERT_EQ(out.facet_types, in.facet_types);
  ASSERT_EQ(out.facet_nodes, in.facet_nodes);
  ASSERT_EQ(out.facet_entity, in.facet_entity);

  std::size_t quads = 0;
  std::map<FacetKey, int> quad_facets;
  for (std::size_t f = 0; f < in.num_facets(); ++f)
    if (in.facet_types[f] == CellType::Quad4) ++quads, quad_facets[facet_key(in.facet(f))] = 0;

  double volume = 0;
  std::size_t tets = 0, pyramids = 0;
  double min_dihedral = INFINITY;
  std::map<FacetKey, int> uses;
  for (std::size_t c = 0; c < out.num_cells(); ++c) {
    const CellType t = out.cell_types[c];
    ASSERT_TRUE(t == CellType::Tet4 || t == CellType::Pyramid5) << to_string(t);
    EXPECT_EQ(out.cell_kernel[c], kernel);
    const double sj = cell_scaled_jacobian(out, c);
    EXPECT_GT(sj, 0) << "cell " << c << " " << to_string(t);
    volume += cell_volume(out, c);
    const auto ids = out.cell(c);
    if (t == CellType::Tet4) {
      ++tets;
      std::array<Vec3, 4> p;
      for (int k = 0; k < 4; ++k) p[k] = out.nodes[ids[k]];
      min_dihedral = std::min(min_dihedral, tet_min_dihedral_angle(p) * 180 / std::numbers::pi);
    } else {
      ++pyramids;
      const std::array<int, 4> base{ids[0], ids[1], ids[2], ids[3]};
      auto it = quad_facets.find(facet_key(base));
      ASSERT_NE(it, quad_facets.end()) << "pyramid " << c << " does not sit on a quad facet";
      ++it->second;
      EXPECT_GE(ids[4], static_cast<int>(in.nodes.size())) << "apex must be a new node";
    }
    for (const LocalFacet& lf : local_facets(t)) {
      std::vector<int> g;
      for (int k = 0; k < lf.n; ++k) g.push_back(ids[lf.v[k]]);
      ++uses[facet_key(g)];
    }
  }
  EXPECT_EQ(pyramids, quads);
  for (const auto& [k, n] : quad_facets) EXPECT_EQ(n, 1);
  // Each boundary facet is a face of exactly one cell; every other face is shared by exactly two.
  std::map<FacetKey, int> boundary;
  for (std::size_t f = 0; f < in.num_facets(); ++f) boundary[facet_key(in.facet(f))] = 1;
  for (const auto& [k, n] : uses) EXPECT_EQ(n, boundary.count(k) ? 1 : 2);
  for (const auto& [k, n] : boundary) EXPECT_TRUE(uses.count(k)) << "facet missing from the cells";
  const double expected = enclosed_volume(in);
  EXPECT_NEAR(volume, expected, 1e-9 * expected);

  const ConformityReport conf = check_conformity(out);
  EXPECT_TRUE(conf.conforming());
  EXPECT_EQ(conf.boundary_facets, in.num_facets());

  EXPECT_EQ(st.tets, tets);
  EXPECT_EQ(st.pyramids, pyramids);
  EXPECT_EQ(st.boundary_nodes, in.nodes.size());
  EXPECT_EQ(st.added_nodes, out.nodes.size() - in.nodes.size());
  EXPECT_NEAR(st.min_dihedral_degrees, min_dihedral, 1e-9);
  EXPECT_GT(st.min_dihedral_degrees, 0);
  EXPECT_GT(st.min_tet_scaled_jacobian, 0);
  EXPECT_GT(st.min_pyramid_scaled_jacobian, 0);
  EXPECT_NEAR(st.volume, expected, 1e-9 * expected);
}

void report(const char* name, const TetMeshStats& st) {
  std::printf("[tet] %s: %zu tets, %zu pyramids, %zu added nodes, min dihedral %.2f deg, min tet SJ %.3f, "
              "min pyramid SJ %.3f, %.3f s (TetGen %.3f s)\n",
              name, st.tets, st.pyramids, st.added_nodes, st.min_dihedral_degrees, st.min_tet_scaled_jacobian,
              st.min_pyramid_scaled_jacobian, st.seconds, st.tetgen_seconds);
}

template <class E>
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return "";
  }
  ADD_FAILURE() << "no exception";
  return "";
}

// ------------------------------------------------------------------ good inputs

TEST(TetMesher, CubeOfTrianglesFromTheBoundary) {
  const Mesh in = box({0, 0, 0}, {1, 1, 1}, 3);
  TetMeshStats st;
  const Mesh out = mesh_volume_tets(in, {}, &st);
  expect_valid(in, out, st);
  EXPECT_EQ(st.pyramids, 0u);
  report("cube 3x3 tris, size 0", st);
}

TEST(TetMesher, CubeOfTrianglesWithSizeAndKernel) {
  const Mesh in = box({0, 0, 0}, {1, 1, 1}, 5);
  TetMeshOptions o;
  o.size = 0.1;
  o.kernel = 3;
  TetMeshStats st;
  const Mesh out = mesh_volume_tets(in, o, &st);
  expect_valid(in, out, st, 3);
  // Volume bound: every tet at most volume_factor regular tets of edge 0.1, so at least 1 / that
  // many tets. Many more tets than from the boundary alone (119 for the 3 x 3 cube).
  const double bound = o.volume_factor * std::pow(0.1, 3) / (6 * std::numbers::sqrt2);
  EXPECT_GE(static_cast<double>(st.tets), 0.5 / bound);
  // The bound holds for the tets away from the boundary; with Y (boundary kept) TetGen cannot split
  // the tets on the boundary facets, which are as coarse as the facets (0.2 here).
  std::size_t interior = 0, within = 0;
  for (std::size_t c = 0; c < out.num_cells(); ++c) {
    bool inside = true;
    for (int v : out.cell(c)) inside = inside && v >= static_cast<int>(in.nodes.size());
    if (!inside) continue;
    ++interior;
    within += cell_volume(out, c) <= bound * (1 + 1e-9);
  }
  EXPECT_GT(interior, st.tets / 2);
  EXPECT_GE(static_cast<double>(within), 0.9 * static_cast<double>(interior));
  EXPECT_GE(st.min_dihedral_degrees, 5.0);
  report("cube 5x5 tris, size 0.1", st);
}

// The size is the tets' mean edge length (volume_factor's default): a unit cube of boundary
// triangles of edge 0.1 meshed at size 0.1 has edges of 0.098-0.11 on average; with
// volume_factor 1 they come out shorter (0.095).
TEST(TetMesher, MeanEdgeLengthIsTheSize) {
  const Mesh in = box({0, 0, 0}, {1, 1, 1}, 10);
  auto mean_edge = [&](double factor) {
    TetMeshOptions o;
    o.size = 0.1;
    o.volume_factor = factor;
    const Mesh out = mesh_volume_tets(in, o);
    std::set<std::pair<int, int>> edges;
    for (std::size_t c = 0; c < out.num_cells(); ++c) {
      const auto ids = out.cell(c);
      for (std::size_t a = 0; a < ids.size(); ++a)
        for (std::size_t b = a + 1; b < ids.size(); ++b) edges.insert({std::min(ids[a], ids[b]), std::max(ids[a], ids[b])});
    }
    double sum = 0;
    for (const auto& [a, b] : edges) sum += dist(out.nodes[static_cast<std::size_t>(a)], out.nodes[static_cast<std::size_t>(b)]);
    return sum / static_cast<double>(edges.size());
  };
  const double by_default = mean_edge(TetMeshOptions{}.volume_factor), regular = mean_edge(1.0);
  std::printf("[tet] mean edge at size 0.1: %.4f (volume_factor 1: %.4f)\n", by_default, regular);
  EXPECT_GT(by_default, 0.098);  // 0.104 measured; 0.095 with volume_factor 1
  EXPECT_LT(by_default, 0.11);
  EXPECT_LT(regular, 0.97 * by_default);
  TetMeshOptions bad;
  bad.size = 0.1;
  bad.volume_factor = 0;
  EXPECT_THROW(mesh_volume_tets(in, bad), InvalidArgument);
}

TEST(TetMesher, CubeWithOneQuadFaceGetsPyramids) {
  const Mesh in = box({0, 0, 0}, {1, 1, 1}, 2, 1u << 5);  // z+ face: 2 x 2 quads
  TetMeshStats st;
  const Mesh out = mesh_volume_tets(in, {}, &st);
  expect_valid(in, out, st);
  EXPECT_EQ(st.pyramids, 4u);
  EXPECT_GT(st.min_pyramid_scaled_jacobian, 0.3);
  // The apexes lie below their quads, inside the cube.
  for (std::size_t c = 0; c < out.num_cells(); ++c)
    if (out.cell_types[c] == CellType::Pyramid5) {
      const Vec3 apex = out.nodes[out.cell(c)[4]];
      EXPECT_LT(apex.z, 1.0);
      EXPECT_GT(apex.z, 0.5);
    }
  report("cube, one face 2x2 quads", st);
}

TEST(TetMesher, AllQuadBoxPyramidsMeetAtConvexEdges) {
  // Every face quads: the pyramids of two quads meeting at a 90 degree edge must leave room.
  const Mesh in = box({0, 0, 0}, {2, 1, 1}, 3, 0x3f);
  TetMeshOptions o;
  o.size = 0.25;
  TetMeshStats st;
  const Mesh out = mesh_volume_tets(in, o, &st);
  expect_valid(in, out, st);
  EXPECT_EQ(st.pyramids, 54u);
  report("box, all faces 3x3 quads, size 0.25", st);
}

TEST(TetMesher, BoxWithCavity) {
  Mesh in;
  in.dimension = 3;
  add_box(in, {0, 0, 0}, {3, 3, 3}, 3, 0);
  add_box(in, {1, 1, 1}, {2, 2, 2}, 2, 1u << 1, /*inward=*/true, 10);  // the cavity's x+ wall in quads
  ASSERT_NEAR(enclosed_volume(in), 26.0, 1e-12);
  TetMeshOptions o;
  o.size = 0.5;
  TetMeshStats st;
  const Mesh out = mesh_volume_tets(in, o, &st);
  expect_valid(in, out, st);
  EXPECT_EQ(st.pyramids, 4u);
  // No cell inside the cavity.
  for (std::size_t c = 0; c < out.num_cells(); ++c) {
    Vec3 g{};
    for (int v : out.cell(c)) g = g + out.nodes[v];
    g = g / static_cast<double>(out.cell(c).size());
    EXPECT_FALSE(g.x > 1 && g.x < 2 && g.y > 1 && g.y < 2 && g.z > 1 && g.z < 2) << "cell " << c << " in the cavity";
  }
  // The pyramids on the cavity wall x = 2 point away from the cavity (x > 2).
  for (std::size_t c = 0; c < out.num_cells(); ++c)
    if (out.cell_types[c] == CellType::Pyramid5) {
      EXPECT_GT(out.nodes[out.cell(c)[4]].x, 2.0);
    }
  report("box 3^3 with a unit cavity, size 0.5", st);
}

TEST(TetMesher, RandomStarShapedPolyhedra) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(seed);
    const Mesh in = random_star(seed, 2);
    TetMeshOptions o;
    o.size = seed % 2 ? 0.0 : 0.2;
    TetMeshStats st;
    const Mesh out = mesh_volume_tets(in, o, &st);
    expect_valid(in, out, st);
    if (seed == 2) report("random star (320 triangles), size 0.2", st);
  }
}

TEST(TetMesher, PyramidsOffSplitsQuads) {
  const Mesh in = box({0, 0, 0}, {1, 1, 1}, 2, 1u << 5);
  TetMeshOptions o;
  o.pyramids = false;
  TetMeshStats st;
  const Mesh out = mesh_volume_tets(in, o, &st);
  EXPECT_EQ(st.pyramids, 0u);
  EXPECT_EQ(out.num_facets(), in.num_facets() + 4);  // 4 quads -> 8 triangles
  for (CellType t : out.facet_types) EXPECT_EQ(t, CellType::Tri3);
  for (std::size_t c = 0; c < out.num_cells(); ++c) EXPECT_EQ(out.cell_types[c], CellType::Tet4);
  double v = 0;
  for (std::size_t c = 0; c < out.num_cells(); ++c) v += cell_volume(out, c);
  EXPECT_NEAR(v, 1.0, 1e-9);
  EXPECT_EQ(check_conformity(out).boundary_facets, out.num_facets());
}

TEST(TetMesher, SolidBoxVolume) {
  const SolidPtr solid = test::make_box_solid(2, 1, 0.5, 4);
  TetMeshStats st;
  const Mesh out = mesh_solid_tets(*solid, 0.2, {}, &st);
  const Mesh in = solid_boundary_mesh(*solid);
  expect_valid(in, out, st);
  EXPECT_NEAR(st.volume, solid->volume, 0.005 * solid->volume);
  EXPECT_EQ(out.facet_entities(), (std::vector<int>{1, 2, 3, 4, 5, 6}));
  report("box solid 2 x 1 x 0.5, size 0.2", st);
  EXPECT_THROW(mesh_solid_tets(*solid, 0, {}), InvalidArgument);
}

// A cylinder solid (radius 1, height 2, axis z) built in memory: n segments around, faces 1
// (lateral), 2 (bottom), 3 (top); volume the exact cylinder's, so the polygonal boundary alone is
// off by 1 - n sin(2 pi / n) / (2 pi) (0.29% for n = 48).
Solid cylinder_solid(int n, int rows) {
  Solid s;
  s.id = 1;
  s.source = "in-memory cylinder";
  auto& b = s.boundary;
  for (int k = 0; k <= rows; ++k)
    for (int i = 0; i < n; ++i) {
      const double a = 2 * std::numbers::pi * i / n;
      b.nodes.push_back({std::cos(a), std::sin(a), 2.0 * k / rows});
    }
  const int c0 = static_cast<int>(b.nodes.size());
  b.nodes.push_back({0, 0, 0});
  b.nodes.push_back({0, 0, 2});
  const int top = rows * n;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    for (int k = 0; k < rows; ++k) {
      const int o = k * n;
      b.triangles.push_back({o + i, o + j, o + n + j});
      b.triangles.push_back({o + i, o + n + j, o + n + i});
      b.triangle_face.insert(b.triangle_face.end(), {1, 1});
    }
    b.triangles.push_back({c0, j, i});
    b.triangle_face.push_back(2);
    b.triangles.push_back({c0 + 1, top + i, top + j});
    b.triangle_face.push_back(3);
  }
  s.volume = std::numbers::pi * 2;
  s.box_lo = {-1, -1, 0};
  s.box_hi = {1, 1, 2};
  return s;
}

TEST(TetMesher, SolidCylinderVolume) {
  const Solid solid = cylinder_solid(48, 14);  // boundary edges about 0.13-0.14
  TetMeshStats st;
  const Mesh out = mesh_solid_tets(solid, 0.15, {}, &st);
  expect_valid(solid_boundary_mesh(solid), out, st);
  EXPECT_NEAR(st.volume, solid.volume, 0.005 * solid.volume);
  EXPECT_EQ(out.facet_entities(), (std::vector<int>{1, 2, 3}));
  report("cylinder solid r 1 h 2 (48 x 14 lateral), size 0.15", st);
}

// ------------------------------------------------------------------ bad inputs

TEST(TetMesher, OpenSurfaceIsAnInputError) {
  Mesh in = box({0, 0, 0}, {1, 1, 1}, 2);
  Mesh open;
  open.dimension = 3;
  open.nodes = in.nodes;
  for (std::size_t f = 1; f < in.num_facets(); ++f) open.add_facet(in.facet_types[f], in.facet(f), in.facet_entity[f]);
  const std::string msg = message_of<InputError>([&] { mesh_volume_tets(open); });
  EXPECT_NE(msg.find("open"), std::string::npos) << msg;
}

// Facets of separately added boxes share nodes where the boxes touch.
void merge_coincident_nodes(Mesh& in) {
  std::vector<int> remap(in.nodes.size());
  for (std::size_t v = 0; v < in.nodes.size(); ++v) {
    remap[v] = static_cast<int>(v);
    for (std::size_t w = 0; w < v; ++w)
      if (in.nodes[w] == in.nodes[v]) { remap[v] = static_cast<int>(w); break; }
  }
  for (int& v : in.facet_nodes) v = remap[v];
}

TEST(TetMesher, NonManifoldEdgeIsAnInputError) {
  // Two cubes sharing one edge: that edge has four facets.
  Mesh in;
  in.dimension = 3;
  add_box(in, {0, 0, 0}, {1, 1, 1}, 1, 0);
  add_box(in, {1, 1, 0}, {2, 2, 1}, 1, 0);
  merge_coincident_nodes(in);  // the shared edge
  const std::string msg = message_of<InputError>([&] { mesh_volume_tets(in); });
  EXPECT_NE(msg.find("non-manifold"), std::string::npos) << msg;
}

TEST(TetMesher, NonManifoldVertexIsAnInputError) {
  Mesh in;
  in.dimension = 3;
  add_box(in, {0, 0, 0}, {1, 1, 1}, 1, 0);
  add_box(in, {1, 1, 1}, {2, 2, 2}, 1, 0);
  merge_coincident_nodes(in);  // the shared vertex
  const std::string msg = message_of<InputError>([&] { mesh_volume_tets(in); });
  EXPECT_NE(msg.find("non-manifold at node"), std::string::npos) << msg;
}

TEST(TetMesher, MisorientedBoundaryIsAnInputError) {
  Mesh in = box({0, 0, 0}, {1, 1, 1}, 2);
  std::swap(in.facet_nodes[0], in.facet_nodes[1]);  // one facet flipped
  std::string msg = message_of<InputError>([&] { mesh_volume_tets(in); });
  EXPECT_NE(msg.find("oriented"), std::string::npos) << msg;

  Mesh inward;
  inward.dimension = 3;
  add_box(inward, {0, 0, 0}, {1, 1, 1}, 2, 0, /*inward=*/true);
  msg = message_of<InputError>([&] { mesh_volume_tets(inward); });
  EXPECT_NE(msg.find("no positive volume"), std::string::npos) << msg;
}

TEST(TetMesher, SelfIntersectingBoundaryIsAnInputError) {
  // Two closed, manifold shells that overlap.
  Mesh in;
  in.dimension = 3;
  add_box(in, {0, 0, 0}, {1, 1, 1}, 2, 0);
  add_box(in, {0.5, 0.3, 0.2}, {1.5, 1.2, 1.1}, 2, 0, false, 10);
  const std::string msg = message_of<InputError>([&] { mesh_volume_tets(in); });
  EXPECT_NE(msg.find("intersect"), std::string::npos) << msg;
  // TetGen is still usable afterwards.
  TetMeshStats st;
  const Mesh ok = box({0, 0, 0}, {1, 1, 1}, 2);
  expect_valid(ok, mesh_volume_tets(ok, {}, &st), st);
}

TEST(TetMesher, DegenerateFacetsAndBadOptions) {
  Mesh in = box({0, 0, 0}, {1, 1, 1}, 2);
  Mesh rep = in;
  rep.facet_nodes[1] = rep.facet_nodes[0];
  EXPECT_THROW(mesh_volume_tets(rep), InputError);
  Mesh empty;
  empty.dimension = 3;
  EXPECT_THROW(mesh_volume_tets(empty), InputError);
  Mesh flat = in;
  flat.dimension = 2;
  EXPECT_THROW(mesh_volume_tets(flat), InvalidArgument);
  TetMeshOptions o;
  o.size = -1;
  EXPECT_THROW(mesh_volume_tets(in, o), InvalidArgument);
  o = {};
  o.radius_edge_ratio = 1.0;
  EXPECT_THROW(mesh_volume_tets(in, o), InvalidArgument);
  o = {};
  o.min_dihedral_degrees = 75;
  EXPECT_THROW(mesh_volume_tets(in, o), InvalidArgument);
}

TEST(TetMesher, QuadWithoutRoomForAPyramidIsAnInputError) {
  // A thin slab 1 x 1 x 0.01 with quads on top and bottom: the pyramids of the two faces would
  // need a height near 0.5 but only 0.01 is there; they are lowered to 1/3 of the gap each,
  // which makes them too flat (height < 5% of the edge).
  const Mesh in = box({0, 0, 0}, {1, 1, 0.01}, 1, (1u << 4) | (1u << 5));
  const std::string msg = message_of<InputError>([&] { mesh_volume_tets(in); });
  EXPECT_NE(msg.find("pyramid"), std::string::npos) << msg;
}

// ------------------------------------------------------------------ files

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

TEST(TetMesher, WrittenMeshReadsBackInMeshio) {
  const Mesh in = box({0, 0, 0}, {1, 1, 1}, 2, 1u << 5);
  TetMeshOptions o;
  o.size = 0.3;
  TetMeshStats st;
  const Mesh out = mesh_volume_tets(in, o, &st);
  const fs::path dir = fs::temp_directory_path() / ("medmesh_tet_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path py = dir / "check.py";
  std::ofstream(py) << R"PY(
import json, sys
import meshio
out = {}
for path in sys.argv[1:]:
    m = meshio.read(path)
    cells = {}
    vol = 0.0
    import numpy as np
    for b in m.cells:
        cells[b.type] = cells.get(b.type, 0) + int(len(b.data))
        p = m.points[b.data]
        if b.type == "tetra":
            vol += float(np.sum(np.einsum("ij,ij->i", p[:, 1] - p[:, 0], np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]))) / 6)
        if b.type == "pyramid":
            for a, c, d in ((0, 1, 2), (0, 2, 3)):
                vol += float(np.sum(np.einsum("ij,ij->i", p[:, c] - p[:, a], np.cross(p[:, d] - p[:, a], p[:, 4] - p[:, a]))) / 6)
    out[path.rsplit(".", 1)[1]] = {"points": int(len(m.points)), "cells": cells, "volume": vol}
print(json.dumps(out))
)PY";
  std::vector<std::string> files;
  for (const char* ext : {"msh", "vtu"}) {
    const fs::path p = dir / (std::string("tets.") + ext);
    write_mesh(p.string(), out, {});
    files.push_back(p.string());
  }
  std::string cmd = "/usr/bin/python3 " + quote(py.string());
  for (const auto& f : files) cmd += " " + quote(f);
  FILE* pipe = ::popen((cmd + " 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string text;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) text.append(buf, n);
  EXPECT_EQ(::pclose(pipe), 0) << text;
  fs::remove_all(dir);
  std::istringstream lines(text);
  std::string line, last;
  while (std::getline(lines, line))
    if (!line.empty()) last = line;
  const json r = json::parse(last);
  for (const char* ext : {"msh", "vtu"}) {
    SCOPED_TRACE(ext);
    const json& m = r[ext];
    EXPECT_EQ(m["points"], out.nodes.size());
    EXPECT_EQ(m["cells"]["tetra"], st.tets);
    EXPECT_EQ(m["cells"]["pyramid"], 4);
    EXPECT_NEAR(m["volume"].get<double>(), 1.0, 1e-9);
  }
  EXPECT_EQ(r["msh"]["cells"]["quad"], 4);       // the boundary facets in the .msh
  EXPECT_EQ(r["msh"]["cells"]["triangle"], 40);  // 5 faces x 2 x 2 x 2
}


// ------------------------------------------------------------------ cancel

// A call withdrawn through options.cancel stops TetGen and throws Cancelled, at once when the flag
// is set before the call, and soon after it is set during a run that would take seconds (a unit
// cube at size 0.015: 2.4 million tets in 12.6 s uncancelled, measured once); the next call meshes as usual.
TEST(TetMesher, CancelStopsTetGen) {
  const Mesh in = box({0, 0, 0}, {1, 1, 1}, 10);
  std::atomic<bool> cancel{true};
  TetMeshOptions o;
  o.cancel = &cancel;
  EXPECT_THROW(mesh_volume_tets(in, o), Cancelled);

  cancel = false;
  o.size = 0.015;
  const auto t0 = std::chrono::steady_clock::now();
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    cancel = true;
  });
  EXPECT_THROW(mesh_volume_tets(in, o), Cancelled);
  stopper.join();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[tet] cancelled after 0.2 s, returned after %.3f s\n", s);
  EXPECT_LT(s, 1.0);

  cancel = false;
  o.size = 0;
  TetMeshStats st;
  const Mesh out = mesh_volume_tets(in, o, &st);
  expect_valid(in, out, st);
}

}  // namespace
}  // namespace medmesh::meshing

