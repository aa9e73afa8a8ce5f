// Seam sections (seam_split.hpp) and the cut at them (decompose_at_seams): a pipe run is cut at the
// two smooth planar seams of its bend into three sweeps, two straight and one rotational, whose
// volumes sum to the solid's; parts without such seams are left whole.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "io/solid_reader.hpp"
#include "subdivide/seam_split.hpp"
#include "subdivide/solid_decomposition.hpp"
#include "subdivide/sweep_recognition.hpp"
#include "support/test_solids.hpp"

namespace medmesh::subdivide {
namespace {

TEST(SeamSplit, PipeRunHasTwoSectionsAtTheBendsSeams) {
  const std::vector<Solid> solids = read_solids(test::pipe_run_step());
  ASSERT_EQ(solids.size(), 1u);
  EXPECT_FALSE(recognise_sweep(solids[0]).sweepable);
  const std::vector<CutSheet> cuts = seam_sections(solids[0]);
  ASSERT_EQ(cuts.size(), 2u);
  int at_y0 = 0, at_x0 = 0;
  for (const CutSheet& c : cuts) {
    EXPECT_TRUE(c.section);
    ASSERT_GE(c.directrix.size(), 3u);
    bool y0 = true, x0 = true;
    for (const Vec3& p : c.directrix) y0 = y0 && std::fabs(p.y) < 1e-6, x0 = x0 && std::fabs(p.x) < 1e-6;
    at_y0 += y0, at_x0 += x0;
    // The polygon holds the outer circle (radius 1 about the seam's centre) and
    // little more.
    const Vec3 centre = y0 ? Vec3{5, 0, 0} : Vec3{0, 5, 0};
    for (const Vec3& p : c.directrix) {
      EXPECT_GT(dist(p, centre), 1.0);
      EXPECT_LT(dist(p, centre), 1.2);
    }
  }
  EXPECT_EQ(at_y0, 1);
  EXPECT_EQ(at_x0, 1);
}

TEST(SeamSplit, PipeRunCutIntoThreeSweeps) {
  for (double turned : {0.0, 1.0}) {
    SCOPED_TRACE(turned);
    const std::vector<Solid> solids = read_solids(test::pipe_run_step(turned));
    DecompositionReport rep;
    KernelModel km = decompose_at_seams(solids.at(0), {}, &rep);
    ASSERT_EQ(km.kernels.size(), 3u) << rep.fallback_reason;
    EXPECT_EQ(rep.cuts_applied, 2);
    double sum = 0;
    for (const SolidKernel& k : km.kernels) {
      EXPECT_EQ(k.scheme, KernelScheme::Sweep) << k.name;
      sum += k.volume_value;
    }
    EXPECT_NEAR(sum, solids[0].volume, 1e-6 * solids[0].volume);
    const double exact = M_PI * (1 - 0.64) * (3 + 2 + M_PI / 2 * 5);
    EXPECT_NEAR(sum, exact, 1e-4 * exact);
    int rotational = 0;
    for (const Solid& k : read_solids(km.brep_path)) {
      const SweepRecognition r = recognise_sweep(k);
      ASSERT_TRUE(r.sweepable) << r.reason;
      rotational += r.sweep.rotational;
    }
    EXPECT_EQ(rotational, 1);
    std::error_code ec;
    std::filesystem::remove(km.brep_path, ec);
  }
}

TEST(SeamSplit, PartsWithoutSmoothPlanarSeamsStayWhole) {
  // A box (sharp edges only), a plate with a hole (its circles are sharp edges), a torus (no
  // planar curve between two faces), a rounded box (its fillets' arcs are smooth planar seams, but
  // they end on straight curves: no closed loop, a section would cut across faces).
  for (const std::string& path :
       {test::box_step(), test::plate_with_hole_step(), test::torus_step(), test::rounded_box_step()}) {
    const std::vector<Solid> solids = read_solids(path);
    EXPECT_TRUE(seam_sections(solids.at(0)).empty()) << path;
    DecompositionReport rep;
    const KernelModel km = decompose_at_seams(solids[0], {}, &rep);
    EXPECT_TRUE(km.kernels.empty()) << path;
    EXPECT_TRUE(km.brep_path.empty()) << path;
    EXPECT_FALSE(rep.fallback_reason.empty()) << path;
  }
}

// A plate 8 x 6 x 0.5 with a boss of radius 1 and height 1.5 on it: every face is across z or
// contains it, and the plate's top is a level between the ends: one section at z = 0.5 over the
// whole part. A slanted tube (its ends across its axis, nothing between) and a sphere (no planar
// face) have no levels.
TEST(SeamSplit, LevelsOfAPrismWithSteps) {
  const std::vector<Solid> plate = read_solids(test::thin_plate_with_boss_step());
  const std::vector<CutSheet> cuts = level_sections(plate.at(0));
  ASSERT_EQ(cuts.size(), 1u);
  EXPECT_TRUE(cuts[0].section);
  ASSERT_EQ(cuts[0].directrix.size(), 4u);
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const Vec3& p : cuts[0].directrix) {
    EXPECT_NEAR(p.z, 0.5, 1e-9);
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  EXPECT_LT(x0, 0);
  EXPECT_GT(x1, 8);
  EXPECT_LT(y0, 0);
  EXPECT_GT(y1, 6);
  DecompositionReport rep;
  const KernelModel km = decompose_at_seams(plate[0], {}, &rep);
  ASSERT_EQ(km.kernels.size(), 2u) << rep.fallback_reason;  // the plate, and the boss on it
  for (const auto& k : km.kernels) EXPECT_EQ(k.scheme, KernelScheme::Sweep) << k.name;
  std::error_code ec;
  std::filesystem::remove(km.brep_path, ec);
  for (const std::string& path : {test::tube_step(1, 0.8, 10, 0, 0, 1, 1, 0), test::sphere_step()})
    EXPECT_TRUE(level_sections(read_solids(path).at(0)).empty()) << path;
}

}  // namespace
}  // namespace medmesh::subdivide
