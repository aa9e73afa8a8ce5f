#include "meshing/mesh_writers.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/errors.hpp"

namespace medmesh::meshing {

void validate_mesh_for_writing(const Mesh& m) {
  auto bad = [](const std::string& what) { throw InvalidArgument("mesh writer: " + what); };
  if (m.dimension != 2 && m.dimension != 3) bad("dimension " + std::to_string(m.dimension) + " (expected 2 or 3)");
  const std::size_t nc = m.num_cells(), nf = m.num_facets();
  if (m.cell_offsets.size() != nc + 1 || m.cell_kernel.size() != nc ||
      static_cast<std::size_t>(m.cell_offsets.back()) != m.cell_nodes.size())
    bad("cell arrays have inconsistent sizes");
  if (m.facet_offsets.size() != nf + 1 || m.facet_entity.size() != nf ||
      static_cast<std::size_t>(m.facet_offsets.back()) != m.facet_nodes.size())
    bad("facet arrays have inconsistent sizes");
  const auto n = static_cast<int>(m.nodes.size());
  for (std::size_t c = 0; c < nc; ++c) {
    const CellType t = m.cell_types[c];
    if (cell_dimension(t) != m.dimension)
      bad("cell " + std::to_string(c) + " is a " + std::string(to_string(t)) + " in a " +
          std::to_string(m.dimension) + "D mesh");
    if (m.cell_offsets[c + 1] - m.cell_offsets[c] != node_count(t))
      bad("cell " + std::to_string(c) + " has the wrong number of nodes");
    if (m.cell_kernel[c] < 0) bad("cell " + std::to_string(c) + " has a negative kernel id");
  }
  for (std::size_t f = 0; f < nf; ++f) {
    const CellType t = m.facet_types[f];
    if (cell_dimension(t) != m.dimension - 1)
      bad("facet " + std::to_string(f) + " is a " + std::string(to_string(t)) + " in a " +
          std::to_string(m.dimension) + "D mesh");
    if (m.facet_offsets[f + 1] - m.facet_offsets[f] != node_count(t))
      bad("facet " + std::to_string(f) + " has the wrong number of nodes");
    if (m.facet_entity[f] < 0) bad("facet " + std::to_string(f) + " has a negative entity id");
  }
  for (int v : m.cell_nodes)
    if (v < 0 || v >= n) bad("cell node id " + std::to_string(v) + " out of range");
  for (int v : m.facet_nodes)
    if (v < 0 || v >= n) bad("facet node id " + std::to_string(v) + " out of range");
}

void write_mesh(const std::string& path, const Mesh& m, const MeshWriteOptions& options) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".msh") return write_msh(path, m, options);
  if (ext == ".vtu") return write_vtu(path, m, options);
  if (ext == ".inp") return write_inp(path, m, options);
  throw UsageError("cannot write mesh " + path + ": unknown extension '" + ext +
                   "' (expected .msh, .vtu or .inp)");
}

}  // namespace medmesh::meshing
