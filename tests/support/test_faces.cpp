#include "support/test_faces.hpp"

#include <cmath>
#include <numbers>
#include <random>

namespace medmesh::testing {
namespace {
constexpr double kPi = std::numbers::pi;
// Bulge of an arc of included angle `a` (signed, CCW positive).
double bulge(double a) { return std::tan(a / 4); }
}  // namespace

Face rectangle(double w, double h) {
  return build_face({{{{0, 0}, {w, 0}, {w, h}, {0, h}}, {}}}, "rectangle");
}

Face l_shape(double a, double b) {
  return build_face({{{{0, 0}, {a, 0}, {a, a - b}, {a - b, a - b}, {a - b, a}, {0, a}}, {}}}, "l-shape");
}

Face slot(double length, double r) {
  LoopInput l;
  l.points = {{0, -r}, {length, -r}, {length, r}, {0, r}};
  l.bulges = {0, bulge(kPi), 0, bulge(kPi)};
  return build_face({l}, "slot");
}

Face disc(double r, int arcs) {
  LoopInput l;
  for (int i = 0; i < arcs; ++i) {
    double a = 2 * kPi * i / arcs;
    l.points.push_back({r * std::cos(a), r * std::sin(a)});
    l.bulges.push_back(bulge(2 * kPi / arcs));
  }
  return build_face({l}, "disc");
}

Face annulus(double r_in, double r_out, int arcs) {
  LoopInput outer, inner;
  for (int i = 0; i < arcs; ++i) {
    double a = 2 * kPi * i / arcs;
    outer.points.push_back({r_out * std::cos(a), r_out * std::sin(a)});
    outer.bulges.push_back(bulge(2 * kPi / arcs));
    inner.points.push_back({r_in * std::cos(a), r_in * std::sin(a)});
    inner.bulges.push_back(bulge(2 * kPi / arcs));
  }
  return build_face({outer, inner}, "annulus");
}

Face rectangle_with_holes(double w, double h, int holes, double s) {
  std::vector<LoopInput> loops{{{{0, 0}, {w, 0}, {w, h}, {0, h}}, {}}};
  for (int i = 0; i < holes; ++i) {
    double cx = w * (i + 1) / (holes + 1), cy = h / 2;
    loops.push_back({{{cx - s / 2, cy - s / 2}, {cx + s / 2, cy - s / 2}, {cx + s / 2, cy + s / 2}, {cx - s / 2, cy + s / 2}}, {}});
  }
  return build_face(loops, "rectangle-with-holes");
}

Face star_polygon(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> rad(0.5, 1.0);
  LoopInput l;
  for (int i = 0; i < n; ++i) {
    double a = 2 * kPi * i / n, r = rad(rng);
    l.points.push_back({r * std::cos(a), r * std::sin(a)});
  }
  return build_face({l}, "star-" + std::to_string(n));
}

Face random_face(std::uint32_t seed, int max_holes, bool arcs) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int n = 8 + static_cast<int>(u01(rng) * 33);
  // Outer loop: star-shaped about the origin, radii in [0.6, 1].
  LoopInput outer;
  for (int i = 0; i < n; ++i) {
    double a = 2 * kPi * (i + 0.3 * u01(rng)) / n, r = 0.6 + 0.4 * u01(rng);
    outer.points.push_back({r * std::cos(a), r * std::sin(a)});
    // Gentle outward arcs only (they cannot make the loop cross itself).
    outer.bulges.push_back(arcs && u01(rng) < 0.3 ? bulge(0.2 + 0.6 * u01(rng)) : 0.0);
  }
  std::vector<LoopInput> loops{outer};
  // Holes: small polygons (or discs from arcs) inside the disc of radius 0.45 (inside every
  // outer loop, whose radius is >= 0.6 * cos(pi / 8) > 0.55 between vertices), spaced apart.
  int holes = max_holes > 0 ? static_cast<int>(u01(rng) * (max_holes + 1)) : 0;
  std::vector<std::pair<Vec2, double>> placed;
  for (int h = 0, tries = 0; h < holes && tries < 200; ++tries) {
    double rr = 0.04 + 0.08 * u01(rng);
    double a = 2 * kPi * u01(rng), d = (0.45 - rr) * std::sqrt(u01(rng));
    Vec2 c{d * std::cos(a), d * std::sin(a)};
    bool ok = true;
    for (auto& [pc, pr] : placed) ok = ok && dist(pc, c) > pr + rr + 0.03;
    if (!ok) continue;
    placed.push_back({c, rr});
    LoopInput hole;
    int m = arcs && u01(rng) < 0.5 ? 2 + static_cast<int>(u01(rng) * 3) : 3 + static_cast<int>(u01(rng) * 6);
    bool round = arcs && m <= 4;
    for (int i = 0; i < m; ++i) {
      double b = 2 * kPi * (i + (round ? 0.0 : 0.3 * u01(rng))) / m;
      double r = round ? rr : rr * (0.6 + 0.4 * u01(rng));
      hole.points.push_back({c.x + r * std::cos(b), c.y + r * std::sin(b)});
      hole.bulges.push_back(round ? bulge(2 * kPi / m) : 0.0);
    }
    loops.push_back(hole);
    ++h;
  }
  return build_face(loops, "random-" + std::to_string(seed));
}

}  // namespace medmesh::testing
