// Small value types for points and vectors. Kept header-only and free of Eigen so that
// every public header of medmesh stays light to include.
#pragma once
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace medmesh {

struct Vec2 {
  double x = 0, y = 0;
  constexpr Vec2() = default;
  constexpr Vec2(double x_, double y_) : x(x_), y(y_) {}
  constexpr Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  constexpr Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  constexpr Vec2 operator*(double s) const { return {x * s, y * s}; }
  constexpr Vec2 operator/(double s) const { return {x / s, y / s}; }
  constexpr Vec2 operator-() const { return {-x, -y}; }
  Vec2& operator+=(Vec2 o) { x += o.x; y += o.y; return *this; }
  Vec2& operator-=(Vec2 o) { x -= o.x; y -= o.y; return *this; }
  constexpr bool operator==(const Vec2&) const = default;
};
inline constexpr Vec2 operator*(double s, Vec2 v) { return v * s; }
inline constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
/// z component of the 3D cross product (positive when b is counter-clockwise of a).
inline constexpr double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
// sqrt rather than hypot: several times faster, and coordinates here never approach overflow.
inline double norm(Vec2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }
inline constexpr double norm2(Vec2 a) { return a.x * a.x + a.y * a.y; }
inline double dist(Vec2 a, Vec2 b) { return norm(a - b); }
inline Vec2 normalized(Vec2 a) { double n = norm(a); return n > 0 ? a / n : Vec2{}; }
/// Rotated by +90 degrees.
inline constexpr Vec2 perp(Vec2 a) { return {-a.y, a.x}; }

struct Vec3 {
  double x = 0, y = 0, z = 0;
  constexpr Vec3() = default;
  constexpr Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}
  constexpr explicit Vec3(Vec2 p, double z_ = 0) : x(p.x), y(p.y), z(z_) {}
  constexpr Vec3 operator+(Vec3 o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3 operator-(Vec3 o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3 operator/(double s) const { return {x / s, y / s, z / s}; }
  constexpr Vec3 operator-() const { return {-x, -y, -z}; }
  constexpr Vec2 xy() const { return {x, y}; }
  constexpr bool operator==(const Vec3&) const = default;
};
inline constexpr Vec3 operator*(double s, Vec3 v) { return v * s; }
inline constexpr double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline constexpr Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(Vec3 a) { return std::sqrt(dot(a, a)); }
inline double dist(Vec3 a, Vec3 b) { return norm(a - b); }
inline Vec3 normalized(Vec3 a) { double n = norm(a); return n > 0 ? a / n : Vec3{}; }
/// Two unit axes (u, v) of the plane with unit normal n, u x v = n (u across the coordinate axis
/// least along n).
inline std::pair<Vec3, Vec3> plane_axes(Vec3 n) {
  const Vec3 u = normalized(std::fabs(n.x) < 0.9 ? cross(n, Vec3{1, 0, 0}) : cross(n, Vec3{0, 1, 0}));
  return {u, cross(n, u)};
}

/// Axis-aligned bounding box in 2D.
struct Box2 {
  Vec2 lo{INFINITY, INFINITY}, hi{-INFINITY, -INFINITY};
  void add(Vec2 p) {
    lo = {std::fmin(lo.x, p.x), std::fmin(lo.y, p.y)};
    hi = {std::fmax(hi.x, p.x), std::fmax(hi.y, p.y)};
  }
  double diagonal() const { return hi.x >= lo.x ? dist(lo, hi) : 0.0; }
};

/// Length of a polyline (0 for fewer than two points).
inline double polyline_length(const std::vector<Vec3>& line) {
  double l = 0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) l += dist(line[i], line[i + 1]);
  return l;
}

/// The point of a polyline nearest to p: its distance and its arc length from the first point
/// (a single point: that point; empty: distance huge).
struct PolylinePoint {
  double distance = 1e300;
  double arc_length = 0;
};
inline PolylinePoint closest_on_polyline(Vec3 p, const std::vector<Vec3>& line) {
  PolylinePoint best;
  if (line.size() == 1) best.distance = dist(p, line[0]);
  double run = 0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Vec3 a = line[i], d = line[i + 1] - a;
    const double l2 = dot(d, d), l = std::sqrt(l2);
    const double t = l2 > 0 ? std::clamp(dot(p - a, d) / l2, 0.0, 1.0) : 0.0;
    if (const double dd = dist(p, a + d * t); dd < best.distance) best = {dd, run + t * l};
    run += l;
  }
  return best;
}

/// Distance from p to a polyline (its segments; a single point: to that point; empty: huge).
inline double distance_to_polyline(Vec3 p, const std::vector<Vec3>& line) { return closest_on_polyline(p, line).distance; }

}  // namespace medmesh
