#include "geometry/closed_surface.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <sstream>

namespace medmesh {

double signed_volume(const std::vector<Vec3>& nodes, const std::vector<std::array<int, 3>>& triangles) {
  double v = 0;
  for (const auto& t : triangles) v += dot(nodes[t[0]], cross(nodes[t[1]], nodes[t[2]]));
  return v / 6.0;
}

namespace {

std::string point_text(const Vec3& p) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << p.x << ", " << p.y << ", " << p.z << ")";
  return s.str();
}

// Winding number of the closed, consistently oriented triangles `tris` (indices into `comp`)
// around p: the sum of signed solid angles / 4 pi (Van Oosterom & Strackee 1983).
double winding_number(const std::vector<Vec3>& nodes, const std::vector<std::array<int, 3>>& triangles,
                      const std::vector<int>& comp, const Vec3& p) {
  double total = 0;
  for (int t : comp) {
    Vec3 a = nodes[triangles[t][0]] - p, b = nodes[triangles[t][1]] - p, c = nodes[triangles[t][2]] - p;
    double la = norm(a), lb = norm(b), lc = norm(c);
    double num = dot(a, cross(b, c));
    double den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
    total += 2 * std::atan2(num, den);
  }
  return total / (4 * std::numbers::pi);
}

}  // namespace

std::string orient_closed_surface(const std::vector<Vec3>& nodes, std::vector<std::array<int, 3>>& triangles) {
  const int nt = static_cast<int>(triangles.size());
  if (nt == 0) return "no triangles";
  for (const auto& t : triangles)
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return "a triangle has a repeated vertex at " + point_text(nodes[t[0]]);

  // Half-edges keyed by their undirected edge.
  struct Half {
    int a, b;  // a < b
    int tri;
    bool forward;  // the triangle runs a -> b
  };
  std::vector<Half> half;
  half.reserve(3 * static_cast<std::size_t>(nt));
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      int a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      half.push_back({std::min(a, b), std::max(a, b), t, a < b});
    }
  std::sort(half.begin(), half.end(), [](const Half& x, const Half& y) {
    return x.a != y.a ? x.a < y.a : (x.b != y.b ? x.b < y.b : x.tri < y.tri);
  });
  // Neighbour across each edge and whether the two triangles agree in orientation.
  std::vector<std::array<int, 3>> nb(nt, {-1, -1, -1});
  std::vector<std::array<bool, 3>> same(nt);
  auto slot = [&](int t, int a, int b) {
    for (int k = 0; k < 3; ++k) {
      int x = triangles[t][k], y = triangles[t][(k + 1) % 3];
      if (std::min(x, y) == a && std::max(x, y) == b) return k;
    }
    return 0;
  };
  for (std::size_t i = 0; i < half.size();) {
    std::size_t j = i;
    while (j < half.size() && half[j].a == half[i].a && half[j].b == half[i].b) ++j;
    std::size_t n = j - i;
    if (n == 1)
      return "open: edge " + point_text(nodes[half[i].a]) + "-" + point_text(nodes[half[i].b]) + " is in only one triangle";
    if (n > 2)
      return "non-manifold: edge " + point_text(nodes[half[i].a]) + "-" + point_text(nodes[half[i].b]) + " is in " +
             std::to_string(n) + " triangles";
    const Half &h0 = half[i], &h1 = half[i + 1];
    if (h0.tri == h1.tri) return "a triangle has a repeated edge at " + point_text(nodes[h0.a]);
    int k0 = slot(h0.tri, h0.a, h0.b), k1 = slot(h1.tri, h1.a, h1.b);
    nb[h0.tri][k0] = h1.tri;
    nb[h1.tri][k1] = h0.tri;
    // Consistent neighbours traverse the shared edge in opposite directions.
    bool consistent = h0.forward != h1.forward;
    same[h0.tri][k0] = same[h1.tri][k1] = consistent;
    i = j;
  }

  // Single fan around every vertex: triangles at a vertex, connected through edges at it.
  {
    std::vector<int> count(nodes.size(), 0);
    for (const auto& t : triangles)
      for (int v : t) ++count[v];
    std::vector<int> start(nodes.size() + 1, 0);
    for (std::size_t v = 0; v < nodes.size(); ++v) start[v + 1] = start[v] + count[v];
    std::vector<int> inc(start.back()), fill(start.begin(), start.end() - 1);
    for (int t = 0; t < nt; ++t)
      for (int v : triangles[t]) inc[fill[v]++] = t;
    std::vector<int> mark(nt, -1);
    for (std::size_t v = 0; v < nodes.size(); ++v) {
      if (count[v] == 0) continue;
      // Walk from the first triangle through neighbours that contain v.
      int seen = 0;
      std::vector<int> todo{inc[start[v]]};
      mark[inc[start[v]]] = static_cast<int>(v);
      while (!todo.empty()) {
        int t = todo.back();
        todo.pop_back();
        ++seen;
        for (int k = 0; k < 3; ++k) {
          int o = nb[t][k];
          if (o < 0 || mark[o] == static_cast<int>(v)) continue;
          const auto& ot = triangles[o];
          if (ot[0] == static_cast<int>(v) || ot[1] == static_cast<int>(v) || ot[2] == static_cast<int>(v)) {
            // the shared edge must contain v
            int x = triangles[t][k], y = triangles[t][(k + 1) % 3];
            if (x != static_cast<int>(v) && y != static_cast<int>(v)) continue;
            mark[o] = static_cast<int>(v);
            todo.push_back(o);
          }
        }
      }
      if (seen != count[v])
        return "non-manifold: vertex " + point_text(nodes[v]) + " joins " + std::to_string(count[v]) +
               " triangles in more than one fan";
    }
  }

  // Consistent orientation by flood fill, one connected shell at a time.
  std::vector<int> shell(nt, -1);
  std::vector<char> flip(nt, 0);
  std::vector<std::vector<int>> shells;
  for (int s0 = 0; s0 < nt; ++s0) {
    if (shell[s0] >= 0) continue;
    int sid = static_cast<int>(shells.size());
    shells.emplace_back();
    std::vector<int> todo{s0};
    shell[s0] = sid;
    while (!todo.empty()) {
      int t = todo.back();
      todo.pop_back();
      shells[sid].push_back(t);
      for (int k = 0; k < 3; ++k) {
        int o = nb[t][k];
        char want = same[t][k] ? flip[t] : static_cast<char>(!flip[t]);
        if (shell[o] < 0) {
          shell[o] = sid;
          flip[o] = want;
          todo.push_back(o);
        } else if (flip[o] != want) {
          return "non-orientable surface (near " + point_text(nodes[triangles[t][k]]) + ")";
        }
      }
    }
  }
  for (int t = 0; t < nt; ++t)
    if (flip[t]) std::swap(triangles[t][1], triangles[t][2]);

  // Each shell outward: positive volume unless nested inside an odd number of other shells.
  std::vector<double> vol(shells.size(), 0);
  for (std::size_t s = 0; s < shells.size(); ++s) {
    for (int t : shells[s]) {
      const auto& tr = triangles[t];
      vol[s] += dot(nodes[tr[0]], cross(nodes[tr[1]], nodes[tr[2]])) / 6.0;
    }
    if (vol[s] < 0)
      for (int t : shells[s]) std::swap(triangles[t][1], triangles[t][2]);
    vol[s] = std::fabs(vol[s]);
  }
  if (shells.size() > 1) {
    for (std::size_t s = 0; s < shells.size(); ++s) {
      const Vec3& p = nodes[triangles[shells[s][0]][0]];
      int depth = 0;
      for (std::size_t o = 0; o < shells.size(); ++o)
        if (o != s && vol[o] > vol[s] && std::fabs(winding_number(nodes, triangles, shells[o], p)) > 0.5) ++depth;
      if (depth % 2 == 1)
        for (int t : shells[s]) std::swap(triangles[t][1], triangles[t][2]);
    }
  }
  return "";
}

}  // namespace medmesh
