// Checks on medial objects shared by the tests.
#pragma once
#include <functional>
#include <set>
#include <vector>

#include "medial/medial_object.hpp"

namespace medmesh::testing {

/// Number of connected components of the medial graph (isolated vertices count).
inline int count_components(const MedialObject& mo) {
  std::vector<int> parent(mo.vertices.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  std::function<int(int)> find = [&](int i) { return parent[i] == i ? i : parent[i] = find(parent[i]); };
  for (const auto& e : mo.edges) parent[find(e.v0)] = find(e.v1);
  std::set<int> roots;
  for (std::size_t i = 0; i < parent.size(); ++i) roots.insert(find(static_cast<int>(i)));
  return static_cast<int>(roots.size());
}

}  // namespace medmesh::testing
