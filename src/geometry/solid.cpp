#include "geometry/solid.hpp"

#include <algorithm>

namespace medmesh {

namespace {
template <class T>
int index_of(const std::vector<T>& v, int id) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i].id == id) return static_cast<int>(i);
  return -1;
}
}  // namespace

int Solid::face_index(int id) const { return index_of(faces, id); }
int Solid::edge_index(int id) const { return index_of(edges, id); }
int Solid::vertex_index(int id) const { return index_of(vertices, id); }

std::map<int, std::vector<Vec3>> boundary_nodes_by_face(const Solid& s, const std::set<int>& faces) {
  std::map<int, std::vector<int>> ids;
  for (std::size_t t = 0; t < s.boundary.triangles.size(); ++t)
    if (faces.empty() || faces.count(s.boundary.triangle_face[t])) {
      auto& l = ids[s.boundary.triangle_face[t]];
      l.insert(l.end(), s.boundary.triangles[t].begin(), s.boundary.triangles[t].end());
    }
  std::map<int, std::vector<Vec3>> out;
  for (auto& [f, l] : ids) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
    auto& pts = out[f];
    for (int v : l) pts.push_back(s.boundary.nodes[static_cast<std::size_t>(v)]);
  }
  return out;
}

}  // namespace medmesh
