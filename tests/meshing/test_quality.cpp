// Quality metrics (meshing/quality.hpp) on elements and small meshes whose values are known
// exactly: unit shapes score 1, shears score the sine of their angle, inversions are negative;
// valence and conformity counts on structured grids.
#include <gtest/gtest.h>

#include "support/test_meshes.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/errors.hpp"
#include "meshing/mesh.hpp"
#include "meshing/quality.hpp"

namespace medmesh::meshing {
namespace {

constexpr double kEps = 1e-12;
const double kSin60 = std::sqrt(3.0) / 2.0;

// nx x ny unit quads on [0, nx] x [0, ny], counter-clockwise, node (i, j) = j * (nx + 1) + i.
Mesh grid(int nx, int ny) {
  Mesh m;
  m.dimension = 2;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) m.add_node({double(i), double(j), 0});
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::array<int, 4> q{id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
      m.add_cell(CellType::Quad4, q, 0);
    }
  return m;
}

TEST(MeshQuality, UnitSquareAndRectangleAreOne) {
  const std::array<Vec3, 4> sq{Vec3{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  EXPECT_NEAR(quad_scaled_jacobian(sq), 1.0, kEps);
  const std::array<Vec3, 4> rect{Vec3{2, 1, 0}, {7, 1, 0}, {7, 1.5, 0}, {2, 1.5, 0}};
  EXPECT_NEAR(quad_scaled_jacobian(rect), 1.0, kEps);
}

TEST(MeshQuality, Parallelogram60DegreesIsSin60) {
  const std::array<Vec3, 4> p{Vec3{0, 0, 0}, {2, 0, 0}, {2.5, kSin60, 0}, {0.5, kSin60, 0}};
  EXPECT_NEAR(quad_scaled_jacobian(p), kSin60, kEps);
}

TEST(MeshQuality, InvertedAndReflexQuadsAreNegative) {
  const std::array<Vec3, 4> cw{Vec3{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}};
  EXPECT_NEAR(quad_scaled_jacobian(cw), -1.0, kEps);
  // Arrow head: the corner at (1, 0.5) is reflex (270 degrees would be -1; here 2 * atan(2)).
  const std::array<Vec3, 4> dart{Vec3{0, 0, 0}, {2, 0, 0}, {1, 0.5, 0}, {0, 2, 0}};
  EXPECT_LT(quad_scaled_jacobian(dart), 0.0);
  const std::array<Vec3, 4> degenerate{Vec3{0, 0, 0}, {0, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  EXPECT_EQ(quad_scaled_jacobian(degenerate), 0.0);
}

TEST(MeshQuality, Triangles) {
  const std::array<Vec3, 3> eq{Vec3{0, 0, 0}, {1, 0, 0}, {0.5, kSin60, 0}};
  EXPECT_NEAR(tri_scaled_jacobian(eq), 1.0, kEps);
  const std::array<Vec3, 3> right{Vec3{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_NEAR(tri_scaled_jacobian(right), std::sqrt(2.0 / 3.0), kEps);  // sin 45 / sin 60
  const std::array<Vec3, 3> cw{Vec3{0, 0, 0}, {0.5, kSin60, 0}, {1, 0, 0}};
  EXPECT_NEAR(tri_scaled_jacobian(cw), -1.0, kEps);
}

TEST(MeshQuality, Tetrahedra) {
  const double h = std::sqrt(2.0 / 3.0);
  const std::array<Vec3, 4> regular{Vec3{0, 0, 0}, {1, 0, 0}, {0.5, kSin60, 0}, {0.5, kSin60 / 3, h}};
  EXPECT_NEAR(tet_scaled_jacobian(regular), 1.0, kEps);
  EXPECT_NEAR(tet_min_dihedral_angle(regular), std::acos(1.0 / 3.0), kEps);
  // Corner tet: det 1, largest corner product |e01||e12||e13| = 2 -> sqrt(2) / 2.
  const std::array<Vec3, 4> corner{Vec3{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  EXPECT_NEAR(tet_scaled_jacobian(corner), std::sqrt(0.5), kEps);
  EXPECT_NEAR(tet_min_dihedral_angle(corner), std::acos(1.0 / std::sqrt(3.0)), kEps);
  const std::array<Vec3, 4> inverted{corner[0], corner[2], corner[1], corner[3]};
  EXPECT_NEAR(tet_scaled_jacobian(inverted), -std::sqrt(0.5), kEps);
  EXPECT_NEAR(tet_min_dihedral_angle(inverted), std::acos(1.0 / std::sqrt(3.0)), kEps);
  const std::array<Vec3, 4> flat{Vec3{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  EXPECT_NEAR(tet_scaled_jacobian(flat), 0.0, kEps);
  EXPECT_NEAR(tet_min_dihedral_angle(flat), 0.0, 1e-7);
}

std::array<Vec3, 8> box(double a, double b, double c, double shear = 0) {
  return {Vec3{0, 0, 0}, {a, 0, 0}, {a, b, 0}, {0, b, 0},
          {shear, 0, c}, {a + shear, 0, c}, {a + shear, b, c}, {shear, b, c}};
}

TEST(MeshQuality, Hexahedra) {
  EXPECT_NEAR(hex_scaled_jacobian(box(1, 1, 1)), 1.0, kEps);
  EXPECT_NEAR(hex_scaled_jacobian(box(2, 3, 5)), 1.0, kEps);
  // Top face shifted by the height: every corner sees a 45 degree edge -> 1/sqrt(2).
  EXPECT_NEAR(hex_scaled_jacobian(box(1, 1, 1, 1)), std::sqrt(0.5), kEps);
  auto b = box(1, 1, 1);
  std::array<Vec3, 8> flipped{b[4], b[5], b[6], b[7], b[0], b[1], b[2], b[3]};
  EXPECT_NEAR(hex_scaled_jacobian(flipped), -1.0, kEps);
}

TEST(MeshQuality, PrismsAndPyramids) {
  const std::array<Vec3, 6> eq{Vec3{0, 0, 0}, {1, 0, 0}, {0.5, kSin60, 0},
                               {0, 0, 3}, {1, 0, 3}, {0.5, kSin60, 3}};
  EXPECT_NEAR(prism_scaled_jacobian(eq), 1.0, kEps);
  const std::array<Vec3, 6> right{Vec3{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  EXPECT_NEAR(prism_scaled_jacobian(right), std::sqrt(2.0 / 3.0), kEps);
  const std::array<Vec3, 6> upside{right[3], right[4], right[5], right[0], right[1], right[2]};
  EXPECT_LT(prism_scaled_jacobian(upside), 0.0);

  const double h = std::sqrt(0.5);  // all 8 edges of length 1
  const std::array<Vec3, 5> ideal{Vec3{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, h}};
  EXPECT_NEAR(pyramid_scaled_jacobian(ideal), 1.0, kEps);
  const std::array<Vec3, 5> flat{ideal[0], ideal[1], ideal[2], ideal[3], {0.5, 0.5, 0}};
  EXPECT_NEAR(pyramid_scaled_jacobian(flat), 0.0, kEps);
  const std::array<Vec3, 5> below{ideal[0], ideal[1], ideal[2], ideal[3], {0.5, 0.5, -h}};
  EXPECT_NEAR(pyramid_scaled_jacobian(below), -1.0, kEps);
}

TEST(MeshQuality, StructuredGridIsRegular) {
  const Mesh m = grid(3, 3);
  const QualityReport r = quality_report(m);
  EXPECT_EQ(r.num_cells, 9u);
  ASSERT_EQ(r.scaled_jacobian.size(), 9u);
  for (double q : r.scaled_jacobian) EXPECT_NEAR(q, 1.0, kEps);
  EXPECT_NEAR(r.min_scaled_jacobian, 1.0, kEps);
  EXPECT_NEAR(r.mean_scaled_jacobian, 1.0, kEps);
  EXPECT_EQ(r.non_positive, 0u);
  ASSERT_EQ(r.histogram.counts.size(), 10u);
  EXPECT_EQ(r.histogram.counts[9], 9u);  // [0.8, 1]
  EXPECT_EQ(r.boundary_nodes, 12u);
  ASSERT_TRUE(r.irregular_interior_nodes.has_value());
  EXPECT_EQ(*r.irregular_interior_nodes, 0u);
  EXPECT_EQ(r.conformity.num_facets, 24u);
  EXPECT_EQ(r.conformity.boundary_facets, 12u);
  EXPECT_EQ(r.conformity.non_manifold_facets, 0u);
  EXPECT_TRUE(r.conformity.conforming());

  const auto j = to_json(r);
  EXPECT_EQ(j["cells"], 9);
  EXPECT_EQ(j["irregular_interior_nodes"], 0);
  EXPECT_EQ(j["scaled_jacobian"]["histogram"]["counts"][9], 9);
  EXPECT_EQ(j["conformity"]["conforming"], true);
  EXPECT_FALSE(j.contains("per_cell"));
}

TEST(MeshQuality, DiagonalSplitMakesTwoIrregularNodes) {
  // 3x3 grid with the centre quad (nodes 5 6 10 9) split along 5-10 into two triangles: the two
  // interior diagonal ends get 5 incident cells.
  Mesh m = grid(3, 3);
  Mesh s;
  s.dimension = 2;
  s.nodes = m.nodes;
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    if (c == 4) {
      const std::array<int, 3> t1{5, 6, 10}, t2{5, 10, 9};
      s.add_cell(CellType::Tri3, t1, 0);
      s.add_cell(CellType::Tri3, t2, 0);
    } else {
      s.add_cell(CellType::Quad4, m.cell(c), 0);
    }
  }
  const QualityReport r = quality_report(s);
  EXPECT_EQ(r.num_cells, 10u);
  EXPECT_EQ(*r.irregular_interior_nodes, 2u);
  EXPECT_NEAR(r.min_scaled_jacobian, std::sqrt(2.0 / 3.0), kEps);
  EXPECT_NEAR(r.mean_scaled_jacobian, (8 + 2 * std::sqrt(2.0 / 3.0)) / 10, kEps);
  EXPECT_EQ(r.histogram.counts[9], 10u);  // sqrt(2/3) = 0.816 is in [0.8, 1] too
}

TEST(MeshQuality, ValenceThreeCentreOfHexagon) {
  // A hexagon split into 3 quads around its centre: the centre is the only interior node, valence 3.
  Mesh m;
  m.dimension = 2;
  const int c = m.add_node({0, 0, 0});
  int h[6];
  for (int i = 0; i < 6; ++i)
    h[i] = m.add_node({std::cos(i * std::numbers::pi / 3), std::sin(i * std::numbers::pi / 3), 0});
  for (int k = 0; k < 3; ++k) {
    const std::array<int, 4> q{c, h[2 * k], h[2 * k + 1], h[(2 * k + 2) % 6]};
    m.add_cell(CellType::Quad4, q, 0);
  }
  const QualityReport r = quality_report(m);
  EXPECT_EQ(r.boundary_nodes, 6u);
  EXPECT_EQ(*r.irregular_interior_nodes, 1u);
  EXPECT_NEAR(r.min_scaled_jacobian, kSin60, kEps);  // every corner is 60 or 120 degrees
}

TEST(MeshQuality, ConformityFindsNonManifoldEdgesAndHangingNodes) {
  Mesh m = grid(2, 1);
  // A third quad on the shared edge 1-4 (folded onto the first one).
  const std::array<int, 4> q{1, 4, 3, 0};
  m.add_cell(CellType::Quad4, q, 1);
  const ConformityReport c = check_conformity(m);
  EXPECT_EQ(c.non_manifold_facets, 1u);
  EXPECT_FALSE(c.conforming());

  // Hanging node: a 1x1 quad next to two half-height quads; the long edge meets two short ones.
  Mesh h;
  h.dimension = 2;
  for (Vec3 p : {Vec3{0, 0, 0}, {1, 0, 0}, {1, 0.5, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {2, 0.5, 0}, {2, 1, 0}})
    h.add_node(p);
  const std::array<int, 4> big{0, 1, 3, 4}, low{1, 5, 6, 2}, high{2, 6, 7, 3};
  h.add_cell(CellType::Quad4, big, 0);
  h.add_cell(CellType::Quad4, low, 0);
  h.add_cell(CellType::Quad4, high, 0);
  const ConformityReport hc = check_conformity(h);
  EXPECT_TRUE(hc.conforming());
  EXPECT_EQ(hc.num_facets, 11u);
  EXPECT_EQ(hc.boundary_facets, 10u);  // the long edge 1-3 and the short 1-2, 2-3 are all unmatched
}

// One hex, a prism on its x = 1 face, a pyramid on its top, a tet on a pyramid side.
Mesh mixed3d() {
  Mesh m = medmesh::testing::mixed3d_cells();
  return m;
}

TEST(MeshQuality, Mixed3DMesh) {
  const QualityReport r = quality_report(mixed3d());
  ASSERT_EQ(r.scaled_jacobian.size(), 4u);
  EXPECT_NEAR(r.scaled_jacobian[0], 1.0, kEps);
  EXPECT_NEAR(r.scaled_jacobian[1], std::sqrt(2.0 / 3.0), kEps);
  EXPECT_NEAR(r.scaled_jacobian[2], 1.0, kEps);
  EXPECT_GT(r.scaled_jacobian[3], 0.0);
  EXPECT_EQ(r.non_positive, 0u);
  EXPECT_FALSE(r.irregular_interior_nodes.has_value());
  EXPECT_TRUE(to_json(r)["irregular_interior_nodes"].is_null());
  EXPECT_EQ(r.conformity.num_facets, 17u);
  EXPECT_EQ(r.conformity.boundary_facets, 14u);
  EXPECT_TRUE(r.conformity.conforming());
  EXPECT_EQ(r.boundary_nodes, 12u);
}

TEST(MeshQuality, TwoHexesShareOneFace) {
  Mesh m;
  m.dimension = 3;
  for (int k = 0; k <= 1; ++k)
    for (int j = 0; j <= 1; ++j)
      for (int i = 0; i <= 2; ++i) m.add_node({double(i), double(j), double(k)});
  auto id = [](int i, int j, int k) { return k * 6 + j * 3 + i; };
  for (int i = 0; i < 2; ++i) {
    const std::array<int, 8> h{id(i, 0, 0), id(i + 1, 0, 0), id(i + 1, 1, 0), id(i, 1, 0),
                               id(i, 0, 1), id(i + 1, 0, 1), id(i + 1, 1, 1), id(i, 1, 1)};
    m.add_cell(CellType::Hex8, h, 0);
  }
  const ConformityReport c = check_conformity(m);
  EXPECT_EQ(c.num_facets, 11u);
  EXPECT_EQ(c.boundary_facets, 10u);
  EXPECT_TRUE(c.conforming());
  const QualityReport r = quality_report(m);
  EXPECT_NEAR(r.min_scaled_jacobian, 1.0, kEps);
  EXPECT_EQ(r.boundary_nodes, 12u);
}

TEST(MeshQuality, HistogramBinsAndInvertedCount) {
  Mesh m;
  m.dimension = 2;
  for (Vec3 p : {Vec3{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}) m.add_node(p);
  const std::array<int, 4> ccw{0, 1, 2, 3}, cw{0, 3, 2, 1};
  m.add_cell(CellType::Quad4, ccw, 0);
  m.add_cell(CellType::Quad4, cw, 0);
  const QualityReport r = quality_report(m);
  EXPECT_EQ(r.non_positive, 1u);
  EXPECT_NEAR(r.min_scaled_jacobian, -1.0, kEps);
  EXPECT_NEAR(r.mean_scaled_jacobian, 0.0, kEps);
  EXPECT_EQ(r.histogram.counts[0], 1u);
  EXPECT_EQ(r.histogram.counts[9], 1u);
}

TEST(MeshQuality, RejectsCellsOfTheWrongDimension) {
  Mesh m = mixed3d();
  m.dimension = 2;
  EXPECT_THROW(quality_report(m), InvalidArgument);
  EXPECT_THROW(check_conformity(m), InvalidArgument);
}

}  // namespace
}  // namespace medmesh::meshing
