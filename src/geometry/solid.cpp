#include "geometry/solid.hpp"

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

}  // namespace medmesh
