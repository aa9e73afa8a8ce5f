// curved_face_size / volume_chord_lengths: the chord rule against exact faceting errors.
#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.hpp"
#include "geometry/curvature_size.hpp"

namespace medmesh {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A cylinder (radius R, length L) faceted into a prism of n sides, n = the count the size gives:
// the prism's volume is within the tolerance of the cylinder's, and not far inside it (the rule
// is not needlessly fine).
TEST(CurvatureSize, CylinderFacetsKeepTheVolumeWithinTheTolerance) {
  for (double tol : {1e-3, 2e-3, 5e-3, 2e-2})
    for (double R : {0.1, 1.0, 7.0}) {
      const double L = 3;
      const double V = kPi * R * R * L;
      const std::vector<double> chord =
          volume_chord_lengths({{R, 2 * kPi * R * L}, {INFINITY, kPi * R * R}, {INFINITY, kPi * R * R}}, V, tol);
      EXPECT_TRUE(std::isinf(chord[1]) && std::isinf(chord[2]));
      const double h = curved_face_size(R, R, 1e6, chord[0], 3);
      const int n = static_cast<int>(std::ceil(2 * kPi * R / h));
      const double prism = 0.5 * n * R * R * std::sin(2 * kPi / n) * L;
      const double err = (V - prism) / V;
      EXPECT_LE(err, tol) << "R " << R << " tol " << tol << " n " << n;
      EXPECT_GE(err, 0.3 * tol) << "R " << R << " tol " << tol << " n " << n;
    }
}

// Several curved faces: the chord deviations A h^2 / (8 R) add up to the budget, each face's share
// A / sqrt(R) of it, and no other chords with the same total change need fewer triangles (A / h^2).
TEST(CurvatureSize, ChordsSpendTheBudgetWithTheFewestTriangles) {
  const std::vector<CurvedFace> faces{{0.5, 3}, {4, 20}, {INFINITY, 50}, {1, 0.2}};
  const double V = 30, tol = 2e-3;
  const std::vector<double> h = volume_chord_lengths(faces, V, tol);
  auto change = [&](const std::vector<double>& c) {
    double e = 0;
    for (std::size_t i = 0; i < faces.size(); ++i)
      if (std::isfinite(c[i])) e += faces[i].area * c[i] * c[i] / (8 * faces[i].radius);
    return e;
  };
  auto triangles = [&](const std::vector<double>& c) {
    double n = 0;
    for (std::size_t i = 0; i < faces.size(); ++i)
      if (std::isfinite(c[i])) n += faces[i].area / (c[i] * c[i]);
    return n;
  };
  EXPECT_NEAR(change(h), tol * V, 1e-12 * V);
  // Moving budget between two faces (same total change) costs triangles.
  for (double f : {0.8, 0.9, 1.1, 1.25}) {
    std::vector<double> g = h;
    const double e0 = faces[0].area * h[0] * h[0] / (8 * faces[0].radius);
    g[0] = h[0] * std::sqrt(f);
    const double e1 = faces[1].area * h[1] * h[1] / (8 * faces[1].radius) + e0 * (1 - f);
    g[1] = std::sqrt(8 * faces[1].radius * e1 / faces[1].area);
    EXPECT_NEAR(change(g), tol * V, 1e-9 * V);
    EXPECT_GT(triangles(g), triangles(h));
  }
}

// Several volumes: each keeps its own volume within the tolerance; a shared face takes the finer
// chord; a small volume next to a big one is not left to the big one's budget.
TEST(CurvatureSize, EveryVolumeKeepsItsOwnBudget) {
  const std::vector<CurvedFace> faces{{1, 10}, {0.2, 0.5}, {2, 4}};
  const std::vector<std::vector<int>> of{{0, 1}, {1, 2}};
  const std::vector<double> volumes{100, 0.4};
  const double tol = 2e-3;
  const std::vector<double> h = volume_chord_lengths(faces, of, volumes, tol);
  for (std::size_t v = 0; v < of.size(); ++v) {
    double e = 0;
    for (int f : of[v]) e += faces[f].area * h[f] * h[f] / (8 * faces[f].radius);
    EXPECT_LE(e, tol * volumes[v] * (1 + 1e-12)) << "volume " << v;
  }
  const std::vector<double> big = volume_chord_lengths({faces[0], faces[1]}, volumes[0], tol);
  const std::vector<double> small = volume_chord_lengths({faces[1], faces[2]}, volumes[1], tol);
  EXPECT_DOUBLE_EQ(h[0], big[0]);
  EXPECT_DOUBLE_EQ(h[1], std::min(big[1], small[0]));
  EXPECT_DOUBLE_EQ(h[2], small[1]);
  EXPECT_THROW(volume_chord_lengths(faces, {{0, 3}}, {1}, tol), InvalidArgument);
  EXPECT_THROW(volume_chord_lengths(faces, of, {1}, tol), InvalidArgument);
}

TEST(CurvatureSize, PerCircleBoundsAndClamp) {
  // Without a chord bound: 2 pi R / n.
  EXPECT_NEAR(curved_face_size(1, 10, 8, 0), 2 * kPi / 8, 1e-12);
  // The finer of the two rules.
  // With a chord: the chord, between per_circle and min_per_circle elements per circle.
  EXPECT_NEAR(curved_face_size(1, 10, 26, 0.5, 8), 0.5, 1e-12);
  EXPECT_NEAR(curved_face_size(1, 10, 26, 0.01, 8), 2 * kPi / 26, 1e-12);
  EXPECT_NEAR(curved_face_size(1, 10, 26, 5, 8), 2 * kPi / 8, 1e-12);
  EXPECT_NEAR(curved_face_size(1, 10, 26, INFINITY, 8), 2 * kPi / 26, 1e-12);
  // Planes and huge radii: size_max; tiny radii: size_max / 50.
  EXPECT_EQ(curved_face_size(INFINITY, 2, 8, 1e-3), 2);
  EXPECT_EQ(curved_face_size(1e9, 2, 8, 0), 2);
  EXPECT_NEAR(curved_face_size(1e-9, 2, 8, 1e-3), 2.0 / 50, 1e-15);
  // No curved face: no chord bound.
  EXPECT_TRUE(std::isinf(volume_chord_lengths({{INFINITY, 4}}, 1, 1e-3).at(0)));
}

TEST(CurvatureSize, BadArgumentsThrow) {
  EXPECT_THROW(curved_face_size(1, 0, 8, 0), InvalidArgument);
  EXPECT_THROW(curved_face_size(1, 1, 2, 0), InvalidArgument);
  EXPECT_THROW(curved_face_size(1, 1, 8, 0.1, 2), InvalidArgument);
  EXPECT_THROW(curved_face_size(1, 1, 8, 0.1, 9), InvalidArgument);
  EXPECT_THROW(volume_chord_lengths({{1, 1}}, 0, 1e-3), InvalidArgument);
  EXPECT_THROW(volume_chord_lengths({{1, 1}}, 1, 0), InvalidArgument);
  EXPECT_THROW(volume_chord_lengths({{1, 1}}, 1, NAN), InvalidArgument);
}

}  // namespace
}  // namespace medmesh
