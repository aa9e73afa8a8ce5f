// End-to-end tests of `medmesh mesh`: a sweepable sample comes out all-hex, every output format is
// read back independently (meshio, and Gmsh for .msh, under /usr/bin/python3) with every element
// in a physical group, the report's figures, and bad input (exit 3, one line, no file).
#include <algorithm>
#include <cmath>
#include <csignal>

#include "support/cli_fixture.hpp"

#include <set>

namespace {

using namespace medmesh::testing::cli;
namespace fs = std::filesystem;
using nlohmann::json;

class CliMesh : public Cli {
 protected:
  Result medmesh(const std::string& args) { return Cli::run(args); }
  Result python(const std::string& args) { return run_program(kPython, args); }
  /// Runs the Gmsh script `script` (it writes `step` into the test directory; `args` after the
  /// directory), then `medmesh mesh` on it at `size` with `stem`.msh and the report `stem`.json.
  Result mesh_generated(const char* script, const std::string& args, const std::string& step, const std::string& size,
                        const std::string& stem) {
    const fs::path make = dir_ / (stem + ".py");
    spit(make, script);
    EXPECT_EQ(python(quote(make.string()) + " " + quote(dir_.string()) + " " + args).code, 0);
    return medmesh("mesh " + quote((dir_ / step).string()) + " --size " + size + " -o " + quote(path(stem + ".msh").string()) +
                   " --report " + quote(path(stem + ".json").string()));
  }
};

// The hexes of a solid's report: none inverted, min scaled Jacobian >= 0.2, and the solid's volume
// within 0.5%.
void expect_valid_hexes(const json& solid) {
  EXPECT_LE(std::fabs(solid.at("volume_relative_error").get<double>()), 0.005);
  const auto q = solid.at("quality").at("hexahedron");
  EXPECT_GE(q.at("min_scaled_jacobian").get<double>(), 0.2);
  EXPECT_EQ(q.at("non_positive").get<int>(), 0);
}

// Reads a 3D mesh with meshio; prints "ok <hexes> <other cells> <volume>" (volume of the hexes by
// the divergence theorem on their faces split at face centres); checks positive hexes; for .msh
// also that every element of dimension 2 and 3 is in a physical group (Gmsh), for .vtu the cell
// data, for .inp the sets.
const char* kReadBack = R"PY(
import sys, meshio, numpy as np
path, fmt = sys.argv[1], sys.argv[2]
m = meshio.read(path)
hexes = m.cells_dict.get("hexahedron", np.zeros((0, 8), dtype=int))
others = sum(len(c.data) for c in m.cells if c.type in ("tetra", "wedge", "pyramid"))
assert len(hexes) > 0
P = m.points
faces = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
vol = np.zeros(len(hexes))
for f in faces:
    q = P[hexes[:, f]]
    c = q.mean(axis=1)
    for k in range(4):
        a, b = q[:, k], q[:, (k + 1) % 4]
        vol += np.einsum("ij,ij->i", c, np.cross(a, b)) / 6
assert (vol > 0).all(), "an inverted hex"
# Jacobian at every corner positive
for i, (a, b, c) in enumerate([(1, 3, 4), (2, 0, 5), (3, 1, 6), (0, 2, 7), (7, 5, 0), (4, 6, 1), (5, 7, 2), (6, 4, 3)]):
    e1, e2, e3 = P[hexes[:, a]] - P[hexes[:, i]], P[hexes[:, b]] - P[hexes[:, i]], P[hexes[:, c]] - P[hexes[:, i]]
    assert (np.einsum("ij,ij->i", e1, np.cross(e2, e3)) > 0).all(), "a corner is inverted"
if fmt == "vtu":
    for k in ("kernel", "scheme", "scaled_jacobian"):
        assert k in m.cell_data, list(m.cell_data)
    assert min(np.concatenate(m.cell_data["scaled_jacobian"])) > 0
    assert set(np.concatenate(m.cell_data["scheme"]).tolist()) <= {1, 3}
if fmt == "inp":
    text = open(path).read()
    assert "*ELSET" in text or "ELSET=KERNEL_" in text
    assert "*NSET, NSET=FACE_" in text and "*SURFACE, TYPE=ELEMENT, NAME=FACE_" in text
if fmt == "msh":
    import gmsh
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.open(path)
    tagged = 0
    for dim, tag in gmsh.model.getPhysicalGroups():
        for e in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
            types, tags, _ = gmsh.model.mesh.getElements(dim, e)
            tagged += sum(len(t) for t in tags)
    total = sum(len(t) for dim in (2, 3) for t in gmsh.model.mesh.getElements(dim)[1])
    assert tagged == total, (tagged, total)
    gmsh.finalize()
print("ok", len(hexes), others, repr(float(vol.sum())))
)PY";

// A plate 5 x 3 x 0.6 with two holes, and a sphere (not sweepable), written with Gmsh OCC.
const char* kMakeSolids = R"PY(
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
occ = gmsh.model.occ
gmsh.model.add("plate")
b = occ.addBox(0, 0, 0, 5, 3, 0.6)
c1 = occ.addCylinder(1.5, 1.5, -1, 0, 0, 3, 0.7)
c2 = occ.addCylinder(3.8, 1.2, -1, 0, 0, 3, 0.4)
occ.cut([(3, b)], [(3, c1), (3, c2)])
occ.synchronize()
gmsh.write(sys.argv[1] + "/plate_holes.step")
gmsh.model.remove()
gmsh.model.add("sphere")
occ.addSphere(0, 0, 0, 1)
occ.synchronize()
gmsh.write(sys.argv[1] + "/sphere.step")
gmsh.finalize()
)PY";

TEST_F(CliMesh, SampleIsAllHexInEveryFormat) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const fs::path script = dir_ / "read_back.py";
  spit(script, kReadBack);
  const fs::path msh = path("b.msh"), vtu = path("b.vtu"), inp = path("b.inp"), rep = path("b.json");
  Result r = medmesh("mesh " + quote(sample("l_bracket_holes.brep")) + " --size 0.25 -o " + quote(msh.string()) +
                     " --vtu " + quote(vtu.string()) + " --inp " + quote(inp.string()) + " --report " +
                     quote(rep.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("sweepable"), std::string::npos) << r.err;  // progress on stderr
  const json report = json::parse(slurp(rep));
  ASSERT_EQ(report.at("solids").size(), 1u);
  const json& s = report.at("solids")[0];
  EXPECT_EQ(s.at("scheme"), "sweep");
  EXPECT_EQ(s.at("sweep").at("layers"), 10);  // height 2.5 / size 0.25
  EXPECT_DOUBLE_EQ(s.at("hex_share").get<double>(), 1.0);
  EXPECT_LT(std::fabs(report.at("volume").at("relative_error").get<double>()), 0.005);
  EXPECT_GT(report.at("quality").at("hexahedron").at("min_scaled_jacobian").get<double>(), 0.2);
  EXPECT_EQ(report.at("quality").at("hexahedron").at("non_positive"), 0);
  EXPECT_TRUE(report.at("conformity").at("conforming").get<bool>());
  for (const char* key : {"recognise", "read_source", "source_quads", "extrude"})
    EXPECT_TRUE(s.at("seconds").contains(key)) << key;
  const std::size_t hexes = report.at("cells").at("hexahedron").get<std::size_t>();
  const double cad = report.at("volume").at("cad").get<double>();
  // The exact volume of the sample: (6 + 3) * 2.5 minus two holes of radius 0.25.
  EXPECT_NEAR(cad, (9 - 2 * M_PI * 0.0625) * 2.5, 1e-6);
  for (const auto& [file, fmt] : std::vector<std::pair<fs::path, std::string>>{{msh, "msh"}, {vtu, "vtu"}, {inp, "inp"}}) {
    SCOPED_TRACE(fmt);
    Result py = python(quote(script.string()) + " " + quote(file.string()) + " " + fmt);
    ASSERT_EQ(py.code, 0) << py.out << py.err;
    std::istringstream words(py.out);
    std::string ok;
    std::size_t h = 0, others = 1;
    double vol = 0;
    words >> ok >> h >> others >> vol;
    EXPECT_EQ(ok, "ok");
    EXPECT_EQ(h, hexes);
    EXPECT_EQ(others, 0u);
    EXPECT_NEAR(vol, cad, 0.005 * cad);
  }
}

TEST_F(CliMesh, PlateWithHolesMshReadBack) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const fs::path make = dir_ / "make.py", script = dir_ / "read_back.py";
  spit(make, kMakeSolids);
  spit(script, kReadBack);
  ASSERT_EQ(python(quote(make.string()) + " " + quote(dir_.string())).code, 0);
  const fs::path msh = path("p.msh"), rep = path("p.json");
  Result r = medmesh("mesh " + quote((dir_ / "plate_holes.step").string()) + " --size 0.2 --layers 3 -o " +
                     quote(msh.string()) + " --msh-version 2.2 --report " + quote(rep.string()) + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const json report = json::parse(slurp(rep));
  EXPECT_EQ(report.at("solids")[0].at("sweep").at("layers"), 3);
  const double exact = (15 - M_PI * (0.49 + 0.16)) * 0.6;
  EXPECT_NEAR(report.at("volume").at("cad").get<double>(), exact, 1e-6 * exact);
  Result py = python(quote(script.string()) + " " + quote(msh.string()) + " msh");
  ASSERT_EQ(py.code, 0) << py.out << py.err;
  std::istringstream words(py.out);
  std::string ok;
  std::size_t h = 0, others = 1;
  double vol = 0;
  words >> ok >> h >> others >> vol;
  EXPECT_EQ(h, report.at("cells").at("hexahedron").get<std::size_t>());
  EXPECT_NEAR(vol, exact, 0.005 * exact);
}

TEST_F(CliMesh, BadInputIsExit3WithOneLineAndNoFile) {
  spit(path("garbage.step"), "this is not a STEP file\n");
  spit(path("empty.brep"), "");
  const fs::path out = path("out.msh");
  for (const std::string& args :
       {"mesh " + quote(path("missing.step").string()) + " --size 0.2 -o " + quote(out.string()),
        "mesh " + quote(path("garbage.step").string()) + " --size 0.2 -o " + quote(out.string()),
        "mesh " + quote(path("empty.brep").string()) + " --size 0.2 -o " + quote(out.string()),
        "mesh " + quote(sample("bracket.json")) + " --size 0.2 -o " + quote(out.string()),
        "mesh " + quote(sample("l_bracket_holes.brep")) + " --size 0 -o " + quote(out.string()),
        "mesh " + quote(sample("l_bracket_holes.brep")) + " --size -1 -o " + quote(out.string()),
        "mesh " + quote(sample("l_bracket_holes.brep")) + " --size 1e-4 -o " + quote(out.string()),
        "mesh " + quote(sample("l_bracket_holes.brep")) + " --size 0.2 -o " + quote(path("no/such/out.msh").string())}) {
    SCOPED_TRACE(args);
    Result r = medmesh(args);
    EXPECT_EQ(r.code, 3) << r.err;
    expect_one_error_line(r);
    EXPECT_TRUE(fs::is_empty(dir_ / "work") || !fs::exists(out)) << "a file was left";
    EXPECT_FALSE(fs::exists(out));
  }
}

// An interrupted run (a scheduler's SIGTERM, Ctrl-C) leaves no temporary file: the kernels' and
// the solid's BREP files are in the process's own temporary folder, which the signal handler
// removes, and the output is not written. The run is stopped (SIGSTOP) as soon as its folder
// exists, so that the SIGTERM finds it mid-decomposition.
TEST_F(CliMesh, TerminatedRunLeavesNoTemporaryFile) {
  const fs::path tmp = dir_ / "tmp";
  fs::create_directories(tmp);
  const fs::path out = path("out.msh");
  const pid_t p = ::fork();
  ASSERT_GE(p, 0);
  if (p == 0) {
    ::setenv("TMPDIR", tmp.c_str(), 1);
    const std::string input = sample("ribbed_plate.brep");
    ::execl(kExe.c_str(), kExe.c_str(), "mesh", input.c_str(), "--size", "0.5", "-o", out.c_str(), "--quiet",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  auto own_folders = [&] {
    std::vector<fs::path> found;
    for (const auto& e : fs::directory_iterator(tmp))
      if (e.path().filename().string().rfind("medmesh-" + std::to_string(p) + "-", 0) == 0) found.push_back(e.path());
    return found;
  };
  bool stopped = false;
  for (int k = 0; k < 30000 && !stopped; ++k) {  // up to 60 s
    if (!own_folders().empty()) {
      ::kill(p, SIGSTOP);
      stopped = true;
      break;
    }
    int status = 0;
    if (::waitpid(p, &status, WNOHANG) == p) break;  // ended before making its folder
    ::usleep(2000);
  }
  ASSERT_TRUE(stopped) << "the run made no temporary folder";
  const std::vector<fs::path> folders = own_folders();
  ASSERT_EQ(folders.size(), 1u);
  ::kill(p, SIGTERM);
  ::kill(p, SIGCONT);
  int status = 0;
  ASSERT_EQ(::waitpid(p, &status, 0), p);
  if (WIFEXITED(status)) GTEST_SKIP() << "the run ended (exit " << WEXITSTATUS(status) << ") before the signal";
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_FALSE(fs::exists(folders[0])) << folders[0];
  EXPECT_TRUE(fs::is_empty(tmp)) << "a temporary file was left in " << tmp;
  EXPECT_TRUE(fs::is_empty(dir_ / "work")) << "an output was left";
}

TEST_F(CliMesh, UsageErrorsAndHelp) {
  const std::string in = quote(sample("l_bracket_holes.brep")), out = quote(path("o.msh").string());
  for (const std::string& args : {"mesh " + in + " --size 0.2 -o " + quote(path("o.stl").string()),
                                  "mesh " + in + " --size 0.2 -o " + out + " --scheme hex",
                                  "mesh " + in + " --size 0.2 -o " + out + " --vtu " + quote(path("o.msh2").string()),
                                  "mesh " + in + " -o " + out,
                                  "mesh " + in + " --size 0.2 -o " + out + " --per-circle 2",
                                  "mesh " + in + " --size 0.2 -o " + out + " --volume-tolerance -0.1"}) {
    SCOPED_TRACE(args);
    Result r = medmesh(args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_FALSE(fs::exists(path("o.msh")));
  }
  Result h = medmesh("mesh --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("--layers"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("--scheme"), std::string::npos) << h.out;
}

TEST_F(CliMesh, NonSweepableSolidGoesToTets) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const fs::path make = dir_ / "make.py";
  spit(make, kMakeSolids);
  ASSERT_EQ(python(quote(make.string()) + " " + quote(dir_.string())).code, 0);
  const fs::path out = path("s.msh"), rep = path("s.json");
  Result r = medmesh("mesh " + quote((dir_ / "sphere.step").string()) + " --size 0.3 -o " + quote(out.string()) +
                     " --report " + quote(rep.string()));
  EXPECT_NE(r.err.find("not sweepable"), std::string::npos) << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  const json report = json::parse(slurp(rep));
  EXPECT_EQ(report.at("solids")[0].at("scheme"), "tet");
  EXPECT_DOUBLE_EQ(report.at("volume").at("hex_share").get<double>(), 0.0);
  EXPECT_GT(report.at("quality").at("tetra").at("min_scaled_jacobian").get<double>(), 0.0);
  EXPECT_TRUE(report.at("quality").at("tetra").contains("min_dihedral_degrees"));
}

// A plate 60 x 40 x 10 with two countersunk holes (cylinder r 3, cone to r 6 at the top), its
// circles meshed at 8 per circle: the plate's rim round each countersink is an octagon of chords,
// whose 45-degree turns are no corners of the faces. One closed cut per hole, as at finer meshes
// (16 straight cuts before, and no kernel a sweep: 0% hex), and the plate swept.
const char* kMakeCountersunkPlate = R"PY(
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
occ = gmsh.model.occ
p = occ.addBox(0, 0, 0, 60, 40, 10)
tools = []
for cx in (18, 42):
    tools.append((3, occ.addCylinder(cx, 20, -1, 0, 0, 12, 3)))
    tools.append((3, occ.addCone(cx, 20, 7, 0, 0, 4, 3, 7)))
occ.cut([(3, p)], tools)
occ.synchronize()
gmsh.write(sys.argv[1] + "/countersunk.step")
gmsh.finalize()
)PY";

TEST_F(CliMesh, CountersunkHolesMeshedAtEightPerCircleGetOneCutEach) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const fs::path make = dir_ / "cs.py";
  spit(make, kMakeCountersunkPlate);
  ASSERT_EQ(python(quote(make.string()) + " " + quote(dir_.string())).code, 0);
  const fs::path out = path("cs.msh"), rep = path("cs.json");
  Result r = medmesh("mesh " + quote((dir_ / "countersunk.step").string()) + " --size 2.912 --per-circle 8 -o " +
                     quote(out.string()) + " --report " + quote(rep.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const json solid = json::parse(slurp(rep)).at("solids")[0];
  int thin = 0;
  for (const json& g : solid.at("decomposition").at("regions"))
    if (g.at("thin").get<bool>()) {
      ++thin;
      EXPECT_EQ(g.at("cuts").get<int>(), 2) << g.dump();
    }
  EXPECT_EQ(thin, 1);
  EXPECT_GT(solid.at("hex_share").get<double>(), 0.6);
  EXPECT_LE(std::fabs(solid.at("volume_relative_error").get<double>()), 0.005);
}

// A block 2.2 x 2.2 x 1 with a spherical dent: its top and bottom pass the cheap bound for a thin
// region, so the medial surface is computed, but its sheet is not thin and the block stays whole.
// Its tets, meshed on another thread meanwhile (seconds.tets_waited in the report), are those of
// --scheme tet byte for byte.
const char* kMakeDentedBlock = R"PY(
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
occ = gmsh.model.occ
b = occ.addBox(0, 0, 0, 2.2, 2.2, 1)
s = occ.addSphere(1.1, 1.1, 1.3, 0.6)
occ.cut([(3, b)], [(3, s)])
occ.synchronize()
gmsh.write(sys.argv[1] + "/dented_block.step")
gmsh.finalize()
)PY";

TEST_F(CliMesh, SolidLeftWholeByTheMedialSurfaceGetsTheTetsOfSchemeTet) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  Result r = mesh_generated(kMakeDentedBlock, "", "dented_block.step", "0.15", "auto");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("no thin extruded region to cut out"), std::string::npos) << r.err;
  const json solid = json::parse(slurp(path("auto.json"))).at("solids")[0];
  EXPECT_EQ(solid.at("scheme"), "tet");
  EXPECT_TRUE(solid.at("seconds").contains("medial"));
  EXPECT_TRUE(solid.at("seconds").contains("tets_waited"));
  const fs::path tet = path("tet.msh");
  r = medmesh("mesh " + quote((dir_ / "dented_block.step").string()) + " --size 0.15 --scheme tet -o " + quote(tet.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string a = slurp(path("auto.msh")), b = slurp(tet);
  EXPECT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == b) << "the tets differ from --scheme tet's";
}

// --per-circle and --volume-tolerance size the tets' curved faces: more elements per circle, more
// tets and a smaller volume error; with the volume budget alone (a high cap) the error of a sphere
// stays within the tolerance asked for.
TEST_F(CliMesh, CurvedFaceSizingOptionsChangeTheTets) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const fs::path make = dir_ / "make.py";
  spit(make, kMakeSolids);
  ASSERT_EQ(python(quote(make.string()) + " " + quote(dir_.string())).code, 0);
  auto run = [&](const std::string& opts) {
    const fs::path out = path("s.msh"), rep = path("s.json");
    Result r = medmesh("mesh " + quote((dir_ / "sphere.step").string()) + " --size 0.5 -q -o " + quote(out.string()) +
                       " --report " + quote(rep.string()) + " " + opts);
    EXPECT_EQ(r.code, 0) << opts << ": " << r.err;
    const json report = json::parse(slurp(rep));
    EXPECT_TRUE(report.at("curved_faces").contains("per_circle")) << opts;
    return std::pair<long, double>{report.at("cells").at("tetra").get<long>(),
                                   std::fabs(report.at("solids")[0].at("volume_relative_error").get<double>())};
  };
  const auto [n12, e12] = run("--per-circle 12 --volume-tolerance 0");
  const auto [n40, e40] = run("--per-circle 40 --volume-tolerance 0");
  EXPECT_GT(n40, n12);
  EXPECT_LT(e40, e12);
  const auto [n2, e2] = run("--per-circle 200 --volume-tolerance 0.002");
  const auto [n05, e05] = run("--per-circle 200 --volume-tolerance 0.0005");
  const json last = json::parse(slurp(path("s.json")));
  EXPECT_EQ(last.at("curved_faces").at("per_circle").get<double>(), 200);
  EXPECT_EQ(last.at("curved_faces").at("volume_tolerance").get<double>(), 0.0005);
  EXPECT_LE(e2, 0.002);
  EXPECT_LE(e05, 0.0005);
  EXPECT_GT(n05, n2);
}

// Revolved cups of outer radius 30, height 50, wall and bottom 1 (found by a robustness sweep):
// argv[2] is the wall's taper (outward over the height). A cylindrical wall (taper 0) is a region
// between coaxial cylinders: cut off the bottom one radius above it and swept. A tapered wall
// (cones) is not cut and gets tets, and a thin curved wall in tets loses about the share of its
// volume that a solid of its radius would at 26 elements per circle: the part came out 0.6-0.7%
// short (the cylindrical cup at size 8.2 was 0.72% short while its wall was tets). The kernel
// mesher measures the volume of the tets it made and meshes their faces again with more elements
// per circle: within 0.5%.
const char* kMakeCup = R"PY(
import sys, math, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
occ = gmsh.model.occ
k = float(sys.argv[2])
pts = [(0, 0), (30, 0), (30 + 50 * k, 50), (29 + 50 * k, 50), (29 + k, 1), (0, 1)]
p = [occ.addPoint(x, 0, z) for x, z in pts]
s = occ.addPlaneSurface([occ.addCurveLoop([occ.addLine(p[i], p[(i + 1) % 6]) for i in range(6)])])
occ.revolve([(2, s)], 0, 0, 0, 0, 0, 1, 2 * math.pi)
occ.synchronize()
gmsh.write(sys.argv[1] + "/thin_cup.step")
gmsh.finalize()
)PY";

TEST_F(CliMesh, ThinCurvedWallKeepsTheVolume) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const Result r = mesh_generated(kMakeCup, "0.02", "thin_cup.step", "8.2", "cup");
  const fs::path rep = path("cup.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("meshing the tet kernels' faces again with 52 elements per circle"), std::string::npos) << r.err;
  const json report = json::parse(slurp(rep));
  EXPECT_LE(std::fabs(report.at("solids")[0].at("volume_relative_error").get<double>()), 0.005);
  EXPECT_GT(report.at("volume").at("hex_share").get<double>(), 0.0);
}

// The cylindrical cup: its wall is a region between coaxial cylinders, cut across the axis one
// radius above the bottom's inner face (the junction) and left whole at its rim (an end); the
// wall and the bottom are swept. The ring where they meet is cut by a section at the bottom's inner
// face (its cap there lies on that face: the section's piece over it is boundary), and both its
// pieces are swept: all hex. It was 21.4% hex (the bottom only; the wall in tets after the volume
// retry), then 96.9% (the ring in tets).
TEST_F(CliMesh, CoaxialWallIsCutAndSwept) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const Result r = mesh_generated(kMakeCup, "0", "thin_cup.step", "8.2", "cup");
  const fs::path rep = path("cup.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json report = json::parse(slurp(rep));
  const json& solid = report.at("solids")[0];
  expect_valid_hexes(solid);
  int coaxial = 0;
  for (const json& reg : solid.at("decomposition").at("regions"))
    if (reg.value("coaxial", false)) {
      ++coaxial;
      EXPECT_EQ(reg.at("cuts").get<int>(), 1);          // at the bottom
      EXPECT_EQ(reg.at("end_edges").get<int>(), 1);     // not at the rim
      EXPECT_NEAR(reg.at("thickness").get<double>(), 1.0, 1e-6);
    }
  EXPECT_EQ(coaxial, 1);
  EXPECT_GT(report.at("volume").at("hex_share").get<double>(), 0.999);
  for (const json& k : solid.at("kernels")) EXPECT_EQ(k.at("scheme").get<std::string>(), "sweep") << k.dump();
  EXPECT_GE(solid.at("kernels").size(), 3u);
  // The medial surface's step: twice the wall (2), under half the size (4.1) and above 1% of the
  // diagonal (0.985); --sample-step wins.
  EXPECT_DOUBLE_EQ(solid.at("decomposition").at("sample_step").get<double>(), 2.0);
  const Result fine = medmesh("mesh " + quote((dir_ / "thin_cup.step").string()) + " --size 8.2 --sample-step 3 -o " +
                              quote(path("fine.msh").string()) + " --report " + quote(path("fine.json").string()));
  ASSERT_EQ(fine.code, 0) << fine.err;
  const json fine_report = json::parse(slurp(path("fine.json")));
  EXPECT_DOUBLE_EQ(fine_report.at("solids")[0].at("decomposition").at("sample_step").get<double>(), 3.0);
  EXPECT_GT(fine_report.at("volume").at("hex_share").get<double>(), 0.999);
}

// A plate 180 x 120 and 0.65 thick (0.3% of its diagonal) with a boss and a hole, at diag / 15. At
// half the size (7.2) the medial surface's samples are 2.8 thicknesses apart across the plate, whose
// sheet is then lost (all tets); its step is at most twice the thinnest candidate wall, so it stays
// at the default 1% of the diagonal and the plate is swept.
const char* kMakeVeryThinPlate = R"PY(
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
o = gmsh.model.occ
p = o.addBox(0, 0, 0, 180, 120, 0.65)
b = o.addCylinder(60, 60, 0.65, 0, 0, 10, 10)
u = o.fuse([(3, p)], [(3, b)])[0]
h = o.addCylinder(130, 60, -1, 0, 0, 3, 12)
o.cut(u, [(3, h)])
o.synchronize()
gmsh.write(sys.argv[1] + "/very_thin_plate.step")
gmsh.finalize()
)PY";

TEST_F(CliMesh, VeryThinPlateKeepsItsSheetAtACoarseSize) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const double diag = std::sqrt(180.0 * 180 + 120.0 * 120 + 10.65 * 10.65);
  const Result r = mesh_generated(kMakeVeryThinPlate, "", "very_thin_plate.step", std::to_string(diag / 15), "thin");
  ASSERT_EQ(r.code, 0) << r.err;
  const json report = json::parse(slurp(path("thin.json")));
  const json& solid = report.at("solids")[0];
  EXPECT_NEAR(solid.at("decomposition").at("sample_step").get<double>(), 0.01 * diag, 1e-6 * diag);
  EXPECT_GE(solid.at("decomposition").at("thin_regions").get<int>(), 1);
  EXPECT_GT(report.at("volume").at("hex_share").get<double>(), 0.15);
  expect_valid_hexes(solid);
}

// A hollow boss (a tube of radii 5 and 6, 15 tall) on a 40 x 40 x 2 plate, at diag / 25. The tube's
// thin annular section took about 100 intervals per circle when its chord budget added the two
// circles' errors; the plate's hole round the boss then had 92 against 88 on its outer sides and
// its quad mesh an inverted quad: the plate went to tets (18.8% hex). Outer chords cut area off,
// inner ones add it back: the error is at most the larger of the two, and each of the two groups of
// arcs may have the whole budget. The parts are then all swept.
const char* kMakeHollowBoss = R"PY(
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
o = gmsh.model.occ
p = o.addBox(-20, -20, 0, 40, 40, 2)
t = o.addCylinder(0, 0, 2, 0, 0, 15, 6)
u = o.fuse([(3, p)], [(3, t)])[0]
h = o.addCylinder(0, 0, -1, 0, 0, 30, 5)
o.cut(u, [(3, h)])
o.synchronize()
gmsh.write(sys.argv[1] + "/hollow_boss.step")
gmsh.finalize()
)PY";

TEST_F(CliMesh, HollowBossOnAPlateIsSwept) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const Result r = mesh_generated(kMakeHollowBoss, "", "hollow_boss.step", "2.3627", "boss");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("the sweep failed"), std::string::npos) << r.err;
  const json report = json::parse(slurp(path("boss.json")));
  EXPECT_GT(report.at("volume").at("hex_share").get<double>(), 0.95);
  expect_valid_hexes(report.at("solids")[0]);
}

// An open box tray 60 x 40 x 20 with floor and walls 2 thick, at diag / 25 (2.99). The walls' feet
// cuts are one ring (merged coplanar cuts with a hole); the floor's rim is closed and its cap would
// lie on the floor, so a section across the walls at the floor's plane splits the walls from the
// floor's frame; the ring under the walls (the walls' feet and the frame 1 wide inside them) is a
// sweep from its split top, the frame's corner squares kept by the grading of their edge. 87.1% hex
// before (the ring under the walls in tets).
const char* kMakeTray = R"PY(
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
o = gmsh.model.occ
o.cut([(3, o.addBox(0, 0, 0, 60, 40, 20))], [(3, o.addBox(2, 2, 2, 56, 36, 20))])
o.synchronize()
gmsh.write(sys.argv[1] + "/tray.step")
gmsh.finalize()
)PY";

TEST_F(CliMesh, OpenBoxTrayIsAllHex) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const Result r = mesh_generated(kMakeTray, "", "tray.step", "2.9933", "tray");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  const json report = json::parse(slurp(path("tray.json")));
  EXPECT_GT(report.at("volume").at("hex_share").get<double>(), 0.999);
  expect_valid_hexes(report.at("solids")[0]);
  EXPECT_FALSE(report.at("quality").contains("tetra"));
}

// A shaft of radius 12 and length 120 with a keyway 5 wide and 5 deep from z = 20 to 60 is no sweep
// as a whole (its side is split along the axis), but every face is across the axis or contains
// it. Cut at the heights of the keyway's ends, it is three sweeps: all hex. It was all tets.
const char* kMakeKeyedShaft = R"PY(
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
o = gmsh.model.occ
o.cut([(3, o.addCylinder(0, 0, 0, 0, 0, 120, 12))], [(3, o.addBox(-2.5, 9, 20, 5, 5, 40))])
o.synchronize()
gmsh.write(sys.argv[1] + "/keyed_shaft.step")
gmsh.finalize()
)PY";

TEST_F(CliMesh, ShaftWithAKeywayIsCutAtItsLevels) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const Result r = mesh_generated(kMakeKeyedShaft, "", "keyed_shaft.step", "4.9", "shaft");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  const json report = json::parse(slurp(path("shaft.json")));
  const json& solid = report.at("solids")[0];
  EXPECT_EQ(solid.at("seams").at("sections").get<int>(), 2) << solid.dump();
  EXPECT_EQ(solid.at("seams").at("kernels").get<int>(), 3);
  EXPECT_GT(report.at("volume").at("hex_share").get<double>(), 0.999);
  expect_valid_hexes(solid);
}

// A box with a boss, fragmented into two volumes that share the disc (BREP keeps the shared face;
// Gmsh's STEP export writes each volume with its own faces).
const char* kMakeFragmented = R"PY(
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
occ = gmsh.model.occ
b = occ.addBox(0, 0, 0, 4, 3, 1)
c = occ.addCylinder(2, 1.5, 1, 0, 0, 1, 0.6)
occ.fragment([(3, b)], [(3, c)])
occ.synchronize()
gmsh.write(sys.argv[1] + "/boss_kernels.brep")
gmsh.finalize()
)PY";

// Node positions of a mesh file that are repeated (a non-conformal assembly repeats the nodes of
// shared faces), and the number of points.
const char* kDuplicates = R"PY(
import sys, meshio, numpy as np
m = meshio.read(sys.argv[1])
used = np.unique(np.concatenate([c.data.ravel() for c in m.cells]))
p = np.round(m.points[used] / 1e-9).astype(np.int64)
print(len(used) - len(np.unique(p, axis=0)), len(used))
)PY";

TEST_F(CliMesh, SolidsSharingFacesAreMeshedConformally) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const fs::path make = dir_ / "make_fragmented.py", dups = dir_ / "dups.py", script = dir_ / "read_back.py";
  spit(make, kMakeFragmented);
  spit(dups, kDuplicates);
  spit(script, kReadBack);
  ASSERT_EQ(python(quote(make.string()) + " " + quote(dir_.string())).code, 0);
  const fs::path out = path("k.msh"), rep = path("k.json");
  Result r = medmesh("mesh " + quote((dir_ / "boss_kernels.brep").string()) + " --size 0.25 -o " + quote(out.string()) +
                     " --report " + quote(rep.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("share faces"), std::string::npos) << r.err;
  const json report = json::parse(slurp(rep));
  const json& kernels = report.at("solids").at(0).at("kernels");
  ASSERT_EQ(kernels.size(), 2u);
  std::set<std::string> schemes;
  for (const json& k : kernels) {
    schemes.insert(k.at("scheme").get<std::string>());
    EXPECT_GT(k.at("cells").get<int>(), 0);
  }
  EXPECT_TRUE(schemes.count("sweep")) << report.dump();  // the boss
  EXPECT_GT(report.at("volume").at("hex_share").get<double>(), 0.0);
  EXPECT_LT(std::fabs(report.at("volume").at("relative_error").get<double>()), 0.005);
  EXPECT_TRUE(report.at("conformity").at("conforming").get<bool>());
  Result d = python(quote(dups.string()) + " " + quote(out.string()));
  ASSERT_EQ(d.code, 0) << d.err;
  std::istringstream words(d.out);
  std::size_t repeated = 1, points = 0;
  words >> repeated >> points;
  EXPECT_EQ(repeated, 0u) << d.out;
  EXPECT_EQ(points, report.at("nodes").get<std::size_t>());
  Result py = python(quote(script.string()) + " " + quote(out.string()) + " msh");
  ASSERT_EQ(py.code, 0) << py.out << py.err;
}

}  // namespace

namespace {

// A base plate 6 x 4 x 0.5 with an upright plate 0.4 x 2 x 2.5 standing on it, shorter than the base
// in both directions (not one extrusion), written as STEP.
const char* kMakeShortT = R"PY(
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
occ = gmsh.model.occ
b = occ.addBox(0, 0, 0, 6, 4, 0.5)
occ.fuse([(3, b)], [(3, occ.addBox(2.8, 1, 0.5, 0.4, 2, 2.5))])
occ.synchronize()
gmsh.write(sys.argv[1])
gmsh.finalize()
)PY";

// Reads a STEP file with Gmsh; prints the number of volumes, then each volume's name on its own line.
const char* kStepNames = R"PY(
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.model.occ.importShapes(sys.argv[1])
gmsh.model.occ.synchronize()
vols = gmsh.model.getEntities(3)
print(len(vols))
for d, t in vols:
    print(gmsh.model.getEntityName(d, t))
gmsh.finalize()
)PY";

TEST_F(CliMesh, MainJobCutsAPartIntoKernelsAndMeshesThemConformally) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const fs::path make = dir_ / "make_t.py", names = dir_ / "names.py", script = dir_ / "read_back.py";
  spit(make, kMakeShortT);
  spit(names, kStepNames);
  spit(script, kReadBack);
  const fs::path part = dir_ / "t_short.step";
  ASSERT_EQ(python(quote(make.string()) + " " + quote(part.string())).code, 0);
  const fs::path out = path("t.msh"), rep = path("t.json"), kernels = path("t-kernels.step");
  Result r = medmesh("mesh " + quote(part.string()) + " --size 0.125 -o " + quote(out.string()) + " --report " +
                     quote(rep.string()) + " --kernels " + quote(kernels.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("medial surface"), std::string::npos) << r.err;  // progress names the stages
  const json report = json::parse(slurp(rep));
  const json& solid = report.at("solids").at(0);
  EXPECT_EQ(solid.at("scheme"), "kernels");
  const json& ks = solid.at("kernels");
  ASSERT_GE(ks.size(), 3u) << solid.dump();
  std::size_t hex_kernels = 0;
  for (const json& k : ks) {
    EXPECT_GT(k.at("cells").get<int>(), 0);
    hex_kernels += k.at("scheme") == "sweep" || k.at("scheme") == "mapped";
  }
  EXPECT_GE(hex_kernels, 3u);
  // All hex: the plates are isolated and swept, the junction capped where the upright meets the
  // base and both pieces swept; conformal, volume kept.
  EXPECT_NEAR(report.at("volume").at("hex_share").get<double>(), 1.0, 1e-9) << solid.dump();
  EXPECT_LT(std::fabs(report.at("volume").at("relative_error").get<double>()), 0.005);
  EXPECT_TRUE(report.at("conformity").at("conforming").get<bool>());
  EXPECT_GT(report.at("quality").at("hexahedron").at("min_scaled_jacobian").get<double>(), 0.2);
  EXPECT_FALSE(report.at("quality").contains("tetra"));
  Result py = python(quote(script.string()) + " " + quote(out.string()) + " msh");
  ASSERT_EQ(py.code, 0) << py.out << py.err;
  // The kernels' STEP: one named solid per kernel.
  Result n = python(quote(names.string()) + " " + quote(kernels.string()));
  ASSERT_EQ(n.code, 0) << n.err;
  std::istringstream lines(n.out);
  std::size_t count = 0;
  lines >> count;
  EXPECT_EQ(count, ks.size()) << n.out;
  EXPECT_NE(n.out.find("(sweep)"), std::string::npos) << n.out;
  // --kernels must name a STEP file.
  Result bad = medmesh("mesh " + quote(fs::path(MEDMESH_SOURCE_DIR "/samples/l_bracket_holes.brep").string()) +
                       " --size 0.5 -o " + quote(path("x.msh").string()) + " --kernels " + quote(path("x.txt").string()));
  EXPECT_EQ(bad.code, 2) << bad.err;  // not a .step name: usage
  EXPECT_FALSE(fs::exists(path("x.msh")));
}

// A file of two solids with --kernels: a block meshed whole and a plate with a boss cut into
// kernels; the STEP file holds the kernels of both, each name starting with its solid, their
// volumes summing to the two solids'.
const char* kMakeBlockAndBossPlate = R"PY(
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.model.occ.addBox(0, 0, 0, 1, 1, 1)
p = gmsh.model.occ.addBox(3, 0, 0, 8, 6, 0.5)
b = gmsh.model.occ.addBox(6, 2, 0.5, 2, 2, 1.5)
gmsh.model.occ.fuse([(3, p)], [(3, b)])
gmsh.model.occ.synchronize()
gmsh.write(sys.argv[1])
gmsh.finalize()
)PY";

TEST_F(CliMesh, KernelsOfAFileOfTwoSolidsAreAllWritten) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const fs::path make = dir_ / "make_two.py", two = dir_ / "two.step";
  spit(make, kMakeBlockAndBossPlate);
  ASSERT_EQ(python(quote(make.string()) + " " + quote(two.string())).code, 0);
  const fs::path out = path("two.msh"), kernels = path("two-kernels.step");
  Result r = medmesh("mesh " + quote(two.string()) + " --size 0.25 -o " + quote(out.string()) + " --kernels " +
                     quote(kernels.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  std::map<std::string, int> per_solid;
  double sum = 0;
  std::string listing;
  for (const auto& [v, full] : step_volumes(kernels)) {
    sum += v;
    const std::string name = full.substr(full.rfind('/') + 1);
    listing += name + "\n";
    ASSERT_EQ(name.rfind("solid ", 0), 0u) << name;  // "solid <tag> kernel <k> (<scheme>)"
    ++per_solid[name.substr(0, name.find(" kernel"))];
  }
  ASSERT_EQ(per_solid.size(), 2u) << listing;
  EXPECT_EQ(per_solid["solid 1"], 1) << listing;  // the block: one kernel, meshed whole
  EXPECT_GE(per_solid["solid 2"], 2) << listing;  // the plate with its boss: cut
  EXPECT_NEAR(sum, 1 + 8 * 6 * 0.5 + 2 * 2 * 1.5, 1e-6 * 30) << listing;
}

}  // namespace
