// Disjoint sets over 0..n-1 (union by assignment, path halving): the components of the medial
// construction's cells and fragments, and the interval assignment's curve classes.
#pragma once
#include <numeric>
#include <vector>

namespace medmesh {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  /// The representative of a's set. \pre 0 <= a < n.
  int find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  /// Joins the sets of a and b; the union's representative is b's. \pre 0 <= a, b < n.
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

}  // namespace medmesh
