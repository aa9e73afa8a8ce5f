#include "meshing/mesh.hpp"

#include <algorithm>

#include "core/errors.hpp"
#include "subdivide/subdivide.hpp"

namespace medmesh::meshing {
std::string_view layer_name() { return "meshing"; }

int node_count(CellType t) {
  switch (t) {
    case CellType::Line2: return 2;
    case CellType::Tri3: return 3;
    case CellType::Quad4: return 4;
    case CellType::Tet4: return 4;
    case CellType::Hex8: return 8;
    case CellType::Prism6: return 6;
    case CellType::Pyramid5: return 5;
  }
  return 0;
}

int cell_dimension(CellType t) {
  switch (t) {
    case CellType::Line2: return 1;
    case CellType::Tri3:
    case CellType::Quad4: return 2;
    default: return 3;
  }
}

std::string_view to_string(MeshScheme s) {
  switch (s) {
    case MeshScheme::Unspecified: return "unspecified";
    case MeshScheme::Sweep: return "sweep";
    case MeshScheme::Mapped: return "mapped";
    case MeshScheme::Tet: return "tet";
  }
  return "unspecified";
}

std::string_view to_string(CellType t) {
  switch (t) {
    case CellType::Line2: return "line";
    case CellType::Tri3: return "triangle";
    case CellType::Quad4: return "quad";
    case CellType::Tet4: return "tetra";
    case CellType::Hex8: return "hexahedron";
    case CellType::Prism6: return "wedge";
    case CellType::Pyramid5: return "pyramid";
  }
  return "?";
}

static void check_ids(const Mesh& m, CellType t, std::span<const int> ids) {
  if (static_cast<int>(ids.size()) != node_count(t))
    throw InvalidArgument("mesh: wrong number of nodes for a " + std::string(to_string(t)));
  for (int id : ids)
    if (id < 0 || id >= static_cast<int>(m.nodes.size()))
      throw InvalidArgument("mesh: node id " + std::to_string(id) + " out of range");
}

int Mesh::add_cell(CellType t, std::span<const int> ids, int kernel) {
  check_ids(*this, t, ids);
  cell_types.push_back(t);
  cell_nodes.insert(cell_nodes.end(), ids.begin(), ids.end());
  cell_offsets.push_back(static_cast<int>(cell_nodes.size()));
  cell_kernel.push_back(kernel);
  return static_cast<int>(cell_types.size()) - 1;
}

int Mesh::add_facet(CellType t, std::span<const int> ids, int entity) {
  check_ids(*this, t, ids);
  facet_types.push_back(t);
  facet_nodes.insert(facet_nodes.end(), ids.begin(), ids.end());
  facet_offsets.push_back(static_cast<int>(facet_nodes.size()));
  facet_entity.push_back(entity);
  return static_cast<int>(facet_types.size()) - 1;
}

int Mesh::num_kernels() const {
  int k = -1;
  for (int v : cell_kernel) k = std::max(k, v);
  return k + 1;
}

std::vector<int> Mesh::facet_entities() const {
  std::vector<int> e = facet_entity;
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  return e;
}

}  // namespace medmesh::meshing
