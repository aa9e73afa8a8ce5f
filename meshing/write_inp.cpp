// Abaqus / CalculiX input writer (Abaqus Keywords Reference: *NODE, *ELEMENT, *NSET, *SURFACE).
// Element numbers are the mesh's cell indices + 1, node numbers the node indices + 1; elements
// are grouped in one *ELEMENT block per (kernel, type) with ELSET=KERNEL_<k>. Pyramids are written
// as collapsed 8-node bricks (C3D8 with the apex repeated), the usual Abaqus substitute.
#include <algorithm>
#include <map>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "meshing/cell_topology.hpp"
#include "meshing/detail/text_buffer.hpp"
#include "meshing/mesh_writers.hpp"

namespace medmesh::meshing {
namespace {

constexpr int kPerLine = 16;  // Abaqus data lines hold at most 16 entries

const char* abaqus_type(CellType t) {
  switch (t) {
    case CellType::Tri3: return "CPS3";
    case CellType::Quad4: return "CPS4";
    case CellType::Tet4: return "C3D4";
    case CellType::Hex8: return "C3D8R";
    case CellType::Prism6: return "C3D6";
    case CellType::Pyramid5: return "C3D8";
    case CellType::Line2: return "T2D2";
  }
  return "?";
}

// Abaqus face label (S<n>) of local face i of cell_topology's local_facets. Hex, prism and tet
// faces are listed there in Abaqus order; for the collapsed brick the base is S1 and the four
// triangles are S3..S6 (S2 is the collapsed top).
int abaqus_face(CellType t, int i) { return t == CellType::Pyramid5 && i > 0 ? i + 2 : i + 1; }

void id_list(detail::TextBuffer& out, const std::vector<int>& ids) {
  for (std::size_t i = 0; i < ids.size(); ++i) {
    out << ids[i] + 1;
    out << ((i + 1) % kPerLine == 0 || i + 1 == ids.size() ? "\n" : ", ");
  }
}

}  // namespace

void write_inp(const std::string& path, const Mesh& m, const MeshWriteOptions& options) {
  validate_mesh_for_writing(m);
  detail::TextBuffer out(options.precision);
  out.reserve(m.nodes.size() * 64 + m.cell_nodes.size() * 12);
  out << "*HEADING\nmedmesh " << m.dimension << "D mesh: " << m.nodes.size() << " nodes, " << m.num_cells()
      << " cells\n";

  out << "*NODE\n";
  for (std::size_t v = 0; v < m.nodes.size(); ++v) {
    const Vec3& p = m.nodes[v];
    // 2D meshes lie in z = 0: plane elements take two coordinates.
    out << v + 1 << ", " << p.x << ", " << p.y;
    if (m.dimension == 3) out << ", " << p.z;
    out << '\n';
  }

  // (kernel, type) -> cells, in mesh order within a group.
  std::map<std::pair<int, int>, std::vector<int>> groups;
  for (std::size_t c = 0; c < m.num_cells(); ++c)
    groups[{m.cell_kernel[c], static_cast<int>(m.cell_types[c])}].push_back(static_cast<int>(c));
  for (const auto& [key, cells] : groups) {
    const auto t = static_cast<CellType>(key.second);
    out << "*ELEMENT, TYPE=" << abaqus_type(t) << ", ELSET=KERNEL_" << key.first << '\n';
    for (int c : cells) {
      out << c + 1;
      const auto ids = m.cell(static_cast<std::size_t>(c));
      for (int v : ids) out << ", " << v + 1;
      if (t == CellType::Pyramid5)
        for (int k = 0; k < 3; ++k) out << ", " << ids[4] + 1;
      out << '\n';
    }
  }

  const char* prefix = m.dimension == 2 ? "EDGE_" : "FACE_";
  std::map<int, std::vector<int>> entity_nodes;
  for (std::size_t f = 0; f < m.num_facets(); ++f) {
    auto& nodes = entity_nodes[m.facet_entity[f]];
    for (int v : m.facet(f)) nodes.push_back(v);
  }
  for (auto& [e, nodes] : entity_nodes) {
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    out << "*NSET, NSET=" << prefix << e << '\n';
    id_list(out, nodes);
  }

  if (m.dimension == 3 && options.inp_surfaces && m.num_facets() > 0) {
    // Match each boundary facet to the cell face with the same node set (sorted keys).
    struct CellFace {
      FacetKey key;
      int cell, face;
    };
    std::vector<CellFace> faces;
    for (std::size_t c = 0; c < m.num_cells(); ++c) {
      const auto ids = m.cell(c);
      const auto local = local_facets(m.cell_types[c]);
      for (std::size_t i = 0; i < local.size(); ++i) {
        std::array<int, 4> g{};
        for (int k = 0; k < local[i].n; ++k) g[static_cast<std::size_t>(k)] = ids[static_cast<std::size_t>(local[i].v[k])];
        faces.push_back({facet_key(std::span<const int>(g.data(), static_cast<std::size_t>(local[i].n))),
                         static_cast<int>(c), static_cast<int>(i)});
      }
    }
    std::sort(faces.begin(), faces.end(), [](const CellFace& a, const CellFace& b) { return a.key < b.key; });
    std::map<int, std::vector<std::pair<int, int>>> surfaces;  // entity -> (element, face label)
    for (std::size_t f = 0; f < m.num_facets(); ++f) {
      const FacetKey k = facet_key(m.facet(f));
      auto it = std::lower_bound(faces.begin(), faces.end(), k,
                                 [](const CellFace& a, const FacetKey& b) { return a.key < b; });
      if (it == faces.end() || it->key != k)
        throw InvalidArgument("write_inp: boundary facet " + std::to_string(f) + " (entity " +
                              std::to_string(m.facet_entity[f]) + ") is not a face of any cell");
      surfaces[m.facet_entity[f]].emplace_back(
          it->cell + 1, abaqus_face(m.cell_types[static_cast<std::size_t>(it->cell)], it->face));
    }
    for (const auto& [e, list] : surfaces) {
      out << "*SURFACE, TYPE=ELEMENT, NAME=" << prefix << e << '\n';
      for (const auto& [el, label] : list) out << el << ", S" << label << '\n';
    }
  }
  write_file_atomic(path, out.str());
}

}  // namespace medmesh::meshing
