// VTK XML UnstructuredGrid writer (ASCII DataArrays; VTK file format documentation, "XML File
// Formats"). Only the cells are written (not the boundary facets), with cell data `kernel`,
// `scheme` (MeshScheme of the cell's kernel: 0 unspecified, 1 sweep, 2 mapped, 3 tet) and the
// quality `scaled_jacobian`.
#include <array>

#include "io/atomic_file.hpp"
#include "meshing/detail/text_buffer.hpp"
#include "meshing/mesh_writers.hpp"
#include "meshing/quality.hpp"

namespace medmesh::meshing {
namespace {

int vtk_type(CellType t) {
  switch (t) {
    case CellType::Line2: return 3;
    case CellType::Tri3: return 5;
    case CellType::Quad4: return 9;
    case CellType::Tet4: return 10;
    case CellType::Hex8: return 12;
    case CellType::Prism6: return 13;
    case CellType::Pyramid5: return 14;
  }
  return 0;
}

// VTK's wedge has its first triangle's normal pointing away from the second triangle, Gmsh's
// prism towards it: the same prism is (0 2 1 3 5 4) in VTK order. Other linear types agree.
constexpr std::array<int, 6> kGmshPrismToVtk{0, 2, 1, 3, 5, 4};

}  // namespace

void write_vtu(const std::string& path, const Mesh& m, const MeshWriteOptions& options) {
  validate_mesh_for_writing(m);
  detail::TextBuffer out(options.precision);
  out.reserve(m.nodes.size() * 60 + m.cell_nodes.size() * 10 + m.num_cells() * 40);
  out << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
         "  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" << m.nodes.size() << "\" NumberOfCells=\"" << m.num_cells() << "\">\n";

  out << "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& p : m.nodes) out << "          " << p.x << ' ' << p.y << ' ' << p.z << '\n';
  out << "        </DataArray>\n      </Points>\n";

  out << "      <Cells>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    const auto ids = m.cell(c);
    out << "         ";
    if (m.cell_types[c] == CellType::Prism6) {
      for (int k : kGmshPrismToVtk) out << ' ' << ids[static_cast<std::size_t>(k)];
    } else {
      for (int v : ids) out << ' ' << v;
    }
    out << '\n';
  }
  out << "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < m.num_cells(); ++c) out << "          " << m.cell_offsets[c + 1] << '\n';
  out << "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (CellType t : m.cell_types) out << "          " << vtk_type(t) << '\n';
  out << "        </DataArray>\n      </Cells>\n";

  out << "      <CellData Scalars=\"scaled_jacobian\">\n"
         "        <DataArray type=\"Int32\" Name=\"kernel\" format=\"ascii\">\n";
  for (int k : m.cell_kernel) out << "          " << k << '\n';
  out << "        </DataArray>\n        <DataArray type=\"Int32\" Name=\"scheme\" format=\"ascii\">\n";
  for (int k : m.cell_kernel) out << "          " << static_cast<int>(m.scheme_of_kernel(k)) << '\n';
  out << "        </DataArray>\n        <DataArray type=\"Float64\" Name=\"scaled_jacobian\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < m.num_cells(); ++c) out << "          " << cell_scaled_jacobian(m, c) << '\n';
  out << "        </DataArray>\n      </CellData>\n"
         "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  write_file_atomic(path, out.str());
}

}  // namespace medmesh::meshing
