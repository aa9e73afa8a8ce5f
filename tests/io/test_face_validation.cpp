// validate_face: exact arc tests, holes against the outer loop, and speed on big polygons.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "geometry/face_builder.hpp"
#include "geometry/face_validation.hpp"

namespace medmesh {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

Face build(const std::vector<LoopInput>& loops) { return build_face(loops, "test"); }

// The message of the InputError of validate_face ("" if the face is valid).
std::string problem(const Face& f) {
  try {
    validate_face(f);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

LoopInput square(double x0, double y0, double s) { return {{{x0, y0}, {x0 + s, y0}, {x0 + s, y0 + s}, {x0, y0 + s}}, {}}; }

// A face made of full circles (one arc edge, v0 == v1, per loop).
Face circles(const std::vector<std::pair<Vec2, double>>& loops) {
  Face f;
  f.source = "test";
  for (const auto& [c, r] : loops) {
    int v = static_cast<int>(f.vertices.size());
    f.vertices.push_back({v, c + Vec2{r, 0}});
    ObjectEdge e;
    e.id = static_cast<int>(f.edges.size());
    e.v0 = e.v1 = v;
    e.kind = CurveKind::Arc;
    e.center = c;
    e.radius = r;
    e.angle0 = 0;
    e.sweep = 2 * kPi;
    f.loops.push_back({{static_cast<int>(f.edges.size())}});
    f.edges.push_back(e);
  }
  f.normalise();
  return f;
}

// Star-shaped polygon with a random radius in [0.5, 1] at every vertex: very jagged, its long
// thin pieces overlap in x by the thousand.
LoopInput jagged_star(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> radius(0.5, 1.0);
  LoopInput l;
  for (int i = 0; i < n; ++i) {
    double a = 2 * kPi * i / n, r = radius(rng);
    l.points.push_back({r * std::cos(a), r * std::sin(a)});
  }
  return l;
}

TEST(FaceValidation, ArcCrossingALineIsRejected) {
  // 4 x 1 rectangle whose top piece is a semicircle of radius 2 bulging down through the bottom.
  // (Bulge -1 on the piece (4, 1) -> (0, 1): clockwise, so it bulges into the rectangle.)
  Face f = build({{{{0, 0}, {4, 0}, {4, 1}, {0, 1}}, {0, 0, -1, 0}}});
  std::string m = problem(f);
  EXPECT_THAT(m, HasSubstr("test: loop 0 self-intersects near"));
  // The same semicircle bulging up is valid.
  EXPECT_EQ(problem(build({{{{0, 0}, {4, 0}, {4, 1}, {0, 1}}, {0, 0, 1, 0}}})), "");
}

TEST(FaceValidation, ArcTouchingALineIsRejected) {
  // The top semicircle (radius 2 about (2, 2)) reaches down to touch the bottom at (2, 0) exactly.
  Face f = build({{{{0, 0}, {4, 0}, {4, 2}, {0, 2}}, {0, 0, -1, 0}}});
  EXPECT_THAT(problem(f), HasSubstr("loop 0 self-intersects near (2, 0)"));
}

TEST(FaceValidation, ArcsTangentToTheirLinesAreValid) {
  // A slot: two straight sides joined by semicircles, tangent at all four joints.
  Face f = build({{{{0, 0}, {2, 0}, {2, 2}, {0, 2}}, {0, 1, 0, 1}}});
  EXPECT_EQ(problem(f), "");
  EXPECT_NEAR(f.area(), 4 + kPi, 1e-12);
}

TEST(FaceValidation, ArcCrossingAnotherArcIsRejected) {
  // Outer circle of radius 5; two holes of radius 1 whose centres are 1.5 apart.
  EXPECT_THAT(problem(circles({{{0, 0}, 5}, {{0, 0}, 1}, {{1.5, 0}, 1}})), HasSubstr("loops 1 and 2 (holes) overlap"));
  EXPECT_EQ(problem(circles({{{0, 0}, 5}, {{-1.2, 0}, 1}, {{1.2, 0}, 1}})), "");
  // Concentric circles of the same radius coincide.
  EXPECT_THAT(problem(circles({{{0, 0}, 5}, {{0, 0}, 5}})), HasSubstr("touches or crosses the outer loop"));
  // A full-circle annulus is valid.
  EXPECT_EQ(problem(circles({{{0, 0}, 5}, {{0, 0}, 4.999}})), "");
}

TEST(FaceValidation, SpikeGoingBackOnItselfIsRejected) {
  // (2, 4) -> (2, 6) -> (2, 4.5): the second piece runs back along the first.
  Face f = build({{{{0, 0}, {4, 0}, {4, 4}, {2, 4}, {2, 6}, {2, 4.5}, {0, 4}}, {}}});
  EXPECT_THAT(problem(f), HasSubstr("loop 0 self-intersects"));
}

TEST(FaceValidation, HoleTouchingTheOuterLoopIsRejected) {
  // A triangular hole with its corner on the bottom side.
  std::string m = problem(build({square(0, 0, 4), {{{1, 1}, {2, 0}, {3, 1}}, {}}}));
  EXPECT_THAT(m, HasSubstr("test: loop 1 (a hole) touches or crosses the outer loop near (2, 0)"));
  // Closer than the touch tolerance (1e-9 of the diagonal) counts as touching...
  EXPECT_THAT(problem(build({square(0, 0, 4), {{{1, 1}, {2, 1e-12}, {3, 1}}, {}}})),
              HasSubstr("touches or crosses the outer loop"));
  // ... a visible gap does not.
  EXPECT_EQ(problem(build({square(0, 0, 4), {{{1, 1}, {2, 1e-6}, {3, 1}}, {}}})), "");
}

TEST(FaceValidation, HoleInsideAnotherHoleIsRejected) {
  std::string m = problem(build({square(0, 0, 10), square(1, 1, 6), square(2, 2, 2)}));
  EXPECT_THAT(m, HasSubstr("loop 2 (a hole) lies inside loop 1 (another hole)"));
}

TEST(FaceValidation, BadArcsAreRejected) {
  Face f = build({{{{0, 0}, {4, 0}, {4, 1}, {0, 1}}, {0, 0, 1, 0}}});
  Face zero = f, nan = f;
  for (auto& e : zero.edges)
    if (e.kind == CurveKind::Arc) e.radius = 0;
  for (auto& e : nan.edges)
    if (e.kind == CurveKind::Arc) e.radius = std::nan("");
  EXPECT_THAT(problem(zero), HasSubstr("edge 2 is an arc with zero radius"));
  EXPECT_THAT(problem(nan), HasSubstr("edge 2 is an arc with a non-finite"));
}

TEST(FaceValidation, NonFiniteVertexIsRejected) {
  Face f = build({square(0, 0, 1)});
  f.vertices[2].p.x = INFINITY;
  EXPECT_THAT(problem(f), HasSubstr("vertex 2 has a non-finite coordinate"));
}

TEST(FaceValidation, BigJaggedPolygonIsValidatedFast) {
  Face f = build({jagged_star(100000, 7)});
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(problem(f), "");
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Typically 0.2 s (1.6 s with the 2 cores loaded by builds); a quadratic method takes minutes,
  // so a generous bound keeps the test about the method, not the machine's load.
  EXPECT_LT(seconds, 10.0);
}

TEST(FaceValidation, OneCrossingInABigPolygonIsFound) {
  // One vertex moved through the centre to 1.25..2.5 on the other side: its spike pierces the
  // opposite boundary (radius <= 1 there).
  LoopInput l = jagged_star(100000, 11);
  l.points[5000] = l.points[5000] * -2.5;
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_THAT(problem(build({l})), HasSubstr("loop 0 self-intersects near"));
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 10.0);  // as above
}

TEST(FaceValidation, ManyHolesAreCheckedFast) {
  // A 300 x 300 grid of square holes in a big square.
  std::vector<LoopInput> loops{square(0, 0, 301)};
  for (int i = 0; i < 300; ++i)
    for (int j = 0; j < 300; ++j) loops.push_back(square(i + 0.75, j + 0.75, 0.5));
  Face ok = build(loops);
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(problem(ok), "");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);  // as above
  loops.push_back(square(150.8, 150.8, 0.5));  // overlaps hole (150, 150)
  EXPECT_THAT(problem(build(loops)), HasSubstr("(holes) overlap"));
}

}  // namespace
}  // namespace medmesh
