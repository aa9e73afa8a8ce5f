// All-quad meshing of faces from their kernels: exact cases and invariants on sample and random
// faces (conformal, all quads, area, boundary nodes on the boundary, no inverted quad, quality).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>

#include "core/errors.hpp"
#include "geometry/face_builder.hpp"
#include "io/face_json.hpp"
#include "medial/medial_axis_2d.hpp"
#include "meshing/quad_mesher_2d.hpp"
#include "meshing/quality.hpp"
#include "meshing/size_field.hpp"
#include "subdivide/medial_subdivision_2d.hpp"
#include "support/test_faces.hpp"

using namespace medmesh;
using namespace medmesh::meshing;
namespace tf = medmesh::testing;

namespace {

constexpr double kPi = 3.14159265358979323846;

Mesh mesh_face(const FacePtr& f, double size) {
  MedialObject mo = compute_medial_axis_2d(f);
  auto sd = subdivide::subdivide_face(mo);
  QuadMeshOptions o;
  o.size = size;
  return mesh_quads(sd, o);
}

double default_size(const Face& f) { return std::sqrt(std::abs(f.area()) / 600.0); }

bool has_arcs(const Face& f) {
  return std::any_of(f.edges.begin(), f.edges.end(), [](const ObjectEdge& e) { return e.kind == CurveKind::Arc; });
}

// The smallest convex corner of the face (degrees), which bounds any quad there.
double sharpest_corner(const Face& f) {
  double a = 180;
  for (const auto& v : f.vertices) a = std::min(a, f.interior_angle(v.id) * 180 / kPi);
  return a;
}

void check_mesh(const Mesh& m, const Face& f, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_GT(m.num_cells(), 0u);
  for (auto t : m.cell_types) ASSERT_EQ(t, CellType::Quad4);
  // Conformal: every edge used by one or two quads; the edges used once are exactly the boundary
  // facets, which lie on the face boundary (arcs: on the circle).
  std::map<std::pair<int, int>, int> uses;
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    auto q = m.cell(c);
    for (int i = 0; i < 4; ++i) {
      int a = q[i], b = q[(i + 1) % 4];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::set<std::pair<int, int>> facets;
  for (std::size_t k = 0; k < m.num_facets(); ++k) {
    auto e = m.facet(k);
    facets.insert({std::min(e[0], e[1]), std::max(e[0], e[1])});
  }
  int once = 0;
  for (auto& [e, n] : uses) {
    EXPECT_LE(n, 2);
    if (n == 1) {
      ++once;
      EXPECT_TRUE(facets.count(e)) << "a free edge that is not on the boundary";
    }
  }
  EXPECT_EQ(once, static_cast<int>(facets.size()));
  const double diag = f.diagonal();
  for (std::size_t k = 0; k < m.num_facets(); ++k) {
    const ObjectEdge& oe = f.edges[f.edge_index(m.facet_entity[k])];
    for (int id : m.facet(k)) {
      Vec2 p = m.nodes[id].xy();
      EXPECT_LE(oe.closest(f, p).distance, 1e-9 * diag);
      if (oe.kind == CurveKind::Arc) {
        EXPECT_NEAR(dist(p, oe.center), oe.radius, 1e-12 * std::max(1.0, oe.radius));
      }
    }
  }
  // Area.
  double area = 0;
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    auto q = m.cell(c);
    for (int i = 0; i < 4; ++i) area += 0.5 * cross(m.nodes[q[i]].xy(), m.nodes[q[(i + 1) % 4]].xy());
  }
  const double A = f.area();
  EXPECT_NEAR(area, A, (has_arcs(f) ? 5e-3 : 1e-9) * A);
  // Quality: nothing inverted; the goal of min scaled Jacobian 0.3 (0.9 sin a at a corner a < 20 deg).
  QualityReport r = quality_report(m);
  EXPECT_EQ(r.non_positive, 0u);
  double a = sharpest_corner(f);
  double goal = a < 20 ? 0.9 * std::sin(a * kPi / 180) : 0.3;
  EXPECT_GE(r.min_scaled_jacobian, goal);
}

}  // namespace

TEST(MeshQuads, RectangleIsAStructuredGrid) {
  auto f = std::make_shared<const Face>(tf::rectangle(6, 1));
  Mesh m = mesh_face(f, 0.25);
  check_mesh(m, *f, "rectangle");
  EXPECT_EQ(m.num_cells(), 24u * 4u);
  QualityReport r = quality_report(m);
  EXPECT_NEAR(r.min_scaled_jacobian, 1.0, 1e-12);
  EXPECT_EQ(r.irregular_interior_nodes.value_or(-1), 0u);
}

TEST(MeshQuads, ExactShapes) {
  std::vector<std::pair<std::string, Face>> faces = {
      {"L", tf::l_shape(2, 1)},          {"slot", tf::slot(4, 1)},
      {"disc", tf::disc(1, 4)},          {"annulus", tf::annulus(1, 1.5, 4)},
      {"plate", tf::rectangle_with_holes(10, 3, 3, 1)}};
  for (auto& [name, face] : faces) {
    auto f = std::make_shared<const Face>(face);
    check_mesh(mesh_face(f, default_size(*f)), *f, name);
  }
}

TEST(MeshQuads, SampleFaces) {
  for (const char* name : {"bracket", "plate_holes", "slot"}) {
    auto f = std::make_shared<const Face>(read_face_json(std::string(MEDMESH_SOURCE_DIR) + "/samples/" + name + ".json"));
    check_mesh(mesh_face(f, default_size(*f)), *f, name);
  }
}

TEST(MeshQuads, RandomFacesWithHolesAndArcs) {
  for (std::uint32_t seed = 1; seed <= 30; ++seed)
    for (bool arcs : {false, true}) {
      auto f = std::make_shared<const Face>(tf::random_face(seed, 3, arcs));
      std::string what = "seed " + std::to_string(seed) + (arcs ? " arcs" : "");
      Mesh m;
      try {
        m = mesh_face(f, default_size(*f));
      } catch (const std::exception& e) {
        ADD_FAILURE() << what << ": " << e.what();
        continue;
      }
      check_mesh(m, *f, what);
    }
}

TEST(MeshQuads, RejectsANonPositiveSize) {
  auto f = std::make_shared<const Face>(tf::rectangle(1, 1));
  MedialObject mo = compute_medial_axis_2d(f);
  auto sd = subdivide::subdivide_face(mo);
  QuadMeshOptions o;
  o.size = 0;
  EXPECT_THROW(mesh_quads(sd, o), InvalidArgument);
}

TEST(MeshQuads, SharpCornerGetsMappedStripsAndATip) {
  // A triangle with a 15-degree corner: cuts across the corner's flap make mapped strips, so the
  // worst quad is the tip's, whose angle is the corner's (the bound of any quad there).
  const double a = 15.0 * kPi / 180.0;
  LoopInput loop;
  loop.points = {{0, 0}, {4, 0}, {4, 4 * std::tan(a)}};
  auto f = std::make_shared<const Face>(build_face({loop}, "sharp"));
  MedialObject mo = compute_medial_axis_2d(f);
  subdivide::MedialSubdivision2DStats st;
  auto sd = subdivide::subdivide_face(mo, {}, &st);
  EXPECT_GE(st.sharp_cuts, 2);
  QuadMeshOptions o;
  o.size = 0.1;
  Mesh m = mesh_quads(sd, o);
  check_mesh(m, *f, "sharp triangle");
  EXPECT_GE(quality_report(m).min_scaled_jacobian, 0.9 * std::sin(a));
}

// Rows of V teeth on a block (a thread's profile, a saw): each valley is a reflex corner whose cut
// runs down through the block beside its neighbour's, a strip apart. Such a cut was refused as a
// sliver (its ends within 0.4 of its length of the neighbour's), the valleys stayed inside the
// kernels' sides and the quads there inverted (exit 1 at every size): 20 teeth of 60 degrees on a
// 10 x 5 block, and 49 teeth 0.2 high on a 5 x 5 square.
TEST(MeshQuads, RowsOfTeethOnABlockMeshValidly) {
  auto teeth = [](int n, double width, double depth, double height) {
    LoopInput loop;
    loop.points = {{0, 0}, {width, 0}, {width, depth}};
    const double pitch = width / n;
    for (int i = 0; i < n; ++i) {
      const double x = width - i * pitch;
      loop.points.push_back({x - pitch / 2, depth + height});
      if (i + 1 < n) loop.points.push_back({x - pitch, depth});
    }
    loop.points.push_back({0, depth});
    return std::make_shared<const Face>(build_face({loop}, "teeth"));
  };
  const std::vector<std::pair<std::string, FacePtr>> faces = {
      {"thread 20 x 60 degrees", teeth(20, 10, 5, 0.5 * std::sqrt(3.0) * 0.5)},
      {"saw 49 x 0.2", teeth(49, 5, 5, 0.2)}};
  for (const auto& [name, f] : faces)
    for (double size : {0.5, 0.1}) check_mesh(mesh_face(f, size), *f, name + " at size " + std::to_string(size));
}

TEST(MeshQuads, CuspsBetweenTangentCurvesMeshValidly) {
  // Two tangent curves meet at a cusp (interior angle 0), where the width falls with the square of
  // the distance: a line and a tangent arc, and two internally tangent arcs (the face inside a
  // circle of radius 2 and outside one of radius 1 touching it). Nothing may be inverted.
  std::vector<std::pair<std::string, LoopInput>> faces;
  {
    const double R = 109.0 / 6.0;  // circle through (0, 0) and (10, 3), centre (0, R)
    const double sweep = std::atan2(-R, 0.0) - std::atan2(3 - R, 10.0);  // clockwise, negative
    LoopInput l;
    l.points = {{0, 0}, {10, 0}, {10, 3}};
    l.bulges = {0, 0, std::tan(sweep / 4)};
    faces.push_back({"line and arc", l});
  }
  {
    LoopInput l;
    l.points = {{0, -2}, {2, 0}, {1, -1}};
    l.bulges = {std::tan(kPi / 8), 0, -std::tan(kPi / 8)};
    faces.push_back({"two arcs", l});
  }
  for (auto& [name, loop] : faces) {
    auto f = std::make_shared<const Face>(build_face({loop}, name));
    ASSERT_LT(sharpest_corner(*f), 1e-6) << name << ": not a cusp";
    for (double size : {default_size(*f), 0.3 * default_size(*f)}) {
      Mesh m = mesh_face(f, size);
      check_mesh(m, *f, name + " at size " + std::to_string(size));
      EXPECT_GT(quality_report(m).min_scaled_jacobian, 0.0) << name;
    }
  }
}

TEST(MeshQuads, GradingPutsLayersAcrossThinParts) {
  // A plate 10 x 4 with a thin 6 x 0.2 tongue: with the size field from the medial radius the
  // tongue wants 4 elements across (2 r / 4 = 0.05 there); the kernel of the plate next to it, whose
  // side holds the tongue's end, trades that against its own size (3 here). Uniform: 1 across.
  LoopInput loop;
  loop.points = {{0, 0}, {10, 0}, {10, 4}, {0, 4}, {0, 2.1}, {-6, 2.1}, {-6, 1.9}, {0, 1.9}};
  auto f = std::make_shared<const Face>(build_face({loop}, "tongue"));
  MedialObject mo = compute_medial_axis_2d(f);
  auto sd = subdivide::subdivide_face(mo);
  QuadMeshOptions o;
  o.size = 0.5;
  Mesh uniform = mesh_quads(sd, o);
  o.size_at = medial_size_field(mo, {0.5, 4.0, 0.05});
  Mesh graded = mesh_quads(sd, o);
  check_mesh(graded, *f, "graded");
  auto across_tongue = [](const Mesh& m) {  // quads crossed by the line x = -3 in the tongue
    int n = 0;
    for (std::size_t c = 0; c < m.num_cells(); ++c) {
      double lo = INFINITY, hi = -INFINITY;
      for (int id : m.cell(c)) { lo = std::min(lo, m.nodes[id].x); hi = std::max(hi, m.nodes[id].x); }
      n += lo < -3 && hi > -3;
    }
    return n;
  };
  EXPECT_EQ(across_tongue(uniform), 1);
  EXPECT_GE(across_tongue(graded), 3);
  // The plate away from the tongue keeps sizes near 0.5: far fewer quads than a uniform 0.05 mesh.
  EXPECT_LT(graded.num_cells(), 40.0 * 4.0 / (0.05 * 0.05) / 10);
}

// The arcs' chord budget (QuadMeshOptions::arc_area_budget, 0.4% of the face's area) where arcs turn
// both ways: an annulus' outer chords cut area off, its inner ones add it back, so its area error
// is at most the larger of the two, and each circle may have the whole budget. A thin annulus
// (radii 5 and 6, a tube's section) had about 100 intervals per circle when the two shared it; now
// about three quarters, with the area within the budget. A disc (arcs all one way) keeps the rule.
TEST(MeshQuads, OppositeArcsShareTheChordBudgetByTheirNetError) {
  const double budget = QuadMeshOptions{}.arc_area_budget;
  // The summed rule for one full circle of radius R whose share of the budget is `share`.
  auto summed_rule = [](double R, double share) {
    int n = 12;
    while (0.5 * R * R * (2 * kPi - n * std::sin(2 * kPi / n)) > share) ++n;
    return n;
  };
  auto per_circle = [](const Mesh& m, const Face& f, double R) {  // boundary facets on radius R
    int n = 0;
    for (std::size_t k = 0; k < m.num_facets(); ++k) {
      const auto fv = m.facet(k);
      const Vec3 mid = (m.nodes[fv[0]] + m.nodes[fv[1]]) * 0.5;
      n += std::abs(std::hypot(mid.x, mid.y) - R) < 0.05 * R;
    }
    (void)f;
    return n;
  };
  auto area = [](const Mesh& m) {
    double a = 0;
    for (std::size_t c = 0; c < m.num_cells(); ++c) {
      const auto q = m.cell(c);
      for (int i = 0; i < 4; ++i) {
        const Vec3 &p = m.nodes[q[i]], &r = m.nodes[q[(i + 1) % 4]];
        a += 0.5 * (p.x * r.y - r.x * p.y);
      }
    }
    return std::abs(a);
  };
  {
    auto f = std::make_shared<const Face>(tf::annulus(5, 6, 4));
    const Mesh m = mesh_face(f, 2.0);
    check_mesh(m, *f, "annulus");
    const double A = kPi * (36 - 25), len = 2 * kPi * 11;
    const int old_out = summed_rule(6, budget * A * (2 * kPi * 6) / len), old_in = summed_rule(5, budget * A * (2 * kPi * 5) / len);
    const int n_out = per_circle(m, *f, 6), n_in = per_circle(m, *f, 5);
    EXPECT_GT(old_out, 90);  // the summed rule's counts
    EXPECT_GT(old_in, 90);
    EXPECT_LT(n_out, 0.8 * old_out);
    EXPECT_LT(n_in, old_in);  // tied to the outer circle by the mapped kernels
    EXPECT_GE(n_out, summed_rule(6, budget * A));  // each circle within the whole budget
    EXPECT_GE(n_in, summed_rule(5, budget * A));
    EXPECT_LE(std::abs(area(m) - A) / A, budget * (1 + 1e-9));
  }
  {
    auto f = std::make_shared<const Face>(tf::disc(6, 4));
    const Mesh m = mesh_face(f, 2.0);
    check_mesh(m, *f, "disc");
    // All its chords lose area: each arc keeps the summed rule's share (its pieces round up).
    EXPECT_GE(per_circle(m, *f, 6), summed_rule(6, budget * kPi * 36));
    EXPECT_LE(std::abs(area(m) - kPi * 36) / (kPi * 36), budget * (1 + 1e-9));
  }
}

// Totals given per object edge (QuadMeshOptions::edge_intervals, as the interval assignment over
// several kernels gives them): each edge gets exactly its total, and its nodes are spaced uniformly
// over the whole edge even where the face's own cuts split it (their ends move), so that another
// face sharing the edge with the same total has its nodes at the same points.
TEST(MeshQuads, GivenEdgeTotalsAreMetWithUniformNodes) {
  for (const auto& [name, face] : std::vector<std::pair<std::string, Face>>{
           {"L", tf::l_shape(2, 1)}, {"plate", tf::rectangle_with_holes(10, 3, 3, 1)}}) {
    SCOPED_TRACE(name);
    auto f = std::make_shared<const Face>(face);
    const double size = default_size(*f);
    MedialObject mo = compute_medial_axis_2d(f);
    auto sd = subdivide::subdivide_face(mo);
    // Edges the subdivision splits: the interesting ones.
    std::map<int, int> pieces;
    for (const auto& c : sd.curves)
      if (c.role == subdivide::CurveRole::Boundary) ++pieces[c.object_edge];
    // Feasible totals that differ from the face's own: its assignment at 0.7 times the size.
    QuadMeshOptions fine;
    fine.size = 0.7 * size;
    IntervalOptions io;
    io.objective = IntervalObjective::Stretch;
    const IntervalSolution sol = assign_intervals(quad_interval_problem(sd, fine), io);
    QuadMeshOptions o;
    o.size = size;
    for (std::size_t c = 0; c < sd.curves.size(); ++c)
      if (sd.curves[c].role == subdivide::CurveRole::Boundary) o.edge_intervals[sd.curves[c].object_edge] += sol.intervals[c];
    int split = 0;
    for (const ObjectEdge& e : f->edges) split += pieces[e.id] > 1 && e.kind == CurveKind::Line;
    EXPECT_GT(split, 0) << "no edge split by a cut: the test shows nothing";
    Mesh m = mesh_quads(sd, o);
    check_mesh(m, *f, name);
    for (const ObjectEdge& e : f->edges) {
      if (!o.edge_intervals.count(e.id) || e.kind != CurveKind::Line) continue;
      const int n = o.edge_intervals.at(e.id);
      std::set<int> nodes;
      int facets = 0;
      for (std::size_t k = 0; k < m.num_facets(); ++k)
        if (m.facet_entity[k] == e.id) {
          ++facets;
          for (int v : m.facet(k)) nodes.insert(v);
        }
      EXPECT_EQ(facets, n) << "edge " << e.id;
      // Uniform: the nodes' fractions along the edge are i / n.
      const Vec2 a = f->vertices[e.v0].p, b = f->vertices[e.v1].p;
      std::vector<double> t;
      for (int v : nodes) t.push_back(dot(Vec2(m.nodes[v].x, m.nodes[v].y) - a, b - a) / dot(b - a, b - a));
      std::sort(t.begin(), t.end());
      ASSERT_EQ(t.size(), static_cast<std::size_t>(n + 1));
      for (int i = 0; i <= n; ++i) EXPECT_NEAR(t[i], static_cast<double>(i) / n, 1e-9) << "edge " << e.id << " node " << i;
    }
  }
}
