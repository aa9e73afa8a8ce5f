// The mesh writers (meshing/mesh_writers.hpp) on small meshes built by hand, each output read
// back independently with Debian's /usr/bin/python3: meshio for every format, Gmsh itself for
// .msh (physical groups, element counts, every element in a physical group, no load errors) and
// a small parser applying the Abaqus face numbering to the .inp element-face surfaces.
#include <gtest/gtest.h>

#include "support/test_meshes.hpp"
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "meshing/cell_topology.hpp"
#include "meshing/mesh.hpp"
#include "meshing/mesh_writers.hpp"
#include "meshing/quality.hpp"

namespace medmesh::meshing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
const char* kPython = "/usr/bin/python3";

// ------------------------------------------------------------------ meshes

// 4 x 3 unit quads; kernel 0 for x < 2, kernel 1 for x > 2; boundary lines counter-clockwise
// around the domain on CAD edges 10 (bottom), 11 (right), 12 (top), 13 (left).
Mesh two_kernel_grid() {
  constexpr int nx = 4, ny = 3;
  Mesh m;
  m.dimension = 2;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) m.add_node({double(i), double(j), 0});
  auto id = [](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::array<int, 4> q{id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
      m.add_cell(CellType::Quad4, q, i < 2 ? 0 : 1);
    }
  auto line = [&](int a, int b, int e) {
    const std::array<int, 2> l{a, b};
    m.add_facet(CellType::Line2, l, e);
  };
  for (int i = 0; i < nx; ++i) line(id(i, 0), id(i + 1, 0), 10);
  for (int j = 0; j < ny; ++j) line(id(nx, j), id(nx, j + 1), 11);
  for (int i = nx; i > 0; --i) line(id(i, ny), id(i - 1, ny), 12);
  for (int j = ny; j > 0; --j) line(id(0, j), id(0, j - 1), 13);
  return m;
}

// One hex (kernel 0), a prism on its x = 1 face (kernel 0), a pyramid on its top (kernel 1) and a
// tet on the pyramid's y = 0 side (kernel 1). Boundary faces: entity 0 in z = 0, entity 1 the other
// faces of the hex and prism, entity 2 those of the pyramid and tet.
Mesh mixed3d() {
  Mesh m = medmesh::testing::mixed3d_cells();

  std::map<FacetKey, int> uses;
  auto faces_of = [&](std::size_t c, auto&& visit) {
    const auto ids = m.cell(c);
    for (const LocalFacet& f : local_facets(m.cell_types[c])) {
      std::vector<int> g;
      for (int k = 0; k < f.n; ++k) g.push_back(ids[static_cast<std::size_t>(f.v[k])]);
      visit(g);
    }
  };
  for (std::size_t c = 0; c < m.num_cells(); ++c) faces_of(c, [&](const std::vector<int>& g) { ++uses[facet_key(g)]; });
  for (std::size_t c = 0; c < m.num_cells(); ++c)
    faces_of(c, [&](const std::vector<int>& g) {
      if (uses[facet_key(g)] != 1) return;
      bool bottom = true;
      for (int v : g) bottom = bottom && m.nodes[static_cast<std::size_t>(v)].z == 0;
      const int e = bottom ? 0 : (c < 2 ? 1 : 2);
      m.add_facet(g.size() == 3 ? CellType::Tri3 : CellType::Quad4, g, e);
    });
  return m;
}

// ------------------------------------------------------------------ helpers

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class MeshWriters : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("medmesh_writers_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }

  // Runs `script` with /usr/bin/python3 on `file`; returns the JSON printed on its last line.
  json run_python(const std::string& script, const fs::path& file) {
    const fs::path py = dir_ / "check.py";
    std::ofstream(py) << script;
    const fs::path err = dir_ / "check.err";
    const std::string cmd = std::string(kPython) + " " + quote(py.string()) + " " + quote(file.string()) +
                            " 2>" + quote(err.string());
    FILE* pipe = ::popen(cmd.c_str(), "r");
    if (!pipe) {
      ADD_FAILURE() << "cannot run " << cmd;
      return {};
    }
    std::string out;
    char buf[4096];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
    const int status = ::pclose(pipe);
    EXPECT_EQ(status, 0) << cmd << "\n" << slurp(err);
    std::istringstream lines(out);
    std::string line, last;
    while (std::getline(lines, line))
      if (!line.empty()) last = line;
    try {
      return json::parse(last);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "no JSON from " << cmd << ": " << out << "\n" << slurp(err);
      return {};
    }
  }

  fs::path dir_;
};

// meshio's view: point count, cells per type, connectivity per type, cell data, point sets.
const char* kMeshio = R"PY(
import json, sys
import meshio
m = meshio.read(sys.argv[1])
out = {"points": int(len(m.points)), "coords": m.points.tolist(), "cells": {}, "connectivity": {},
       "cell_data": {}, "point_sets": {}}
for b in m.cells:
    out["cells"][b.type] = out["cells"].get(b.type, 0) + int(len(b.data))
    out["connectivity"].setdefault(b.type, []).extend(b.data.tolist())
for name, arrays in m.cell_data.items():
    out["cell_data"][name] = [float(x) for a in arrays for x in a]
for name, ids in m.point_sets.items():
    out["point_sets"][name] = sorted(int(i) for i in ids)
print(json.dumps(out))
)PY";

// Gmsh's view: load errors and warnings, physical groups with their element counts, element counts by Gmsh
// type, elements in entities without a physical group, number of nodes.
const char* kGmsh = R"PY(
import json, sys
import gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.logger.start()
gmsh.open(sys.argv[1])
log = gmsh.logger.get()
out = {"errors": [l for l in log if l.startswith("Error") or l.startswith("Warning")],
       "groups": {}, "types": {},
       "elements": 0, "orphans": 0}
for dim, tag in gmsh.model.getPhysicalGroups():
    n = 0
    for e in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
        _, tags, _ = gmsh.model.mesh.getElements(dim, e)
        n += sum(len(t) for t in tags)
    out["groups"][gmsh.model.getPhysicalName(dim, tag)] = [dim, tag, n]
for dim, tag in gmsh.model.getEntities():
    types, tags, _ = gmsh.model.mesh.getElements(dim, tag)
    n = sum(len(t) for t in tags)
    out["elements"] += n
    if n and len(gmsh.model.getPhysicalGroupsForEntity(dim, tag)) == 0:
        out["orphans"] += n
    for t, ts in zip(types, tags):
        out["types"][str(int(t))] = out["types"].get(str(int(t)), 0) + len(ts)
node_tags, _, _ = gmsh.model.mesh.getNodes()
out["nodes"] = len(set(int(t) for t in node_tags))
gmsh.logger.stop()
gmsh.finalize()
print(json.dumps(out))
)PY";

// Reads the .inp directly: the element sets given on *ELEMENT (0-based cell ids), the node sets
// of the element-face surfaces (Abaqus face numbering from
// the Abaqus manual, 0-based node ids) and the largest number of entries on a data line.
const char* kInpSurfaces = R"PY(
import json, sys
hexf = [[1, 2, 3, 4], [5, 8, 7, 6], [1, 5, 6, 2], [2, 6, 7, 3], [3, 7, 8, 4], [4, 8, 5, 1]]
faces = {"C3D8": hexf, "C3D8R": hexf,
         "C3D6": [[1, 2, 3], [4, 6, 5], [1, 4, 5, 2], [2, 5, 6, 3], [3, 6, 4, 1]],
         "C3D4": [[1, 2, 3], [1, 4, 2], [2, 4, 3], [3, 4, 1]]}
elements, surfaces, elsets, mode, widest, keywords = {}, {}, {}, None, 0, []
for raw in open(sys.argv[1]):
    line = raw.strip()
    if not line or line.startswith("**"):
        continue
    if line.startswith("*"):
        parts = [p.strip() for p in line[1:].split(",")]
        params = dict(p.split("=", 1) for p in parts[1:] if "=" in p)
        key = parts[0].upper()
        keywords.append(key)
        mode = None
        if key == "ELEMENT":
            mode = ("E", params["TYPE"], params.get("ELSET"))
        elif key == "SURFACE":
            assert params["TYPE"] == "ELEMENT"
            mode = ("S", params["NAME"])
            surfaces[params["NAME"]] = []
        elif key == "HEADING":
            mode = ("H", None)
        continue
    if mode and mode[0] == "H":
        continue
    widest = max(widest, len(line.split(",")))
    if mode and mode[0] == "E":
        v = [int(x) for x in line.split(",")]
        elements[v[0]] = (mode[1], v[1:])
        if mode[2]:
            elsets.setdefault(mode[2], []).append(v[0] - 1)
    elif mode and mode[0] == "S":
        el, label = [x.strip() for x in line.split(",")]
        t, nodes = elements[int(el)]
        f = faces[t][int(label[1:]) - 1]
        surfaces[mode[1]].append(sorted(set(nodes[i - 1] - 1 for i in f)))
print(json.dumps({"surfaces": surfaces, "elsets": {k: sorted(v) for k, v in elsets.items()},
                  "widest": widest, "keywords": sorted(set(keywords))}))
)PY";

std::vector<std::vector<int>> facet_node_sets(const Mesh& m, int entity) {
  std::vector<std::vector<int>> sets;
  for (std::size_t f = 0; f < m.num_facets(); ++f)
    if (m.facet_entity[f] == entity) {
      std::vector<int> s(m.facet(f).begin(), m.facet(f).end());
      std::sort(s.begin(), s.end());
      sets.push_back(s);
    }
  std::sort(sets.begin(), sets.end());
  return sets;
}

std::vector<int> facet_nodes_of(const Mesh& m, int entity) {
  std::vector<int> s;
  for (const auto& f : facet_node_sets(m, entity)) s.insert(s.end(), f.begin(), f.end());
  std::sort(s.begin(), s.end());
  s.erase(std::unique(s.begin(), s.end()), s.end());
  return s;
}

// The coordinates read back are the written doubles exactly (shortest round-trip text).
void expect_coords(const json& r, const Mesh& m) {
  ASSERT_EQ(r["coords"].size(), m.nodes.size());
  for (std::size_t v = 0; v < m.nodes.size(); ++v) {
    const auto& p = r["coords"][v];
    EXPECT_EQ(p[0].get<double>(), m.nodes[v].x) << v;
    EXPECT_EQ(p[1].get<double>(), m.nodes[v].y) << v;
    if (p.size() > 2) {
      EXPECT_EQ(p[2].get<double>(), m.nodes[v].z) << v;
    }
  }
}

void expect_kernel_elsets(const json& s, const Mesh& m) {
  std::map<std::string, std::vector<int>> expected;
  for (std::size_t c = 0; c < m.num_cells(); ++c)
    expected["KERNEL_" + std::to_string(m.cell_kernel[c])].push_back(static_cast<int>(c));
  EXPECT_EQ(s["elsets"].get<decltype(expected)>(), expected);
}

void expect_gmsh_2d(const json& g) {
  EXPECT_TRUE(g["errors"].empty()) << g["errors"].dump();
  EXPECT_EQ(g["nodes"], 20);
  EXPECT_EQ(g["elements"], 12 + 14);
  EXPECT_EQ(g["orphans"], 0);
  EXPECT_EQ(g["types"]["3"], 12);
  EXPECT_EQ(g["types"]["1"], 14);
  EXPECT_EQ(g["groups"].size(), 6u) << g["groups"].dump();
  EXPECT_EQ(g["groups"]["kernel_0"], json::array({2, 1, 6}));
  EXPECT_EQ(g["groups"]["kernel_1"], json::array({2, 2, 6}));
  EXPECT_EQ(g["groups"]["edge_10"], json::array({1, 3, 4}));
  EXPECT_EQ(g["groups"]["edge_12"], json::array({1, 5, 4}));
  EXPECT_EQ(g["groups"]["edge_13"], json::array({1, 6, 3}));
}

// ------------------------------------------------------------------ .msh

TEST_F(MeshWriters, Msh41TwoKernelGridLoadsInGmsh) {
  const Mesh m = two_kernel_grid();
  const fs::path p = dir_ / "grid.msh";
  write_mesh(p.string(), m, {});
  EXPECT_EQ(slurp(p).rfind("$MeshFormat\n4.1 0 8\n", 0), 0u);
  const json g = run_python(kGmsh, p);
  expect_gmsh_2d(g);
  EXPECT_EQ(g["groups"]["edge_11"], json::array({1, 4, 3}));

  const json r = run_python(kMeshio, p);
  EXPECT_EQ(r["points"], 20);
  EXPECT_EQ(r["cells"]["quad"], 12);
  EXPECT_EQ(r["cells"]["line"], 14);
  for (const auto& entry : fs::directory_iterator(dir_))  // no temporary file left beside it
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

TEST_F(MeshWriters, Msh22WithEntityNamesLoadsInGmsh) {
  const Mesh m = two_kernel_grid();
  MeshWriteOptions o;
  o.msh_version = 2.2;
  o.entity_names.assign(12, "");
  o.entity_names[11] = "outlet";
  const fs::path p = dir_ / "grid22.msh";
  write_mesh(p.string(), m, o);
  EXPECT_EQ(slurp(p).rfind("$MeshFormat\n2.2 0 8\n", 0), 0u);
  const json g = run_python(kGmsh, p);
  expect_gmsh_2d(g);
  EXPECT_EQ(g["groups"]["outlet"], json::array({1, 4, 3}));

  const json r = run_python(kMeshio, p);
  EXPECT_EQ(r["points"], 20);
  EXPECT_EQ(r["cells"]["quad"], 12);
  EXPECT_EQ(r["cells"]["line"], 14);
}

TEST_F(MeshWriters, MshMixed3DLoadsInGmsh) {
  const Mesh m = mixed3d();
  ASSERT_EQ(m.num_facets(), 14u);
  for (double version : {4.1, 2.2}) {
    SCOPED_TRACE(version);
    MeshWriteOptions o;
    o.msh_version = version;
    const fs::path p = dir_ / ("mixed" + std::to_string(version) + ".msh");
    write_mesh(p.string(), m, o);
    const json g = run_python(kGmsh, p);
    EXPECT_TRUE(g["errors"].empty()) << g["errors"].dump();
    EXPECT_EQ(g["nodes"], 12);
    EXPECT_EQ(g["elements"], 4 + 14);
    EXPECT_EQ(g["orphans"], 0);
    EXPECT_EQ(g["types"]["5"], 1);
    EXPECT_EQ(g["types"]["6"], 1);
    EXPECT_EQ(g["types"]["7"], 1);
    EXPECT_EQ(g["types"]["4"], 1);
    EXPECT_EQ(g["types"]["3"], 6);
    EXPECT_EQ(g["types"]["2"], 8);
    EXPECT_EQ(g["groups"]["kernel_0"], json::array({3, 1, 2}));
    EXPECT_EQ(g["groups"]["kernel_1"], json::array({3, 2, 2}));
    EXPECT_EQ(g["groups"]["face_0"], json::array({2, 3, 2}));
    EXPECT_EQ(g["groups"]["face_1"], json::array({2, 4, 6}));
    EXPECT_EQ(g["groups"]["face_2"], json::array({2, 5, 6}));

    const json r = run_python(kMeshio, p);
    EXPECT_EQ(r["points"], 12);
    EXPECT_EQ(r["cells"]["hexahedron"], 1);
    EXPECT_EQ(r["cells"]["wedge"], 1);
    EXPECT_EQ(r["cells"]["pyramid"], 1);
    EXPECT_EQ(r["cells"]["tetra"], 1);
    expect_coords(r, m);
  }
}

// ------------------------------------------------------------------ .vtu

TEST_F(MeshWriters, VtuTwoKernelGrid) {
  const Mesh m = two_kernel_grid();
  const fs::path p = dir_ / "grid.vtu";
  write_mesh(p.string(), m, {});
  const json r = run_python(kMeshio, p);
  EXPECT_EQ(r["points"], 20);
  EXPECT_EQ(r["cells"].size(), 1u);  // the boundary lines are not cells of the .vtu
  EXPECT_EQ(r["cells"]["quad"], 12);
  ASSERT_TRUE(r["cell_data"].contains("kernel"));
  ASSERT_TRUE(r["cell_data"].contains("scaled_jacobian"));
  std::vector<double> kernels(m.cell_kernel.begin(), m.cell_kernel.end());
  EXPECT_EQ(r["cell_data"]["kernel"].get<std::vector<double>>(), kernels);
  for (double q : r["cell_data"]["scaled_jacobian"]) EXPECT_DOUBLE_EQ(q, 1.0);
}

TEST_F(MeshWriters, VtuMixed3DWedgeOrderAndQuality) {
  const Mesh m = mixed3d();
  const fs::path p = dir_ / "mixed.vtu";
  write_mesh(p.string(), m, {});
  const json r = run_python(kMeshio, p);
  EXPECT_EQ(r["points"], 12);
  EXPECT_EQ(r["cells"]["hexahedron"], 1);
  EXPECT_EQ(r["cells"]["wedge"], 1);
  EXPECT_EQ(r["cells"]["pyramid"], 1);
  EXPECT_EQ(r["cells"]["tetra"], 1);
  // meshio turns VTK's wedge back into Gmsh's prism order: the round trip gives our nodes back.
  EXPECT_EQ(r["connectivity"]["wedge"][0], json::array({1, 5, 8, 2, 6, 9}));
  EXPECT_EQ(r["connectivity"]["pyramid"][0], json::array({4, 5, 6, 7, 10}));
  expect_coords(r, m);
  const QualityReport q = quality_report(m);
  const auto sj = r["cell_data"]["scaled_jacobian"].get<std::vector<double>>();
  ASSERT_EQ(sj.size(), 4u);
  for (std::size_t c = 0; c < 4; ++c) EXPECT_DOUBLE_EQ(sj[c], q.scaled_jacobian[c]);
  EXPECT_EQ(r["cell_data"]["kernel"], json::array({0.0, 0.0, 1.0, 1.0}));
}

// ------------------------------------------------------------------ .inp

TEST_F(MeshWriters, InpTwoKernelGrid) {
  const Mesh m = two_kernel_grid();
  const fs::path p = dir_ / "grid.inp";
  write_mesh(p.string(), m, {});
  const std::string text = slurp(p);
  EXPECT_NE(text.find("*ELEMENT, TYPE=CPS4, ELSET=KERNEL_0"), std::string::npos);
  EXPECT_NE(text.find("*ELEMENT, TYPE=CPS4, ELSET=KERNEL_1"), std::string::npos);
  const json r = run_python(kMeshio, p);
  EXPECT_EQ(r["points"], 20);
  EXPECT_EQ(r["cells"]["quad"], 12);
  for (int e : {10, 11, 12, 13}) {
    const std::string name = "EDGE_" + std::to_string(e);
    ASSERT_TRUE(r["point_sets"].contains(name)) << name;
    EXPECT_EQ(r["point_sets"][name].get<std::vector<int>>(), facet_nodes_of(m, e)) << name;
  }
  expect_coords(r, m);
  const json s = run_python(kInpSurfaces, p);
  EXPECT_LE(s["widest"].get<int>(), 16);
  EXPECT_TRUE(s["surfaces"].empty());
  expect_kernel_elsets(s, m);
}

TEST_F(MeshWriters, InpMixed3DSetsAndSurfaces) {
  const Mesh m = mixed3d();
  const fs::path p = dir_ / "mixed.inp";
  write_mesh(p.string(), m, {});
  const std::string text = slurp(p);
  EXPECT_NE(text.find("*ELEMENT, TYPE=C3D8R, ELSET=KERNEL_0"), std::string::npos);
  EXPECT_NE(text.find("*ELEMENT, TYPE=C3D6, ELSET=KERNEL_0"), std::string::npos);
  EXPECT_NE(text.find("*ELEMENT, TYPE=C3D8, ELSET=KERNEL_1\n3, 5, 6, 7, 8, 11, 11, 11, 11\n"), std::string::npos);
  EXPECT_NE(text.find("*ELEMENT, TYPE=C3D4, ELSET=KERNEL_1"), std::string::npos);
  const json r = run_python(kMeshio, p);
  EXPECT_EQ(r["points"], 12);
  EXPECT_EQ(r["cells"]["hexahedron"], 2);  // the hex and the collapsed-brick pyramid
  EXPECT_EQ(r["cells"]["wedge"], 1);
  EXPECT_EQ(r["cells"]["tetra"], 1);
  expect_coords(r, m);
  const json s = run_python(kInpSurfaces, p);
  EXPECT_LE(s["widest"].get<int>(), 16);
  expect_kernel_elsets(s, m);
  for (int e : {0, 1, 2}) {
    const std::string name = "FACE_" + std::to_string(e);
    EXPECT_EQ(r["point_sets"][name].get<std::vector<int>>(), facet_nodes_of(m, e)) << name;
    ASSERT_TRUE(s["surfaces"].contains(name)) << name;
    auto got = s["surfaces"][name].get<std::vector<std::vector<int>>>();
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, facet_node_sets(m, e)) << name;
  }
}

TEST_F(MeshWriters, InpLongNodeSetsWrapAt16) {
  // A 40 x 1 strip: the bottom edge set has 41 nodes -> 3 data lines of at most 16.
  Mesh m;
  m.dimension = 2;
  for (int j = 0; j <= 1; ++j)
    for (int i = 0; i <= 40; ++i) m.add_node({double(i), double(j), 0});
  for (int i = 0; i < 40; ++i) {
    const std::array<int, 4> q{i, i + 1, 41 + i + 1, 41 + i};
    m.add_cell(CellType::Quad4, q, 0);
    const std::array<int, 2> l{i, i + 1};
    m.add_facet(CellType::Line2, l, 0);
  }
  const fs::path p = dir_ / "strip.inp";
  write_mesh(p.string(), m, {});
  const json s = run_python(kInpSurfaces, p);
  EXPECT_LE(s["widest"].get<int>(), 16);
  const json r = run_python(kMeshio, p);
  EXPECT_EQ(r["point_sets"]["EDGE_0"].size(), 41u);
}

// ------------------------------------------------------------------ failures

TEST_F(MeshWriters, UnwritableDirectoryThrowsAndLeavesNoFile) {
  const Mesh m = two_kernel_grid();
  const fs::path missing = dir_ / "no_such_folder" / "out.msh";
  EXPECT_THROW(write_mesh(missing.string(), m, {}), InputError);
  EXPECT_FALSE(fs::exists(missing));
  // /proc accepts no new files, even for root.
  const std::string proc = "/proc/medmesh_writers_test_" + std::to_string(::getpid()) + ".vtu";
  EXPECT_THROW(write_mesh(proc, m, {}), InputError);
  EXPECT_FALSE(fs::exists(proc));
  if (::geteuid() != 0) {  // permissions do not stop root
    const fs::path ro = dir_ / "read_only";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    for (const char* name : {"a.msh", "a.vtu", "a.inp"})
      EXPECT_THROW(write_mesh((ro / name).string(), m, {}), InputError) << name;
    EXPECT_TRUE(fs::is_empty(ro));
    fs::permissions(ro, fs::perms::owner_all);
  }
}

TEST_F(MeshWriters, UnknownExtensionOrVersionIsAUsageError) {
  const Mesh m = two_kernel_grid();
  const fs::path p = dir_ / "mesh.stl";
  try {
    write_mesh(p.string(), m, {});
    ADD_FAILURE() << "no exception";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("'.stl'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_mesh((dir_ / "mesh").string(), m, {}), UsageError);
  MeshWriteOptions o;
  o.msh_version = 3.0;
  EXPECT_THROW(write_mesh((dir_ / "mesh.msh").string(), m, o), UsageError);
  EXPECT_TRUE(fs::is_empty(dir_));
  // Upper-case extensions are recognised.
  write_mesh((dir_ / "MESH.VTU").string(), m, {});
  EXPECT_TRUE(fs::exists(dir_ / "MESH.VTU"));
}

TEST_F(MeshWriters, InconsistentMeshIsAnInvalidArgument) {
  Mesh m = two_kernel_grid();
  m.cell_kernel.pop_back();
  EXPECT_THROW(write_mesh((dir_ / "bad.vtu").string(), m, {}), InvalidArgument);
  Mesh n = two_kernel_grid();
  n.cell_nodes[3] = 999;
  EXPECT_THROW(write_mesh((dir_ / "bad.inp").string(), n, {}), InvalidArgument);
  EXPECT_TRUE(fs::is_empty(dir_));
}

}  // namespace
}  // namespace medmesh::meshing
