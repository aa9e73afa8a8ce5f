#include "io/medial_vtu.hpp"

#include <charconv>
#include <string>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"

namespace medmesh {
namespace {

// Shortest round-trip decimal text, locale independent.
void put(std::string& out, double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
void put(std::string& out, long long v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

struct Cell {
  int a, b, c;    // c < 0 for a line
  int face, edge;
  int primary;
  int solid;
};

}  // namespace

std::string medial_to_vtu(const std::vector<const MedialObject*>& mos) {
  std::vector<Vec3> points;
  std::vector<double> radius;
  std::vector<Cell> cells;
  for (const MedialObject* mo : mos) {
    if (!mo) throw InvalidArgument("medial_to_vtu: null medial object");
    const int solid = mo->solid ? mo->solid->id : -1;
    for (std::size_t f = 0; f < mo->faces.size(); ++f) {
      const MedialFace& face = mo->faces[f];
      const int base = static_cast<int>(points.size());
      for (const MedialSample& s : face.points) {
        points.push_back(s.p);
        radius.push_back(s.r);
      }
      for (const auto& t : face.triangles) {
        for (int k : t)
          if (k < 0 || static_cast<std::size_t>(k) >= face.points.size())
            throw InvalidArgument("medial_to_vtu: medial face " + std::to_string(f) + " uses point " +
                                  std::to_string(k) + ", out of range");
        cells.push_back({base + t[0], base + t[1], base + t[2], static_cast<int>(f), -1, face.primary ? 1 : 0, solid});
      }
    }
    for (std::size_t e = 0; e < mo->edges.size(); ++e) {
      const MedialEdge& edge = mo->edges[e];
      const int base = static_cast<int>(points.size());
      for (const MedialSample& s : edge.geometry) {
        points.push_back(s.p);
        radius.push_back(s.r);
      }
      for (std::size_t i = 1; i < edge.geometry.size(); ++i)
        cells.push_back({base + static_cast<int>(i) - 1, base + static_cast<int>(i), -1, -1, static_cast<int>(e),
                         edge.primary ? 1 : 0, solid});
    }
  }

  std::string out;
  out.reserve(points.size() * 80 + cells.size() * 60 + 2048);
  out += "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
         "  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"";
  put(out, static_cast<long long>(points.size()));
  out += "\" NumberOfCells=\"";
  put(out, static_cast<long long>(cells.size()));
  out += "\">\n      <PointData Scalars=\"radius\">\n"
         "        <DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (double r : radius) {
    out += "          ";
    put(out, r);
    out += '\n';
  }
  out += "        </DataArray>\n      </PointData>\n"
         "      <CellData Scalars=\"medial_face\">\n";
  auto int_array = [&](const char* name, auto value) {
    out += "        <DataArray type=\"Int32\" Name=\"";
    out += name;
    out += "\" format=\"ascii\">\n";
    for (const Cell& c : cells) {
      out += "          ";
      put(out, static_cast<long long>(value(c)));
      out += '\n';
    }
    out += "        </DataArray>\n";
  };
  int_array("medial_face", [](const Cell& c) { return c.face; });
  int_array("medial_edge", [](const Cell& c) { return c.edge; });
  int_array("primary", [](const Cell& c) { return c.primary; });
  int_array("solid", [](const Cell& c) { return c.solid; });
  out += "      </CellData>\n      <Points>\n"
         "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& p : points) {
    out += "          ";
    put(out, p.x);
    out += ' ';
    put(out, p.y);
    out += ' ';
    put(out, p.z);
    out += '\n';
  }
  out += "        </DataArray>\n      </Points>\n      <Cells>\n"
         "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const Cell& c : cells) {
    out += "          ";
    put(out, static_cast<long long>(c.a));
    out += ' ';
    put(out, static_cast<long long>(c.b));
    if (c.c >= 0) {
      out += ' ';
      put(out, static_cast<long long>(c.c));
    }
    out += '\n';
  }
  out += "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  long long offset = 0;
  for (const Cell& c : cells) {
    offset += c.c >= 0 ? 3 : 2;
    out += "          ";
    put(out, offset);
    out += '\n';
  }
  out += "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (const Cell& c : cells) out += c.c >= 0 ? "          5\n" : "          3\n";
  out += "        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  return out;
}

void write_medial_vtu(const std::string& path, const std::vector<const MedialObject*>& mos) {
  write_file_atomic(path, medial_to_vtu(mos));
}

}  // namespace medmesh
