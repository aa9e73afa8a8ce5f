#include "meshing/mapped_hex_mesher.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "meshing/quality.hpp"

namespace medmesh::meshing {
namespace {

constexpr int kEdgeCorners[12][2] = {{0, 1}, {3, 2}, {4, 5}, {7, 6}, {0, 3}, {1, 2},
                                     {4, 7}, {5, 6}, {0, 4}, {1, 5}, {3, 7}, {2, 6}};

// n + 1 points at equal arc-length steps along the curve through the polyline's points (ends
// included). The polyline's points lie on the CAD curve; between them the curve is taken as the
// Catmull-Rom cubic through the four nearest points, whose distance to a smooth curve shrinks with
// the fourth power of the spacing (a chord's sagitta only with the square), so that edge nodes lie
// on curved edges within the surface tolerance.
std::vector<Vec3> resample(const std::vector<Vec3>& p, int n) {
  std::vector<double> s(p.size(), 0.0);
  for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + dist(p[i - 1], p[i]);
  auto at = [&](long i) {  // the polyline extended by reflection at its ends
    const long last = static_cast<long>(p.size()) - 1;
    if (i < 0) return p[0] * 2.0 - p[1];
    if (i > last) return p[static_cast<std::size_t>(last)] * 2.0 - p[static_cast<std::size_t>(last - 1)];
    return p[static_cast<std::size_t>(i)];
  };
  std::vector<Vec3> out;
  std::size_t seg = 1;
  for (int m = 0; m <= n; ++m) {
    const double target = s.back() * m / n;
    while (seg + 1 < p.size() && s[seg] < target) ++seg;
    const double len = s[seg] - s[seg - 1];
    const double t = len > 0 ? std::clamp((target - s[seg - 1]) / len, 0.0, 1.0) : 0.0;
    const long i = static_cast<long>(seg) - 1;
    const Vec3 p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
    const double t2 = t * t, t3 = t2 * t;
    out.push_back((p1 * 2.0 + (p2 - p0) * t + (p0 * 2.0 - p1 * 5.0 + p2 * 4.0 - p3) * t2 +
                   (p1 * 3.0 - p0 - p2 * 3.0 + p3) * t3) * 0.5);
  }
  out.front() = p.front();
  out.back() = p.back();
  return out;
}

constexpr double kPi = 3.14159265358979323846;
/// An edge whose tangent turns by more than this (in all) is curved: its direction is refined first.
constexpr double kTurningDegrees = 5;

/// How far a polyline's direction turns along it, in radians (the angles between consecutive
/// segments, summed).
double polyline_turning(const std::vector<Vec3>& p) {
  double total = 0;
  for (std::size_t i = 2; i < p.size(); ++i) {
    const Vec3 a = p[i - 1] - p[i - 2], b = p[i] - p[i - 1];
    const double la = norm(a), lb = norm(b);
    if (la > 0 && lb > 0) total += std::acos(std::clamp(dot(a, b) / (la * lb), -1.0, 1.0));
  }
  return total;
}

struct Grid {
  int ni, nj, nk;
  std::vector<Vec3> x;
  Vec3& at(int i, int j, int k) { return x[static_cast<std::size_t>((k * (nj + 1) + j) * (ni + 1) + i)]; }
  int id(int i, int j, int k) const { return (k * (nj + 1) + j) * (ni + 1) + i; }
};

}  // namespace

Mesh mapped_hex_mesh(const Solid& solid, const subdivide::MappedSpec& spec, const MappedHexOptions& options,
                     MappedHexStats* stats) {
  if (!(options.size > 0)) throw InvalidArgument("mapped hex mesher: the size must be > 0");
  if (!(options.volume_tolerance >= 0)) throw InvalidArgument("mapped hex mesher: the volume tolerance must be >= 0");
  for (int n : options.intervals)
    if (n < 0) throw InvalidArgument("mapped hex mesher: interval counts must be >= 0");
  if (!solid.geometry) throw InvalidArgument("mapped hex mesher: the solid has no surface geometry");
  std::map<int, Vec3> corner_point;
  for (const SolidVertex& v : solid.vertices) corner_point[v.id] = v.point;

  // Edge polylines oriented from their first logical corner to the second.
  std::array<std::vector<Vec3>, 12> edge_points;
  for (int e = 0; e < 12; ++e) {
    const int idx = solid.edge_index(spec.edges[static_cast<std::size_t>(e)]);
    if (idx < 0) throw InvalidArgument("mapped hex mesher: the solid has no edge " + std::to_string(spec.edges[static_cast<std::size_t>(e)]));
    const SolidEdge& se = solid.edges[static_cast<std::size_t>(idx)];
    std::vector<Vec3> p = se.polyline;
    if (p.size() < 2) p = {corner_point[se.v0], corner_point[se.v1]};
    if (se.v0 != spec.corners[static_cast<std::size_t>(kEdgeCorners[e][0])]) std::reverse(p.begin(), p.end());
    edge_points[static_cast<std::size_t>(e)] = std::move(p);
  }
  // Intervals per direction: given edge nodes fix it; else the mean length of its four edges over
  // the size.
  std::array<int, 3> n = options.intervals;
  std::array<const std::vector<Vec3>*, 12> given{};
  for (int e = 0; e < 12; ++e) {
    const auto it = options.edge_nodes.find(spec.edges[static_cast<std::size_t>(e)]);
    if (it == options.edge_nodes.end()) continue;
    if (it->second.size() < 2)
      throw InputError("mapped hex mesher: fewer than 2 nodes given on edge " + std::to_string(it->first));
    given[static_cast<std::size_t>(e)] = &it->second;
    const int d = e / 4, count = static_cast<int>(it->second.size()) - 1;
    if (n[static_cast<std::size_t>(d)] > 0 && n[static_cast<std::size_t>(d)] != count)
      throw InputError("mapped hex mesher: edge " + std::to_string(it->first) + " has " + std::to_string(count) +
                       " intervals given, its logical direction " + std::to_string(n[static_cast<std::size_t>(d)]));
    n[static_cast<std::size_t>(d)] = count;
  }
  for (int d = 0; d < 3; ++d) {
    if (n[static_cast<std::size_t>(d)] > 0) continue;
    double mean = 0;
    for (int e = 4 * d; e < 4 * d + 4; ++e) mean += polyline_length(edge_points[static_cast<std::size_t>(e)]) / 4;
    n[static_cast<std::size_t>(d)] = std::max(1, static_cast<int>(std::lround(mean / options.size)));
  }
  // The mesh for interval counts n (its least scaled Jacobian in min_sj).
  auto build = [&](const std::array<int, 3>& n, double& min_sj) {
    Grid g{n[0], n[1], n[2], {}};
    g.x.resize(static_cast<std::size_t>((g.ni + 1) * (g.nj + 1) * (g.nk + 1)));

    // Edges: equal arc-length steps along the curve.
    const SurfaceGeometry& geo = *solid.geometry;
    for (int e = 0; e < 12; ++e) {
      const int d = e / 4, which = e % 4;
      const int count = n[static_cast<std::size_t>(d)];
      std::vector<Vec3> pts;
      if (const std::vector<Vec3>* g0 = given[static_cast<std::size_t>(e)]) {
        pts = *g0;  // from the edge's v0 to v1; ours run from the logical edge's first corner
        const int idx = solid.edge_index(spec.edges[static_cast<std::size_t>(e)]);
        if (solid.edges[static_cast<std::size_t>(idx)].v0 != spec.corners[static_cast<std::size_t>(kEdgeCorners[e][0])])
          std::reverse(pts.begin(), pts.end());
      } else {
        pts = resample(edge_points[static_cast<std::size_t>(e)], count);
      }
      const int a = which & 1, b = (which >> 1) & 1;  // the two other logical coordinates (0 or max)
      for (int m = 0; m <= count; ++m) {
        const Vec3 p = pts[static_cast<std::size_t>(m)];
        if (d == 0) g.at(m, a * g.nj, b * g.nk) = p;
        else if (d == 1) g.at(a * g.ni, m, b * g.nk) = p;
        else g.at(a * g.ni, b * g.nj, m) = p;
      }
    }

    // Sides: Coons patch of the four edges, projected onto the face.
    auto coons = [&](int side) {
      const int axis = side / 2, level = side % 2;
      const int fixed = level ? (axis == 0 ? g.ni : axis == 1 ? g.nj : g.nk) : 0;
      const int na = axis == 0 ? g.nj : g.ni, nb = axis == 2 ? g.nj : g.nk;
      auto X = [&](int a, int b) -> Vec3& {
        return axis == 0 ? g.at(fixed, a, b) : axis == 1 ? g.at(a, fixed, b) : g.at(a, b, fixed);
      };
      const int face = spec.faces[static_cast<std::size_t>(side)];
      for (int a = 1; a < na; ++a)
        for (int b = 1; b < nb; ++b) {
          const double u = static_cast<double>(a) / na, v = static_cast<double>(b) / nb;
          const Vec3 p = X(0, b) * (1 - u) + X(na, b) * u + X(a, 0) * (1 - v) + X(a, nb) * v -
                         (X(0, 0) * ((1 - u) * (1 - v)) + X(na, 0) * (u * (1 - v)) + X(0, nb) * ((1 - u) * v) +
                          X(na, nb) * (u * v));
          X(a, b) = geo.closest_point(face, p).point;
        }
    };
    for (int side = 0; side < 6; ++side) coons(side);

    // Interior: trilinearly blended transfinite interpolation (faces - edges + corners).
    for (int k = 1; k < g.nk; ++k)
      for (int j = 1; j < g.nj; ++j)
        for (int i = 1; i < g.ni; ++i) {
          const double u = static_cast<double>(i) / g.ni, v = static_cast<double>(j) / g.nj,
                       w = static_cast<double>(k) / g.nk;
          const int I = g.ni, J = g.nj, K = g.nk;
          const Vec3 faces = g.at(0, j, k) * (1 - u) + g.at(I, j, k) * u + g.at(i, 0, k) * (1 - v) +
                             g.at(i, J, k) * v + g.at(i, j, 0) * (1 - w) + g.at(i, j, K) * w;
          const Vec3 edges =
              g.at(0, 0, k) * ((1 - u) * (1 - v)) + g.at(0, J, k) * ((1 - u) * v) + g.at(I, 0, k) * (u * (1 - v)) +
              g.at(I, J, k) * (u * v) + g.at(0, j, 0) * ((1 - u) * (1 - w)) + g.at(0, j, K) * ((1 - u) * w) +
              g.at(I, j, 0) * (u * (1 - w)) + g.at(I, j, K) * (u * w) + g.at(i, 0, 0) * ((1 - v) * (1 - w)) +
              g.at(i, 0, K) * ((1 - v) * w) + g.at(i, J, 0) * (v * (1 - w)) + g.at(i, J, K) * (v * w);
          Vec3 corners{};
          for (int c = 0; c < 8; ++c) {
            const int ci = c & 1, cj = (c >> 1) & 1, ck = (c >> 2) & 1;
            corners = corners + g.at(ci * I, cj * J, ck * K) *
                                    ((ci ? u : 1 - u) * (cj ? v : 1 - v) * (ck ? w : 1 - w));
          }
          g.at(i, j, k) = faces - edges + corners;
        }

    Mesh m;
    m.dimension = 3;
    m.nodes = g.x;
    min_sj = INFINITY;
    for (int k = 0; k < g.nk; ++k)
      for (int j = 0; j < g.nj; ++j)
        for (int i = 0; i < g.ni; ++i) {
          const std::array<int, 8> ids{g.id(i, j, k),         g.id(i + 1, j, k),     g.id(i + 1, j + 1, k),
                                       g.id(i, j + 1, k),     g.id(i, j, k + 1),     g.id(i + 1, j, k + 1),
                                       g.id(i + 1, j + 1, k + 1), g.id(i, j + 1, k + 1)};
          std::array<Vec3, 8> p;
          for (std::size_t q = 0; q < 8; ++q) p[q] = m.nodes[static_cast<std::size_t>(ids[q])];
          const double sj = hex_scaled_jacobian(p);
          if (!(sj > 0)) {
            const Vec3 c = (p[0] + p[6]) * 0.5;
            throw InternalError("mapped hex mesher: hex (" + std::to_string(i) + ", " + std::to_string(j) + ", " +
                                std::to_string(k) + ") near (" + std::to_string(c.x) + ", " + std::to_string(c.y) +
                                ", " + std::to_string(c.z) + ") is inverted (scaled Jacobian " + std::to_string(sj) + ")");
          }
          min_sj = std::min(min_sj, sj);
          m.add_cell(CellType::Hex8, ids, options.kernel);
        }

    // Boundary quads, outward: on side (axis, level) the quad (a, b), (a+1, b), (a+1, b+1), (a, b+1)
    // in the right-handed pair of the other two axes has normal +axis.
    for (int side = 0; side < 6; ++side) {
      const int axis = side / 2, level = side % 2;
      const int face = spec.faces[static_cast<std::size_t>(side)];
      // (a, b) = (j, k) for i, (k, i) for j, (i, j) for k.
      const int na = axis == 0 ? g.nj : axis == 1 ? g.nk : g.ni;
      const int nb = axis == 0 ? g.nk : axis == 1 ? g.ni : g.nj;
      const int fixed = level ? (axis == 0 ? g.ni : axis == 1 ? g.nj : g.nk) : 0;
      auto node = [&](int a, int b) {
        return axis == 0 ? g.id(fixed, a, b) : axis == 1 ? g.id(b, fixed, a) : g.id(a, b, fixed);
      };
      for (int a = 0; a < na; ++a)
        for (int b = 0; b < nb; ++b) {
          std::array<int, 4> q{node(a, b), node(a + 1, b), node(a + 1, b + 1), node(a, b + 1)};
          if (!level) std::reverse(q.begin(), q.end());
          m.add_facet(CellType::Quad4, q, face);
        }
    }
    m.kernel_schemes.assign(static_cast<std::size_t>(options.kernel) + 1, MeshScheme::Unspecified);
    m.kernel_schemes[static_cast<std::size_t>(options.kernel)] = MeshScheme::Mapped;
    return m;
  };
  double min_sj = INFINITY;
  Mesh m = build(n, min_sj);
  // Volume: the chords of curved edges and faces cut material off (or add it at concave ones) as
  // the square of their span. While the mesh misses the solid's volume by more than the
  // tolerance, the directions whose count is free get more intervals, those along which an edge
  // turns first (all free ones if none turns); a few rounds, each by the factor the error asks
  // for (it falls as the square of the count), at least 1.25 and at most 3.
  if (options.volume_tolerance > 0 && solid.volume > 0) {
    std::array<bool, 3> free{}, turns{};
    for (int d = 0; d < 3; ++d) {
      free[static_cast<std::size_t>(d)] = options.intervals[static_cast<std::size_t>(d)] == 0;
      for (int e = 4 * d; e < 4 * d + 4; ++e) {
        if (given[static_cast<std::size_t>(e)]) free[static_cast<std::size_t>(d)] = false;
        if (polyline_turning(edge_points[static_cast<std::size_t>(e)]) > kTurningDegrees * kPi / 180)
          turns[static_cast<std::size_t>(d)] = true;
      }
    }
    bool any_turns = false;
    for (int d = 0; d < 3; ++d) any_turns = any_turns || (free[static_cast<std::size_t>(d)] && turns[static_cast<std::size_t>(d)]);
    for (int round = 0; round < 4; ++round) {
      double volume = 0;
      for (std::size_t c = 0; c < m.num_cells(); ++c) volume += signed_cell_volume(m, c);
      const double err = std::fabs(volume - solid.volume) / solid.volume;
      if (err <= options.volume_tolerance) break;
      const double factor = std::clamp(std::sqrt(err / options.volume_tolerance) * 1.05, 1.25, 3.0);
      std::array<int, 3> more = n;
      for (int d = 0; d < 3; ++d)
        if (free[static_cast<std::size_t>(d)] && (turns[static_cast<std::size_t>(d)] || !any_turns))
          more[static_cast<std::size_t>(d)] = static_cast<int>(std::ceil(n[static_cast<std::size_t>(d)] * factor));
      if (more == n) break;  // nothing free
      double sj = INFINITY;
      Mesh finer;
      try {
        finer = build(more, sj);
      } catch (const InternalError&) {
        break;  // an inverted hex in the finer mesh: the valid coarser one stays
      }
      n = more;
      m = std::move(finer);
      min_sj = sj;
    }
  }
  if (stats) {
    stats->intervals = n;
    stats->min_scaled_jacobian = min_sj;
  }
  return m;
}

}  // namespace medmesh::meshing
