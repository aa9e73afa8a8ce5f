// The kernel mesher and assembly (meshing/kernel_mesher.hpp) on fragmented parts written here with
// Gmsh OCC: a box with a boss cut at the plate's top plane, a thin plate next to a thick domed
// block, an L of two boxes. Each KernelModel is filled as the decomposition would: schemes from
// recognise_sweep on read_solids(brep), original faces found geometrically on the unfragmented
// part. Checked: a valid conformal assembly (mesh_assembly_check.hpp), no inverted cell, volume
// within 0.5% of the CAD part, every cell in a kernel, facets only on original faces (and on them
// geometrically), the hex share of the sweep kernels; meshio reads the written files.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include <gmsh.h>

#include "core/errors.hpp"
#include "io/solid_reader.hpp"
#include "meshing/kernel_intervals.hpp"
#include "meshing/kernel_mesher.hpp"
#include "meshing/mesh_assembly_check.hpp"
#include "meshing/mesh_writers.hpp"
#include "meshing/quality.hpp"
#include "meshing/sweep_mesher.hpp"
#include "subdivide/solid_decomposition.hpp"
#include "subdivide/sweep_recognition.hpp"
#include "support/test_solids.hpp"

namespace medmesh::meshing {
namespace {

namespace fs = std::filesystem;

struct Part {
  subdivide::KernelModel model;
  std::string original;  // the unfragmented part (BREP)
  double min_radius = 1e300;  // of its curved faces
};

// Writes the fragmented kernels and the fused part (BREP files) made by `make`, which returns the
// pieces as OCC volumes; fills the KernelModel from the written files.
Part make_part(const std::string& name, double min_radius, const std::function<std::vector<int>()>& make) {
  Part p;
  p.min_radius = min_radius;
  const std::string dir = test::solid_fixture_dir();
  p.model.brep_path = dir + "/kernels_" + name + ".brep";
  p.original = dir + "/kernels_" + name + "_part.brep";
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  for (int pass = 0; pass < 2; ++pass) {
    gmsh::model::add("kernels-" + name + std::to_string(pass));
    std::vector<int> vols = make();
    gmsh::vectorpair obj{{3, vols[0]}}, tools, out;
    std::vector<gmsh::vectorpair> map;
    for (std::size_t i = 1; i < vols.size(); ++i) tools.push_back({3, vols[i]});
    if (pass == 0)
      gmsh::model::occ::fragment(obj, tools, out, map);
    else
      gmsh::model::occ::fuse(obj, tools, out, map);
    gmsh::model::occ::synchronize();
    gmsh::write(pass == 0 ? p.model.brep_path : p.original);
    gmsh::model::remove();
  }
  // Original faces: the face of the fused part (trimmed: closest_point) each boundary face of a
  // kernel lies on.
  const std::vector<Solid> whole = read_solids(p.original);
  const std::vector<Solid> kernels = read_solids(p.model.brep_path);
  std::map<int, int> uses;
  for (const Solid& s : kernels)
    for (const SolidFace& f : s.faces) ++uses[f.id];
  for (const Solid& s : kernels) {
    for (const SolidFace& f : s.faces) {
      if (uses[f.id] != 1) continue;
      // A point of the kernel face: the centroid of its largest triangle.
      std::size_t best = 0;
      double area = -1;
      for (std::size_t t = 0; t < s.boundary.triangles.size(); ++t) {
        if (s.boundary.triangle_face[t] != f.id) continue;
        const auto& tri = s.boundary.triangles[t];
        const double a = norm(cross(s.boundary.nodes[tri[1]] - s.boundary.nodes[tri[0]], s.boundary.nodes[tri[2]] - s.boundary.nodes[tri[0]]));
        if (a > area) area = a, best = t;
      }
      const auto& tri = s.boundary.triangles[best];
      const Vec3 c = (s.boundary.nodes[tri[0]] + s.boundary.nodes[tri[1]] + s.boundary.nodes[tri[2]]) / 3.0;
      double bd = 1e300;
      int bf = -1;
      for (const SolidFace& of : whole.at(0).faces) {
        const double dd = whole[0].geometry->closest_point(of.id, c).distance;
        if (dd < bd) bd = dd, bf = of.id;
      }
      p.model.original_face[f.id] = bf;
    }
    subdivide::SolidKernel k;
    k.volume = s.id;
    k.volume_value = s.volume;
    k.scheme = subdivide::recognise_sweep(s).sweepable ? subdivide::KernelScheme::Sweep : subdivide::KernelScheme::Tet;
    k.name = "kernel_" + std::to_string(p.model.kernels.size()) + "_" + subdivide::to_string(k.scheme);
    p.model.kernels.push_back(k);
  }
  p.model.solid_id = whole.at(0).id;
  p.model.solid_volume = whole.at(0).volume;
  return p;
}

const Part& boss_part() {
  static const Part p = make_part("boss", 0.6, [] {
    return std::vector<int>{gmsh::model::occ::addBox(0, 0, 0, 4, 3, 1), gmsh::model::occ::addCylinder(2, 1.5, 1, 0, 0, 1, 0.6)};
  });
  return p;
}
const Part& plate_block_part() {
  static const Part p = make_part("plate_block", 0.4, [] {
    const int thin = gmsh::model::occ::addBox(0, 0, 0, 3, 2, 0.3);
    const int block = gmsh::model::occ::addBox(3, 0, 0, 1, 2, 1.2);
    const int dome = gmsh::model::occ::addSphere(3.5, 1, 1.2, 0.4);
    gmsh::vectorpair out;
    std::vector<gmsh::vectorpair> map;
    gmsh::model::occ::fuse({{3, block}}, {{3, dome}}, out, map);
    return std::vector<int>{thin, out.at(0).second};
  });
  return p;
}
const Part& l_part() {
  static const Part p = make_part("l", 1e300, [] {
    return std::vector<int>{gmsh::model::occ::addBox(0, 0, 0, 2, 1, 1), gmsh::model::occ::addBox(0, 1, 0, 1, 1, 1)};
  });
  return p;
}

// A flat box A and a taller box B beside it: A sweeps along z (height 0.5), B along x (its side
// facing A is split at A's top), so the face they share is meshed by A's layers in z and by B's
// source-face nodes in z: with 3 layers they cannot agree.
const Part& step_part() {
  static const Part p = make_part("step", 1e300, [] {
    return std::vector<int>{gmsh::model::occ::addBox(0, 0, 0, 2, 1, 0.5), gmsh::model::occ::addBox(0, 1, 0, 1, 1.5, 1)};
  });
  return p;
}

// A unit box with a spherical top (not sweepable: the sphere contains no direction; a logical
// cube) standing on a plain unit box.
const Part& domed_cube_part() {
  static const Part p = make_part("domed_cube", 5.5, [] {
    const int box = gmsh::model::occ::addBox(0, 0, 0, 1, 1, 2);
    const int ball = gmsh::model::occ::addSphere(3, 3, -3, 5.5);  // pole and seam outside the box
    gmsh::vectorpair out;
    std::vector<gmsh::vectorpair> map;
    gmsh::model::occ::intersect({{3, box}}, {{3, ball}}, out, map);
    return std::vector<int>{out.at(0).second, gmsh::model::occ::addBox(0, 0, -1, 1, 1, 1)};
  });
  return p;
}

struct Checked {
  KernelMeshReport report;
  Mesh mesh;
};

// Every invariant of an assembled kernel mesh of `part`.
Checked check_part(const Part& part, double size, int layers = 0, bool assign_intervals = true) {
  Checked out;
  KernelMeshOptions o;
  o.size = size;
  o.layers = layers;
  o.assign_intervals = assign_intervals;
  out.mesh = mesh_kernels(part.model, o, &out.report);
  const Mesh& m = out.mesh;
  const std::size_t nk = part.model.kernels.size();
  const std::vector<Solid> whole = read_solids(part.original);
  const double diag = whole[0].diagonal();

  const AssemblyCheck a = check_assembly(m, 1e-9 * diag);
  EXPECT_TRUE(a.valid()) << a.duplicate_nodes << " dup, " << a.unused_nodes << " unused, " << a.non_manifold_faces
                         << " non-manifold, " << a.open_faces << " open, " << a.stray_facets << " stray";
  EXPECT_GT(a.interior_faces, 0u);
  EXPECT_EQ(a.boundary_faces, m.num_facets());

  const QualityReport q = quality_report(m);
  EXPECT_EQ(q.non_positive, 0u);

  double volume = 0, hex = 0;
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    const double v = signed_cell_volume(m, c);
    volume += v;
    if (m.cell_types[c] == CellType::Hex8) hex += v;
    EXPECT_GE(m.cell_kernel[c], 0);
    EXPECT_LT(m.cell_kernel[c], static_cast<int>(nk));
  }
  EXPECT_NEAR(volume, part.model.solid_volume, 0.005 * part.model.solid_volume);
  EXPECT_NEAR(out.report.mesh_volume, volume, 1e-9 * volume);
  EXPECT_NEAR(out.report.hex_share, hex / volume, 1e-12);
  EXPECT_EQ(m.kernel_names.size(), nk);
  EXPECT_EQ(m.kernel_schemes.size(), nk);
  EXPECT_EQ(out.report.kernels.size(), nk);

  // Facets only on original faces, every original face covered, each facet on its face.
  std::set<int> orig;
  for (const SolidFace& f : whole[0].faces) orig.insert(f.id);
  const std::vector<int> ents = m.facet_entities();
  EXPECT_EQ(std::set<int>(ents.begin(), ents.end()), orig);
  // Facet nodes on the face (exactly, up to the CAD queries' tolerance); facet centroids within the
  // chord error of the size (curved faces).
  double worst_node = 0, worst_centroid = 0;
  for (std::size_t f = 0; f < m.num_facets(); ++f) {
    Vec3 c{};
    for (int v : m.facet(f)) {
      const Vec3 p = m.nodes[static_cast<std::size_t>(v)];
      c = c + p;
      const double d = whole[0].geometry->closest_point(m.facet_entity[f], p).distance;
      worst_node = std::max(worst_node, d);
    }
    c = c / static_cast<double>(m.facet(f).size());
    worst_centroid = std::max(worst_centroid, whole[0].geometry->closest_point(m.facet_entity[f], c).distance);
  }
  // The reader's closest point trims a face by its boundary triangulation (edges of 0.02 diag by
  // default), whose chords cut inside arcs of radius r by up to (0.02 diag)^2 / (8 r).
  const double chord = 0.02 * diag;
  EXPECT_LT(worst_node, 1e-5 * diag + 2 * chord * chord / (8 * part.min_radius));
  EXPECT_LT(worst_centroid, 0.1 * size);
  for (const std::string& w : out.report.warnings) std::cout << "  warning: " << w << "\n";
  for (const KernelOutcome& k : out.report.kernels)
    std::cout << "  " << k.name << ": " << to_string(k.scheme) << ", " << k.cells << " cells, volume " << k.mesh_volume
              << " (CAD " << k.cad_volume << ")\n";
  std::cout << "  hex share " << out.report.hex_share << ", volume " << volume << " (CAD " << part.model.solid_volume << ")\n";
  // Hex share: the kernels meshed by sweeping or mapping, by their mesh volumes.
  double swept = 0;
  for (const KernelOutcome& k : out.report.kernels) {
    if (k.scheme == MeshScheme::Sweep || k.scheme == MeshScheme::Mapped) swept += k.mesh_volume;
    EXPECT_GT(k.cells, 0u) << k.name;
    EXPECT_NEAR(k.mesh_volume, k.cad_volume, 0.01 * k.cad_volume) << k.name;
    if (k.requested != subdivide::KernelScheme::Tet && k.scheme == MeshScheme::Tet) {
      EXPECT_FALSE(k.fallback.empty()) << k.name;
    }
  }
  EXPECT_NEAR(out.report.hex_share, swept / volume, 1e-9);
  return out;
}

TEST(KernelMesher, BoxWithBossAllHex) {
  // The boss's footprint splits the plate's top into a ring and a disc: the plate is a sweep from
  // those two faces, the boss one from its top; the circle they share gets one count (the boss's
  // chord budget), shared out over the ring's pieces of it. All hex.
  const Part& p = boss_part();
  ASSERT_EQ(p.model.kernels.size(), 2u);
  const Checked c = check_part(p, 0.2);
  for (const auto& k : c.report.kernels) EXPECT_EQ(k.scheme, MeshScheme::Sweep) << k.name << ": " << k.fallback;
  EXPECT_TRUE(c.report.warnings.empty()) << c.report.warnings.front();
  EXPECT_NEAR(c.report.hex_share, 1.0, 1e-12);
  // Without the joint assignment each kernel takes its own counts (the plate's two source faces
  // agree with each other through the plate's own assignment, not with the boss): they disagree on
  // the face they share, and the smaller, the boss, goes to tets, with pyramids on the plate's quads.
  const Checked alone = check_part(p, 0.2, 0, false);
  const int boss = p.model.kernels[0].volume_value < p.model.kernels[1].volume_value ? 0 : 1;
  EXPECT_EQ(alone.report.kernels[static_cast<std::size_t>(boss)].scheme, MeshScheme::Tet);
  EXPECT_EQ(alone.report.kernels[static_cast<std::size_t>(1 - boss)].scheme, MeshScheme::Sweep);
  std::size_t pyramids = 0;
  for (CellType t : alone.mesh.cell_types) pyramids += t == CellType::Pyramid5;
  EXPECT_GT(pyramids, 0u);
}

TEST(KernelMesher, ThinPlateSweptNextToTetBlock) {
  const Part& p = plate_block_part();
  ASSERT_EQ(p.model.kernels.size(), 2u);
  const Checked c = check_part(p, 0.15);
  int thin = p.model.kernels[0].volume_value < p.model.kernels[1].volume_value ? 0 : 1;
  EXPECT_EQ(c.report.kernels[static_cast<std::size_t>(thin)].scheme, MeshScheme::Sweep);
  EXPECT_EQ(c.report.kernels[static_cast<std::size_t>(1 - thin)].scheme, MeshScheme::Tet);
  EXPECT_GT(c.report.hex_share, 0.9 * p.model.kernels[static_cast<std::size_t>(thin)].volume_value / p.model.solid_volume);
}

TEST(KernelMesher, LOfTwoBoxes) {
  const Part& p = l_part();
  ASSERT_EQ(p.model.kernels.size(), 2u);
  for (const auto& k : p.model.kernels) EXPECT_EQ(k.scheme, subdivide::KernelScheme::Sweep);
  const Checked c = check_part(p, 0.25);
  // At least the larger box stays hex; the smaller one too, or it went to tets with a reason.
  const int big = p.model.kernels[0].volume_value > p.model.kernels[1].volume_value ? 0 : 1;
  EXPECT_EQ(c.report.kernels[static_cast<std::size_t>(big)].scheme, MeshScheme::Sweep);
  EXPECT_GT(c.report.hex_share, 0.99 * 2.0 / 3.0);
}

// A block A, a strip X beside it (x 1.2 to 1.5) and a wall W on A's top that covers A only up to
// y = 2.3: W's footprint splits A's top there, which puts a vertex on the curve A and X share, part
// way along X's sweep in y (its linking side). X's layers then run in two bands, 0 to 2.3 and 2.3 to
// 3, of their own counts, and A's side face (a source face) takes the same nodes on that curve:
// uniform layers would put no plane through the vertex at size 0.2 (2.3 / 3 of 15 layers is 11.5).
const Part& banded_part() {
  static const Part p = make_part("banded", 1e300, [] {
    return std::vector<int>{gmsh::model::occ::addBox(0, 0, 0, 1.2, 3, 0.4), gmsh::model::occ::addBox(1.2, 0, 0, 0.3, 3, 0.4),
                            gmsh::model::occ::addBox(0, 0, 0.4, 1.2, 2.3, 0.5)};
  });
  return p;
}

TEST(KernelMesher, VertexPartWayAlongALinkingSideGetsALayerPlane) {
  const Part& p = banded_part();
  ASSERT_EQ(p.model.kernels.size(), 3u);
  const Checked c = check_part(p, 0.2);
  EXPECT_TRUE(c.report.intervals_assigned);
  EXPECT_TRUE(c.report.warnings.empty()) << c.report.warnings.front();
  for (const auto& k : c.report.kernels) EXPECT_EQ(k.scheme, MeshScheme::Sweep) << k.name << ": " << k.fallback;
  EXPECT_NEAR(c.report.hex_share, 1.0, 1e-12);
  // A layer of nodes through the vertex (1.2, 2.3, 0.4): some mesh node is there.
  double nearest = 1e300;
  for (const Vec3& q : c.mesh.nodes) nearest = std::min(nearest, dist(q, Vec3{1.2, 2.3, 0.4}));
  EXPECT_LT(nearest, 1e-9);
}

TEST(KernelMesher, HexKernelsThatDisagreeGiveUpTheSmaller) {
  // Without the interval assignment each kernel takes its own counts: they differ on the face they
  // share, and the smaller kernel goes to tets (with pyramids on the larger one's quads).
  const Part& p = step_part();
  ASSERT_EQ(p.model.kernels.size(), 2u);
  for (const auto& k : p.model.kernels) EXPECT_EQ(k.scheme, subdivide::KernelScheme::Sweep);
  const Checked c = check_part(p, 0.25, 3, false);
  const std::size_t small = p.model.kernels[0].volume_value < p.model.kernels[1].volume_value ? 0 : 1;
  EXPECT_EQ(c.report.kernels[small].scheme, MeshScheme::Tet);
  EXPECT_NE(c.report.kernels[small].fallback.find(c.report.kernels[1 - small].name), std::string::npos)
      << c.report.kernels[small].fallback;
  EXPECT_EQ(c.report.kernels[1 - small].scheme, MeshScheme::Sweep);
  ASSERT_EQ(c.report.warnings.size(), 1u);
  EXPECT_FALSE(c.report.intervals_assigned);
  std::size_t pyramids = 0;
  for (CellType t : c.mesh.cell_types) pyramids += t == CellType::Pyramid5;
  EXPECT_GT(pyramids, 0u);
}

// Issue 5, item 5: with one interval assignment over both kernels, the same part (3 layers asked)
// comes out all hex: the x-sweep's source face takes 3 intervals on its curve under the z-sweep's
// top, and the z-sweep's source takes the x-sweep's layers on the edge they share.
TEST(KernelMesher, IntervalAssignmentMakesSharedFacesAgree) {
  const Part& p = step_part();
  const Checked c = check_part(p, 0.25, 3);
  EXPECT_TRUE(c.report.intervals_assigned);
  EXPECT_TRUE(c.report.warnings.empty()) << c.report.warnings.front();
  for (const auto& k : c.report.kernels) EXPECT_EQ(k.scheme, MeshScheme::Sweep) << k.name << ": " << k.fallback;
  EXPECT_NEAR(c.report.hex_share, 1.0, 1e-12);
}

// A prism on a trapezoid (sides 1.6 and 1 along y, so its mapped source face needs a compromise
// count on both) beside a unit cube on its short side. Meshed on their own they disagree on that
// side (about 6 against 5 intervals at size 0.2); assigned together they agree, all hex.
const Part& trapezoid_part() {
  static const Part p = make_part("trapezoid", 1e300, [] {
    auto& occ = gmsh::model::occ::addPoint;
    const std::vector<int> pts{occ(0, 0, 0, 0, -1), occ(2, 0, 0, 0, -1), occ(2, 1, 0, 0, -1), occ(0, 1.6, 0, 0, -1)};
    std::vector<int> lines;
    for (std::size_t i = 0; i < pts.size(); ++i) lines.push_back(gmsh::model::occ::addLine(pts[i], pts[(i + 1) % pts.size()]));
    const int face = gmsh::model::occ::addPlaneSurface({gmsh::model::occ::addCurveLoop(lines)});
    gmsh::vectorpair out;
    gmsh::model::occ::extrude({{2, face}}, 0, 0, 0.6, out);
    int vol = -1;
    for (const auto& [d, t] : out)
      if (d == 3) vol = t;
    return std::vector<int>{vol, gmsh::model::occ::addBox(2, 0, 0, 1, 1, 0.6)};
  });
  return p;
}

TEST(KernelMesher, IntervalAssignmentOnATrapezoidAndACube) {
  const Part& p = trapezoid_part();
  ASSERT_EQ(p.model.kernels.size(), 2u);
  for (const auto& k : p.model.kernels) ASSERT_EQ(k.scheme, subdivide::KernelScheme::Sweep);
  // Alone: the two disagree and one goes to tets.
  const Checked alone = check_part(p, 0.2, 0, false);
  EXPECT_LT(alone.report.hex_share, 1.0);
  EXPECT_EQ(alone.report.warnings.size(), 1u);
  // Together: all hex, no warning.
  const Checked both = check_part(p, 0.2);
  EXPECT_TRUE(both.report.intervals_assigned);
  EXPECT_TRUE(both.report.warnings.empty()) << both.report.warnings.front();
  EXPECT_NEAR(both.report.hex_share, 1.0, 1e-12);

  // The assignment itself: the shared side, the trapezoid's long side and the cube's far side
  // have one count; both sweeps have the same layers (they share linking curves); every linking
  // curve has the layers of its kernel.
  const std::vector<Solid> solids = read_solids(p.model.brep_path);
  std::vector<HexKernelIntervals> in;
  for (const Solid& s : solids) {
    HexKernelIntervals h;
    h.kernel = static_cast<int>(in.size());
    h.solid = &s;
    const auto rec = subdivide::recognise_sweep(s);
    ASSERT_TRUE(rec.sweepable);
    h.sweep_spec = rec.sweep;
    in.push_back(h);
  }
  KernelIntervalOptions io;
  io.size = 0.2;
  const KernelIntervals iv = assign_kernel_intervals(in, io);
  EXPECT_TRUE(iv.with_source_faces);
  ASSERT_EQ(iv.layers.size(), 2u);
  EXPECT_EQ(iv.layers.at(0), iv.layers.at(1));
  EXPECT_EQ(iv.layers.at(0), 3);  // 0.6 / 0.2
  std::vector<int> along_y;  // counts of the edges along y at z = 0 (x = 0, 2, 3)
  for (const Solid& s : solids)
    for (const SolidEdge& e : s.edges) {
      const Vec3 a = e.polyline.front(), b = e.polyline.back();
      const Vec3 d = b - a;
      if (std::abs(d.z) > 1e-9 * norm(d)) {
        EXPECT_EQ(iv.edge_intervals.at(e.id), iv.layers.at(0)) << "linking edge " << e.id;
      } else if (std::abs(d.x) < 1e-9 && std::abs(a.z) < 1e-9) {
        along_y.push_back(iv.edge_intervals.at(e.id));
      }
    }
  ASSERT_GE(along_y.size(), 3u);
  for (int n : along_y) EXPECT_EQ(n, along_y.front());
  EXPECT_GE(along_y.front(), 5);
  EXPECT_LE(along_y.front(), 8);
}

// A rib on a plate, cut as the decomposition cuts a junction: the plate with a hole, the plug
// filling the hole, a stub on the plug and the rib on the stub. The plug's top is split into the
// stub's footprint and a ring around it, so the plug is a sweep whose source side is two faces
// (meshed each, joined on their common edges); every kernel shares faces with two others.
const Part& junction_part() {
  static const Part p = make_part("junction", 1e300, [] {
    auto& occ = gmsh::model::occ::addBox;
    return std::vector<int>{occ(0, 0, 0, 4, 3, 0.5, -1), occ(1, 1, 0, 2, 1, 0.5, -1), occ(1.5, 1.25, 0.5, 1, 0.5, 0.25, -1),
                            occ(1.5, 1.25, 0.75, 1, 0.5, 1.5, -1)};
  });
  return p;
}

TEST(KernelMesher, SweepWithASplitSourceSideJoinsItsFaces) {
  const Part& p = junction_part();
  ASSERT_EQ(p.model.kernels.size(), 4u);
  const std::vector<Solid> solids = read_solids(p.model.brep_path);
  int split = 0;
  for (const Solid& s : solids) {
    const auto rec = subdivide::recognise_sweep(s);
    ASSERT_TRUE(rec.sweepable) << rec.reason;
    if (rec.sweep.source_faces.size() == 2) {
      ++split;
      EXPECT_NEAR(std::abs(rec.sweep.direction.z), 1.0, 1e-12);
      EXPECT_NEAR(rec.sweep.height, 0.5, 1e-9);
      EXPECT_NEAR(rec.sweep.source_area, 2.0, 1e-6);
      // The edges between the two source faces are inside the section: no linking face.
      EXPECT_EQ(rec.sweep.linking_face_of_edge.size(), 4u);
    }
  }
  EXPECT_EQ(split, 1);  // the plug
  const Checked c = check_part(p, 0.125);
  EXPECT_TRUE(c.report.warnings.empty()) << c.report.warnings.front();
  for (const auto& k : c.report.kernels) EXPECT_EQ(k.scheme, MeshScheme::Sweep) << k.name << ": " << k.fallback;
  EXPECT_NEAR(c.report.hex_share, 1.0, 1e-12);
}

// The foot of an open box's walls with its floor's frame: a ring 3 wide (12 x 8 outside, the hole
// [0.6, 11.4] x [0.6, 7.4]) under the walls' ring 2 wide. The lower ring is a sweep from its split
// top: the walls' ring and the frame 1 wide inside it. Each of the frame's corner squares takes one
// interval along the walls' ring's inner edge, where the walls' ring has one piece: spread evenly
// over that edge, the square's cut end moved 2.8 times its width along and its quad folded (the
// sweep fell back to tets); the edge's nodes now follow the frame's pieces.
const Part& ring_under_walls_part() {
  static const Part p = make_part("ring_under_walls", 1e300, [] {
    namespace occ = gmsh::model::occ;
    gmsh::vectorpair lower, upper;
    std::vector<gmsh::vectorpair> map;
    occ::cut({{3, occ::addBox(0, 0, 0, 12, 8, 0.4)}}, {{3, occ::addBox(0.6, 0.6, 0, 10.8, 6.8, 0.4)}}, lower, map);
    occ::cut({{3, occ::addBox(0, 0, 0.4, 12, 8, 0.6)}}, {{3, occ::addBox(0.4, 0.4, 0.4, 11.2, 7.2, 0.6)}}, upper, map);
    return std::vector<int>{lower.front().second, upper.front().second};
  });
  return p;
}

TEST(KernelMesher, SplitSourceSideWithAThinRingKeepsItsCornerSquares) {
  const Part& p = ring_under_walls_part();
  ASSERT_EQ(p.model.kernels.size(), 2u);
  int split = 0;
  for (const Solid& s : read_solids(p.model.brep_path)) {
    const auto rec = subdivide::recognise_sweep(s);
    ASSERT_TRUE(rec.sweepable) << rec.reason;
    split += rec.sweep.source_faces.size() == 2;
  }
  EXPECT_EQ(split, 1);  // the lower ring, from its split top
  const Checked c = check_part(p, 0.6);
  EXPECT_TRUE(c.report.warnings.empty()) << c.report.warnings.front();
  for (const auto& k : c.report.kernels) EXPECT_EQ(k.scheme, MeshScheme::Sweep) << k.name << ": " << k.fallback;
  EXPECT_NEAR(c.report.hex_share, 1.0, 1e-12);
}

// A block with a boss standing flush with its side x = 0, and a plate beside it: the boss's
// footprint splits the block's top into two faces and puts two vertices on the top edge of the
// block's side x = 0, which the bottom (its target) does not have. The block is still a sweep from
// its split top: those vertices' images fall on the bottom's edge (nodes there, no CAD vertex),
// whose count is the sum of the three source curves swept onto it.
const Part& flush_boss_part() {
  static const Part p = make_part("flush_boss", 1e300, [] {
    auto& occ = gmsh::model::occ::addBox;
    return std::vector<int>{occ(0, 0, 0, 1.25, 1.5, 0.5, -1), occ(0, 0.3, 0.5, 0.9, 0.8, 0.9, -1),
                            occ(1.25, 0, 0, 1.75, 1.5, 0.5, -1)};
  });
  return p;
}

TEST(KernelMesher, SourceSideVerticesWithoutTargetImagesLandOnTargetEdges) {
  const Part& p = flush_boss_part();
  ASSERT_EQ(p.model.kernels.size(), 3u);
  const std::vector<Solid> solids = read_solids(p.model.brep_path);
  int split = 0;
  for (const Solid& s : solids) {
    const auto rec = subdivide::recognise_sweep(s);
    ASSERT_TRUE(rec.sweepable) << rec.reason;
    if (rec.sweep.source_faces.size() != 2) continue;
    ++split;  // the block, swept down from its top
    EXPECT_NEAR(rec.sweep.direction.z, -1.0, 1e-12);
    // Alone (its own interval assignment), it is all hex too.
    SweepMeshOptions o;
    o.size = 0.15;
    const Mesh m = sweep_mesh(s, rec.sweep, o);
    EXPECT_GT(m.num_cells(), 0u);
    double v = 0;
    for (std::size_t c = 0; c < m.num_cells(); ++c) v += signed_cell_volume(m, c);
    EXPECT_NEAR(v, s.volume, 1e-9 * s.volume);
  }
  EXPECT_EQ(split, 1);
  const Checked c = check_part(p, 0.15);
  EXPECT_TRUE(c.report.warnings.empty()) << c.report.warnings.front();
  for (const auto& k : c.report.kernels) EXPECT_EQ(k.scheme, MeshScheme::Sweep) << k.name << ": " << k.fallback;
  EXPECT_NEAR(c.report.hex_share, 1.0, 1e-12);
}

// A block X with a hole through it in z (so z is its only sweep direction), a box Y beside it and
// Z on Y's top (or, mirrored, under Y) over x 0 to 0.6: Z's footprint puts a vertex at x = 0.6 on
// the edge of X's top (bottom) that X shares with Y. X is a sweep in z from the end with that
// vertex (from the other end, the vertex would have no preimage), whichever face id is smaller.
const Part& imprinted_end_part(bool mirrored) {
  auto make = [](bool mirrored) {
    auto& occ = gmsh::model::occ::addBox;
    const double z0 = mirrored ? 0.7 : 0.0, zz = mirrored ? 0.0 : 0.4;
    gmsh::vectorpair out;
    std::vector<gmsh::vectorpair> map;
    gmsh::model::occ::cut({{3, occ(0, 0, z0, 1, 1, 0.4, -1)}}, {{3, gmsh::model::occ::addCylinder(0.5, 0.5, -1, 0, 0, 3, 0.2)}},
                          out, map);
    return std::vector<int>{out.at(0).second, occ(0, 1, z0, 1, 1, 0.4, -1), occ(0, 1, zz, 0.6, 1, 0.7, -1)};
  };
  static const Part top = make_part("imprinted_top", 0.2, [&] { return make(false); });
  static const Part bottom = make_part("imprinted_bottom", 0.2, [&] { return make(true); });
  return mirrored ? bottom : top;
}

TEST(KernelMesher, VertexImprintedOnAnEndMakesThatEndTheSource) {
  for (bool mirrored : {false, true}) {
    const Part& p = imprinted_end_part(mirrored);
    ASSERT_EQ(p.model.kernels.size(), 3u);
    for (const Solid& s : read_solids(p.model.brep_path)) {
      const auto rec = subdivide::recognise_sweep(s);
      ASSERT_TRUE(rec.sweepable) << rec.reason;
      if (s.box_hi.y > 1.5) continue;  // Y or Z
      EXPECT_NEAR(rec.sweep.direction.z, mirrored ? 1.0 : -1.0, 1e-12);  // X: from the imprinted end
      EXPECT_EQ(rec.sweep.unmatched_vertices, 1);
    }
    const Checked c = check_part(p, 0.15);
    EXPECT_TRUE(c.report.warnings.empty()) << c.report.warnings.front();
    for (const auto& k : c.report.kernels) EXPECT_EQ(k.scheme, MeshScheme::Sweep) << k.name << ": " << k.fallback;
    EXPECT_NEAR(c.report.hex_share, 1.0, 1e-12);
  }
}

// Two ribs crossing on a plate, decomposed by the medial decomposition: the plate round the
// crossing, the crossing's plug in the plate and the ribs standing on its cap, all sweeps, meshed
// all hex. (With each rib's feet cut on its own, DecompositionOptions::merge_coplanar_cuts = false,
// the other's edges imprinted on it leave strips 0.025 wide, the cuts' overshoot, on the sweeps'
// source side, which the quad mesher cannot mesh: 47.3% hex here.)
TEST(KernelMesher, CrossingRibsDecomposedMeshAllHex) {
  Part p;
  p.original = test::crossing_ribs_step(0.5);
  p.model = subdivide::decompose_solid(read_solids(p.original).at(0));
  const Checked c = check_part(p, 0.25);
  std::error_code ec;
  fs::remove(p.model.brep_path, ec);
  ASSERT_GE(c.report.kernels.size(), 3u);
  for (const auto& k : c.report.kernels) EXPECT_EQ(k.scheme, MeshScheme::Sweep) << k.name << ": " << k.fallback;
  EXPECT_NEAR(c.report.hex_share, 1.0, 1e-12);
}

// A pipe run cut at its bend's seams: three sweeps stacked end to end (the bend a rotational one).
// Each sweep whose source is a neighbour's target takes that neighbour's quads, so the seams are
// shared faces of one mesh: all hex, conformal (check_part), volume within 0.5%. With the second
// tube turned about its axis, the bend's ends carry each other's seam vertices at no vertex of
// their own (an unmatched vertex on each end) and the two sections are not congruent: meshed on
// its own, the second section's quads would not be the bend's turned ones.
TEST(KernelMesher, PipeRunStackedSweepsShareTheirSeams) {
  for (double turned : {0.0, 1.0}) {
    SCOPED_TRACE(turned);
    Part p;
    p.original = test::pipe_run_step(turned);
    p.min_radius = 0.8;  // the inner wall
    p.model = subdivide::decompose_at_seams(read_solids(p.original).at(0));
    ASSERT_EQ(p.model.kernels.size(), 3u);
    const Checked c = check_part(p, 0.25);
    std::error_code ec;
    fs::remove(p.model.brep_path, ec);
    for (const auto& k : c.report.kernels) EXPECT_EQ(k.scheme, MeshScheme::Sweep) << k.name << ": " << k.fallback;
    EXPECT_NEAR(c.report.hex_share, 1.0, 1e-12);
    EXPECT_TRUE(c.report.warnings.empty());
  }
}

// The same run meshed coarse (size 0.6 on a bend of radius 5): the interval assignment gives the
// bend at least min_sweep_layers (29 for 90 degrees), not the 13 of its arc over the size (0.5%
// of its volume lost to the chords of its layers), and the kernels' volumes hold within 0.45%.
TEST(KernelMesher, CoarsePipeRunBendKeepsItsVolume) {
  Part p;
  p.original = test::pipe_run_step();
  p.min_radius = 0.8;
  p.model = subdivide::decompose_at_seams(read_solids(p.original).at(0));
  ASSERT_EQ(p.model.kernels.size(), 3u);
  KernelMeshOptions o;
  o.size = 0.6;
  KernelMeshReport r;
  std::vector<std::string> lines;
  o.progress = [&](const std::string& line) { lines.push_back(line); };
  const Mesh m = mesh_kernels(p.model, o, &r);
  std::error_code ec;
  fs::remove(p.model.brep_path, ec);
  EXPECT_TRUE(check_assembly(m, 1e-9).valid());
  EXPECT_EQ(quality_report(m).non_positive, 0u);
  EXPECT_NEAR(r.hex_share, 1.0, 1e-12);
  bool bend_seen = false;
  for (const std::string& l : lines)
    if (l.find("in 29 layers") != std::string::npos) bend_seen = true;
  EXPECT_TRUE(bend_seen);
  for (const auto& k : r.kernels) {
    EXPECT_EQ(k.scheme, MeshScheme::Sweep) << k.name << ": " << k.fallback;
    EXPECT_NEAR(k.mesh_volume, k.cad_volume, 0.0045 * k.cad_volume) << k.name;
  }
}

TEST(KernelMesher, SurfaceMesherFailureFallsBackToTetsOnTheReadersTriangles) {
  // A surface mesher that cannot finish (no time at all): the sweep kernel falls back with a
  // warning, and every kernel is meshed with tets on the triangulation read with the kernels.
  const Part& p = plate_block_part();  // its domed block needs Gmsh's surface mesh
  KernelMeshOptions o;
  o.size = 0.3;
  o.surface_timeout_seconds = 1e-9;
  KernelMeshReport r;
  const Mesh m = mesh_kernels(p.model, o, &r);
  const AssemblyCheck a = check_assembly(m, 1e-9);
  EXPECT_TRUE(a.valid());
  EXPECT_GT(a.interior_faces, 0u);
  EXPECT_EQ(a.boundary_faces, m.num_facets());
  EXPECT_EQ(quality_report(m).non_positive, 0u);
  EXPECT_EQ(r.hex_share, 0.0);
  for (const auto& k : r.kernels) EXPECT_EQ(k.scheme, MeshScheme::Tet);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.back().find("surface mesher"), std::string::npos) << r.warnings.back();
  EXPECT_NEAR(r.mesh_volume, p.model.solid_volume, 0.005 * p.model.solid_volume);
  std::set<int> orig;
  for (const auto& [f, o2] : p.model.original_face) orig.insert(o2);
  const std::vector<int> ents = m.facet_entities();
  EXPECT_EQ(std::set<int>(ents.begin(), ents.end()), orig);
}

TEST(KernelMesher, LogicalCubeThatIsNoSweepGetsMappedHexes) {
  const Part& p = domed_cube_part();
  ASSERT_EQ(p.model.kernels.size(), 2u);
  const std::size_t dome = p.model.kernels[0].scheme == subdivide::KernelScheme::Tet ? 0 : 1;
  EXPECT_EQ(p.model.kernels[dome].scheme, subdivide::KernelScheme::Tet);  // not sweepable
  EXPECT_EQ(p.model.kernels[1 - dome].scheme, subdivide::KernelScheme::Sweep);
  // As the decomposition would hint it: mapped.
  Part q = p;
  q.model.kernels[dome].scheme = subdivide::KernelScheme::Mapped;
  const Checked c = check_part(q, 0.2);
  EXPECT_EQ(c.report.kernels[dome].scheme, MeshScheme::Mapped);
  // The mapped kernel takes the sweep's nodes on their common edges, so their shared square agrees
  // (the sweep's source is a square: a structured grid): all hex, no fallback.
  EXPECT_EQ(c.report.kernels[1 - dome].scheme, MeshScheme::Sweep);
  EXPECT_TRUE(c.report.warnings.empty()) << c.report.warnings.front();
  EXPECT_NEAR(c.report.hex_share, 1.0, 1e-12);
}

TEST(KernelMesher, AllTetsOnRequest) {
  const Part& p = boss_part();
  KernelMeshOptions o;
  o.size = 0.3;
  o.hex = false;
  KernelMeshReport r;
  const Mesh m = mesh_kernels(p.model, o, &r);
  EXPECT_TRUE(check_assembly(m, 1e-9).valid());
  EXPECT_EQ(r.hex_share, 0.0);
  for (const auto& k : r.kernels) EXPECT_EQ(k.scheme, MeshScheme::Tet);
  EXPECT_NEAR(r.mesh_volume, p.model.solid_volume, 0.005 * p.model.solid_volume);
}

TEST(KernelMesher, WrittenFilesReadInMeshio) {
  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
  const Part& p = plate_block_part();
  KernelMeshOptions o;
  o.size = 0.3;
  const Mesh m = mesh_kernels(p.model, o);
  const std::string dir = test::solid_fixture_dir();
  MeshWriteOptions wo;
  write_mesh(dir + "/kmesh.msh", m, wo);
  write_vtu(dir + "/kmesh.vtu", m, wo);
  write_inp(dir + "/kmesh.inp", m, wo);
  const std::string script = dir + "/kmesh_read.py";
  {
    std::FILE* f = std::fopen(script.c_str(), "w");
    ASSERT_TRUE(f);
    // One line per file: its volume cells, then its group names (msh: physical names; inp: element
    // and node sets; vtu: the distinct values of the cell data kernel and scheme).
    std::fputs(
        "import sys, meshio\n"
        "vol = {'tetra', 'hexahedron', 'wedge', 'pyramid'}\n"
        "for path in sys.argv[1:]:\n"
        "    m = meshio.read(path)\n"
        "    n = sum(len(b.data) for b in m.cells if b.type in vol)\n"
        "    if path.endswith('.msh'): names = sorted(m.field_data)\n"
        "    elif path.endswith('.inp'): names = sorted(m.cell_sets) + sorted(m.point_sets)\n"
        "    else:\n"
        "        ks = sorted({int(x) for b in m.cell_data['kernel'] for x in b})\n"
        "        ss = sorted({int(x) for b in m.cell_data['scheme'] for x in b})\n"
        "        names = ['k%d' % k for k in ks] + ['s%d' % x for x in ss]\n"
        "    print(n, ' '.join(names))\n",
        f);
    std::fclose(f);
  }
  const std::string cmd = "/usr/bin/python3 " + script + " " + dir + "/kmesh.msh " + dir + "/kmesh.inp " + dir + "/kmesh.vtu";
  std::FILE* pipe = ::popen(cmd.c_str(), "r");
  ASSERT_TRUE(pipe);
  std::vector<std::string> lines;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe))  // meshio's own notes do not start with a digit
    if (std::isdigit(static_cast<unsigned char>(buf[0]))) lines.emplace_back(buf);
  ASSERT_EQ(::pclose(pipe), 0) << (lines.empty() ? "" : lines[0]);
  ASSERT_EQ(lines.size(), 3u);
  // Expected groups: one per kernel and one per original face.
  std::set<std::string> msh, inp, vtu;
  for (std::size_t k = 0; k < p.model.kernels.size(); ++k) {
    msh.insert("kernel_" + std::to_string(k));
    inp.insert("KERNEL_" + std::to_string(k));
    vtu.insert("k" + std::to_string(k));
    vtu.insert("s" + std::to_string(static_cast<int>(m.kernel_schemes[k])));
  }
  for (const auto& [f, orig] : p.model.original_face) {
    msh.insert("face_" + std::to_string(orig));
    inp.insert("FACE_" + std::to_string(orig));
  }
  const std::set<std::string>* want[] = {&msh, &inp, &vtu};
  for (std::size_t i = 0; i < 3; ++i) {
    std::istringstream in(lines[i]);
    std::size_t n = 0;
    in >> n;
    // .inp writes pyramids as collapsed hexes: meshio counts them as hexahedra, still one cell each.
    EXPECT_EQ(n, m.num_cells()) << lines[i];
    std::set<std::string> got;
    for (std::string w; in >> w;) got.insert(w);
    EXPECT_EQ(got, *want[i]) << lines[i];
  }
}

// The checker itself on two hexes sharing a face.
Mesh two_hexes() {
  Mesh m;
  m.dimension = 3;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) m.add_node({static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)});
  auto id = [](int i, int j, int k) { return i * 4 + j * 2 + k; };
  for (int i = 0; i < 2; ++i) {
    const std::array<int, 8> h{id(i, 0, 0), id(i + 1, 0, 0), id(i + 1, 1, 0), id(i, 1, 0),
                               id(i, 0, 1), id(i + 1, 0, 1), id(i + 1, 1, 1), id(i, 1, 1)};
    m.add_cell(CellType::Hex8, h, i);
  }
  // Boundary: the 10 outer quads (orientation is not checked).
  std::vector<std::array<int, 4>> q = {{id(0, 0, 0), id(0, 1, 0), id(0, 1, 1), id(0, 0, 1)},
                                       {id(2, 0, 0), id(2, 1, 0), id(2, 1, 1), id(2, 0, 1)}};
  for (int i = 0; i < 2; ++i) {
    q.push_back({id(i, 0, 0), id(i + 1, 0, 0), id(i + 1, 0, 1), id(i, 0, 1)});
    q.push_back({id(i, 1, 0), id(i + 1, 1, 0), id(i + 1, 1, 1), id(i, 1, 1)});
    q.push_back({id(i, 0, 0), id(i + 1, 0, 0), id(i + 1, 1, 0), id(i, 1, 0)});
    q.push_back({id(i, 0, 1), id(i + 1, 0, 1), id(i + 1, 1, 1), id(i, 1, 1)});
  }
  for (const auto& f : q) m.add_facet(CellType::Quad4, f, 1);
  return m;
}

TEST(MeshAssemblyCheck, FindsEachDefect) {
  const Mesh good = two_hexes();
  AssemblyCheck a = check_assembly(good, 1e-9);
  EXPECT_TRUE(a.valid());
  EXPECT_EQ(a.interior_faces, 1u);
  EXPECT_EQ(a.boundary_faces, 10u);

  Mesh dup = good;  // the second hex on its own copy of a shared node: a duplicate and two open faces
  const int copy = dup.add_node(dup.nodes[4]);
  for (std::size_t i = 8; i < 16; ++i)
    if (dup.cell_nodes[i] == 4) dup.cell_nodes[i] = copy;
  a = check_assembly(dup, 1e-9);
  EXPECT_EQ(a.duplicate_nodes, 1u);
  EXPECT_EQ(a.interior_faces, 0u);
  EXPECT_EQ(a.open_faces, 4u);   // both sides of the split face, two faces of the second hex
  EXPECT_EQ(a.stray_facets, 2u);  // the facets still on the original node
  EXPECT_FALSE(a.valid());

  Mesh open = good;  // a missing facet
  open.facet_types.pop_back();
  open.facet_offsets.pop_back();
  open.facet_nodes.resize(open.facet_nodes.size() - 4);
  open.facet_entity.pop_back();
  a = check_assembly(open, 1e-9);
  EXPECT_EQ(a.open_faces, 1u);
  EXPECT_FALSE(a.valid());

  Mesh stray = good;  // a facet on the interior face, and one given twice
  stray.add_facet(CellType::Quad4, std::array<int, 4>{4, 6, 7, 5}, 2);
  stray.add_facet(CellType::Quad4, std::array<int, 4>{0, 2, 3, 1}, 1);
  a = check_assembly(stray, 1e-9);
  EXPECT_EQ(a.stray_facets, 1u);
  EXPECT_EQ(a.duplicate_facets, 1u);
  EXPECT_FALSE(a.valid());

  Mesh third = good;  // a third cell on the shared face, an unused node, a cell without kernel
  third.add_cell(CellType::Pyramid5, std::array<int, 5>{4, 5, 7, 6, third.add_node({1.5, 0.5, 0.5})}, -1);
  third.add_node({9, 9, 9});
  a = check_assembly(third, 1e-9);
  EXPECT_EQ(a.non_manifold_faces, 1u);
  EXPECT_EQ(a.unused_nodes, 1u);
  EXPECT_EQ(a.cells_without_kernel, 1u);
}

TEST(KernelMesher, BadInput) {
  subdivide::KernelModel m = boss_part().model;
  KernelMeshOptions o;
  o.size = 0;
  EXPECT_THROW(mesh_kernels(m, o), InvalidArgument);
  o.size = 0.5;
  m.kernels[0].volume = 99;
  EXPECT_THROW(mesh_kernels(m, o), InputError);
  m = boss_part().model;
  m.original_face.clear();
  EXPECT_THROW(mesh_kernels(m, o), InputError);
  m = boss_part().model;
  m.kernels.clear();
  EXPECT_THROW(mesh_kernels(m, o), InputError);
}

}  // namespace
}  // namespace medmesh::meshing
