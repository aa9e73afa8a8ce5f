#include "geometry/triangle_bvh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/box.hpp"

namespace medmesh {

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                               std::array<double, 3>* bary) {
  // Voronoi regions of the triangle's features (Ericson 5.1.5).
  auto out = [&](double wa, double wb, double wc) {
    if (bary) *bary = {wa, wb, wc};
    return a * wa + b * wb + c * wc;
  };
  Vec3 ab = b - a, ac = c - a, ap = p - a;
  double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return out(1, 0, 0);
  Vec3 bp = p - b;
  double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return out(0, 1, 0);
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    double v = d1 / (d1 - d3);
    return out(1 - v, v, 0);
  }
  Vec3 cp = p - c;
  double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return out(0, 0, 1);
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    double w = d2 / (d2 - d6);
    return out(1 - w, 0, w);
  }
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return out(0, 1 - w, w);
  }
  double denom = va + vb + vc;
  if (!(std::fabs(denom) > 0)) return out(1, 0, 0);  // degenerate triangle
  double v = vb / denom, w = vc / denom;
  return out(1 - v - w, v, w);
}

namespace {
constexpr int kLeafSize = 4;
}  // namespace

TriangleBVH::TriangleBVH(std::vector<Vec3> nodes, std::vector<std::array<int, 3>> triangles)
    : nodes_(std::move(nodes)), tris_(std::move(triangles)) {
  if (tris_.empty()) return;
  std::vector<Vec3> centroids(tris_.size());
  for (std::size_t t = 0; t < tris_.size(); ++t)
    centroids[t] = (nodes_[tris_[t][0]] + nodes_[tris_[t][1]] + nodes_[tris_[t][2]]) / 3.0;
  order_.resize(tris_.size());
  for (std::size_t t = 0; t < tris_.size(); ++t) order_[t] = static_cast<int>(t);
  tree_.reserve(2 * tris_.size() / kLeafSize + 2);
  build(0, static_cast<int>(tris_.size()), centroids);
}

TriangleBVH TriangleBVH::of_segments(const std::vector<Vec3>& nodes, const std::vector<std::array<int, 2>>& segments) {
  // Only the segments' own nodes are kept (a face's border uses few of its solid's nodes).
  std::vector<int> local(nodes.size(), -1);
  std::vector<Vec3> used;
  std::vector<std::array<int, 3>> tris;
  tris.reserve(segments.size());
  auto id = [&](int v) {
    if (local[v] < 0) local[v] = static_cast<int>(used.size()), used.push_back(nodes[v]);
    return local[v];
  };
  for (const auto& s : segments) {
    const int a = id(s[0]), b = id(s[1]);
    tris.push_back({a, b, b});
  }
  return TriangleBVH(std::move(used), std::move(tris));
}

std::vector<std::array<int, 2>> TriangleBVH::border_edges(const std::vector<std::array<int, 3>>& triangles) {
  // (min, max, a, b) of every triangle edge, sorted: an edge of one triangle stands alone.
  std::vector<std::array<int, 4>> e;
  e.reserve(3 * triangles.size());
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      e.push_back({std::min(a, b), std::max(a, b), a, b});
    }
  std::sort(e.begin(), e.end());
  std::vector<std::array<int, 2>> out;
  for (std::size_t i = 0; i < e.size();) {
    std::size_t j = i + 1;
    while (j < e.size() && e[j][0] == e[i][0] && e[j][1] == e[i][1]) ++j;
    if (j == i + 1) out.push_back({e[i][2], e[i][3]});
    i = j;
  }
  return out;
}

int TriangleBVH::build(int first, int count, std::vector<Vec3>& centroids) {
  int id = static_cast<int>(tree_.size());
  tree_.push_back({});
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  Vec3 clo = lo, chi = hi;
  for (int i = first; i < first + count; ++i) {
    for (int k : tris_[order_[i]]) {
      const Vec3& q = nodes_[k];
      lo = {std::min(lo.x, q.x), std::min(lo.y, q.y), std::min(lo.z, q.z)};
      hi = {std::max(hi.x, q.x), std::max(hi.y, q.y), std::max(hi.z, q.z)};
    }
    const Vec3& c = centroids[order_[i]];
    clo = {std::min(clo.x, c.x), std::min(clo.y, c.y), std::min(clo.z, c.z)};
    chi = {std::max(chi.x, c.x), std::max(chi.y, c.y), std::max(chi.z, c.z)};
  }
  tree_[id].lo = lo;
  tree_[id].hi = hi;
  if (count <= kLeafSize) {
    tree_[id].first = first;
    tree_[id].count = count;
    return id;
  }
  Vec3 ext = chi - clo;
  int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
  auto key = [axis](const Vec3& c) { return axis == 0 ? c.x : (axis == 1 ? c.y : c.z); };
  int mid = first + count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + mid, order_.begin() + first + count,
                   [&](int a, int b) { return key(centroids[a]) < key(centroids[b]); });
  int left = build(first, mid - first, centroids);
  int right = build(mid, first + count - mid, centroids);
  tree_[id].first = left;
  tree_[id].count = 0;
  tree_[id].right = right;
  return id;
}

TriangleBVH::Hit TriangleBVH::closest(const Vec3& p) const {
  Hit best;
  double best2 = std::numeric_limits<double>::infinity();
  if (tree_.empty()) return best;
  // Depth-first, nearer child first; a small fixed stack (depth ~ log2(n / 4) * 2).
  int stack[128];
  double stack_d[128];
  int top = 0;
  stack[top] = 0;
  stack_d[top++] = box_distance2(p, tree_[0].lo, tree_[0].hi);
  while (top > 0) {
    --top;
    if (stack_d[top] >= best2) continue;
    const Node& n = tree_[stack[top]];
    if (n.count > 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        const auto& t = tris_[order_[i]];
        std::array<double, 3> bary;
        Vec3 q = closest_point_on_triangle(p, nodes_[t[0]], nodes_[t[1]], nodes_[t[2]], &bary);
        Vec3 d = q - p;
        double d2 = dot(d, d);
        if (d2 < best2) {
          best2 = d2;
          best.point = q;
          best.triangle = order_[i];
          best.bary = bary;
        }
      }
      continue;
    }
    int a = n.first, b = n.right;
    double da = box_distance2(p, tree_[a].lo, tree_[a].hi), db = box_distance2(p, tree_[b].lo, tree_[b].hi);
    if (da < db) {
      std::swap(a, b);
      std::swap(da, db);
    }
    // Push the farther first so that the nearer is popped first.
    if (db < best2 && top + 2 <= 128) {
      if (da < best2) {
        stack[top] = a;
        stack_d[top++] = da;
      }
      stack[top] = b;
      stack_d[top++] = db;
    }
  }
  best.distance = std::sqrt(best2);
  return best;
}

bool TriangleBVH::within(const Vec3& p, double tol, int* hint) const {
  if (tree_.empty() || !(tol >= 0)) return false;
  // A triangle whose box, widened by a little more than tol, misses p is farther than tol: most
  // triangles of a leaf are passed over without their closest point.
  const double slack = tol * (1 + 1e-9) + 1e-300;
  auto near = [&](int t) {
    const auto& tr = tris_[t];
    const Vec3 &a = nodes_[tr[0]], &b = nodes_[tr[1]], &c = nodes_[tr[2]];
    if (p.x < std::min({a.x, b.x, c.x}) - slack || p.x > std::max({a.x, b.x, c.x}) + slack ||
        p.y < std::min({a.y, b.y, c.y}) - slack || p.y > std::max({a.y, b.y, c.y}) + slack ||
        p.z < std::min({a.z, b.z, c.z}) - slack || p.z > std::max({a.z, b.z, c.z}) + slack)
      return false;
    Vec3 d = closest_point_on_triangle(p, a, b, c) - p;
    return std::sqrt(dot(d, d)) <= tol;
  };
  if (hint && *hint >= 0 && *hint < static_cast<int>(tris_.size()) && near(*hint)) return true;
  // A box is skipped only when clearly farther than tol: its distance is a lower bound of its
  // triangles' (rounding must not skip the one triangle near enough).
  const double reach2 = tol * tol * (1 + 1e-9) + 1e-300;
  int stack[128];
  int top = 0;
  if (box_distance2(p, tree_[0].lo, tree_[0].hi) > reach2) return false;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = tree_[stack[--top]];
    if (n.count > 0) {
      for (int i = n.first; i < n.first + n.count; ++i)
        if (near(order_[i])) {
          if (hint) *hint = order_[i];
          return true;
        }
      continue;
    }
    int a = n.first, b = n.right;
    double da = box_distance2(p, tree_[a].lo, tree_[a].hi), db = box_distance2(p, tree_[b].lo, tree_[b].hi);
    if (da < db) {
      std::swap(a, b);
      std::swap(da, db);
    }
    // The nearer child is popped first.
    if (da <= reach2 && top < 128) stack[top++] = a;
    if (db <= reach2 && top < 128) stack[top++] = b;
  }
  return false;
}

}  // namespace medmesh
