// End-to-end tests of `medmesh quad` and `medmesh subdivide`: every output format read back
// independently (meshio and Gmsh under /usr/bin/python3), reports, and bad input.
#include "support/cli_fixture.hpp"

namespace {

using namespace medmesh::testing::cli;
namespace fs = std::filesystem;
using nlohmann::json;

// The shared fixture (a fresh folder per test), with `medmesh` as the program run by default.
class CliQuad : public Cli {
 protected:
  Result medmesh(const std::string& args) { return Cli::run(args); }
  Result run(const std::string& program, const std::string& args) { return run_program(program, args); }
};

// Reads a mesh with meshio (and .msh also with Gmsh) and prints "ok <quads> <groups>" or fails.
const char* kReadBack = R"PY(
import sys, meshio, numpy as np
path, fmt = sys.argv[1], sys.argv[2]
m = meshio.read(path)
quads = sum(len(c.data) for c in m.cells if c.type == "quad")
others = [c.type for c in m.cells if c.type not in ("quad", "line")]
assert not others, others
assert quads > 0
q = m.cells_dict["quad"]
p = m.points[:, :2]
a = p[q]
area = 0.5 * np.sum(a[:, :, 0] * np.roll(a[:, :, 1], -1, 1) - np.roll(a[:, :, 0], -1, 1) * a[:, :, 1], 1)
assert (area > 0).all(), "a quad is inverted or clockwise"
groups = 0
if fmt == "vtu":
    assert "kernel" in m.cell_data and "scaled_jacobian" in m.cell_data, list(m.cell_data)
    assert min(np.concatenate(m.cell_data["scaled_jacobian"])) > 0
if fmt == "msh":
    import gmsh
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.open(path)
    tagged = 0
    for dim, tag in gmsh.model.getPhysicalGroups():
        groups += 1
        for e in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
            types, tags, _ = gmsh.model.mesh.getElements(dim, e)
            tagged += sum(len(t) for t in tags)
    total = sum(len(t) for dim in (1, 2) for t in gmsh.model.mesh.getElements(dim)[1])
    assert tagged == total, (tagged, total)
    gmsh.finalize()
print("ok", quads, groups, round(float(area.sum()), 9))
)PY";

TEST_F(CliQuad, EveryFormatOfEverySampleIsReadBackIndependently) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const fs::path script = dir_ / "read_back.py";
  spit(script, kReadBack);
  for (const char* name : {"bracket", "plate_holes", "slot"})
    for (const char* fmt : {"msh", "vtu", "inp"}) {
      SCOPED_TRACE(std::string(name) + "." + fmt);
      const fs::path out = dir_ / (std::string(name) + "." + fmt), rep = dir_ / (std::string(name) + "-report.json");
      Result r = medmesh("quad " + quote(sample(std::string(name) + ".json")) + " --size 0.3 -o " + quote(out.string()) +
                         " --report " + quote(rep.string()) + " -q");
      ASSERT_EQ(r.code, 0) << r.err;
      EXPECT_TRUE(r.err.empty()) << r.err;
      const json report = json::parse(slurp(rep));
      Result py = run(kPython, quote(script.string()) + " " + quote(out.string()) + " " + fmt);
      ASSERT_EQ(py.code, 0) << py.out << py.err;
      std::istringstream words(py.out);
      std::string ok;
      std::size_t quads = 0, groups = 0;
      words >> ok >> quads >> groups;
      EXPECT_EQ(ok, "ok");
      EXPECT_EQ(quads, report.at("elements").at("quads").get<std::size_t>());
      if (std::string(fmt) == "msh") {  // a group per kernel and per boundary CAD edge
        EXPECT_GE(groups, report.at("kernels").at("count").get<std::size_t>() + 4);
      }
      for (const char* key : {"read", "medial", "subdivide", "intervals", "kernels", "smoothing", "write", "total"})
        EXPECT_TRUE(report.at("seconds").contains(key)) << key;
      EXPECT_GT(report.at("quality").at("scaled_jacobian").at("min").get<double>(), 0.3);
      // The samples have no corner under 20 degrees: the goal is 0.3, and it is met.
      EXPECT_GE(report.at("quality").at("sharpest_corner_degrees").get<double>(), 20.0);
      EXPECT_DOUBLE_EQ(report.at("quality").at("goal_min_scaled_jacobian").get<double>(), 0.3);
      EXPECT_TRUE(report.at("quality").at("goal_met").get<bool>());
    }
}

TEST_F(CliQuad, MshVersion22IsReadByGmsh) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const fs::path script = dir_ / "read_back.py", out = dir_ / "slot.msh";
  spit(script, kReadBack);
  Result r = medmesh("quad " + quote(sample("slot.json")) + " --size 0.2 --msh-version 2.2 -o " + quote(out.string()) + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(out).find("$MeshFormat\n2.2"), 0u);
  Result py = run(kPython, quote(script.string()) + " " + quote(out.string()) + " msh");
  EXPECT_EQ(py.code, 0) << py.out << py.err;
}

TEST_F(CliQuad, GradingAndSvg) {
  const fs::path out = dir_ / "b.vtu", svg = dir_ / "b.svg";
  Result r = medmesh("quad " + quote(sample("bracket.json")) + " --size 0.5 --grading -o " + quote(out.string()) +
                     " --svg " + quote(svg.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("quads in"), std::string::npos) << r.err;
  EXPECT_NE(slurp(svg).find("</svg>"), std::string::npos);
}

TEST_F(CliQuad, BadSizesAreBadInputAndLeaveNoFile) {
  const fs::path out = dir_ / "x.msh";
  for (const char* size : {"0", "-1", "1e-9"}) {
    Result r = medmesh("quad " + quote(sample("bracket.json")) + " --size " + size + " -o " + quote(out.string()));
    EXPECT_EQ(r.code, 3) << size << ": " << r.err;
    expect_one_error_line(r);
    EXPECT_FALSE(fs::exists(out));
  }
  Result r = medmesh("quad " + quote(sample("bracket.json")) + " --size 1e-9 -o " + quote(out.string()));
  EXPECT_NE(r.err.find("20 million"), std::string::npos) << r.err;
}

TEST_F(CliQuad, UsageErrors) {
  EXPECT_EQ(medmesh("quad " + quote(sample("bracket.json")) + " -o x.msh").code, 2);  // no --size
  EXPECT_EQ(medmesh("quad " + quote(sample("bracket.json")) + " --size 1 -o x.stl").code, 2);
  EXPECT_EQ(medmesh("quad " + quote(sample("bracket.json")) + " --size 1 -o x.msh --msh-version 3").code, 2);
}

TEST_F(CliQuad, MissingInputIsBadInput) {
  Result r = medmesh("quad " + quote((dir_ / "none.json").string()) + " --size 1 -o " + quote((dir_ / "x.msh").string()));
  EXPECT_EQ(r.code, 3);
  expect_one_error_line(r);
}

TEST_F(CliQuad, SubdivideWritesKernelsThatTileTheFace) {
  const fs::path out = dir_ / "k.json", svg = dir_ / "k.svg";
  Result r = medmesh("subdivide " + quote(sample("plate_holes.json")) + " -o " + quote(out.string()) + " --svg " +
                     quote(svg.string()) + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const json k = json::parse(slurp(out));
  EXPECT_EQ(k.at("format"), "medmesh-kernels");
  double sum = 0;
  for (const auto& kernel : k.at("kernels")) {
    sum += kernel.at("area").get<double>();
    const auto n = kernel.at("sides").size();
    EXPECT_GE(n, 3u);
    EXPECT_LE(n, 6u);
    for (const auto& side : kernel.at("sides"))  // every piece names its CAD edge or the kernel across
      for (const auto& piece : side.at("pieces")) {
        if (piece.at("kind") == "boundary") {
          EXPECT_TRUE(piece.contains("edge"));
        } else {
          EXPECT_GE(piece.at("neighbour").get<int>(), 0);
          EXPECT_NE(piece.at("neighbour").get<int>(), kernel.at("id").get<int>());
        }
      }
  }
  EXPECT_NEAR(sum, k.at("face_area").get<double>(), 1e-9 * sum);
  EXPECT_NE(slurp(svg).find("</svg>"), std::string::npos);
}

TEST_F(CliQuad, CadFaceIsMeshed) {
  const fs::path part = fs::path(MEDMESH_SHARED_DIR) / "models" / "i14o_s7.step";
  if (!fs::exists(part)) GTEST_SKIP() << part << " is missing";
  const fs::path out = dir_ / "face.inp";
  Result r = medmesh("quad " + quote(part.string()) + " --face 5 --size 2.5 -o " + quote(out.string()) + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string inp = slurp(out);
  EXPECT_NE(inp.find("*ELEMENT, TYPE=CPS4"), std::string::npos) << inp.substr(0, 400);
  EXPECT_NE(inp.find("ELSET=KERNEL_0"), std::string::npos);
  EXPECT_NE(inp.find("*NSET, NSET=EDGE_"), std::string::npos);
}

}  // namespace

namespace {
TEST_F(CliQuad, RingWithAStepIsMeshedAfterResubdividing) {
  // The ring of mapped kernels around the hole admits no interval assignment with the normal cut
  // at the step's reflex corner; the command subdivides again with a bisecting cut and meshes it.
  const fs::path part = fs::path(MEDMESH_SHARED_DIR) / "models" / "n11o_limit_cycle.step";
  if (!fs::exists(part)) GTEST_SKIP() << part << " is missing";
  const fs::path out = dir_ / "ring.msh", rep = dir_ / "ring.json";
  Result r = medmesh("quad " + quote(part.string()) + " --face 5 --size 0.47 -o " + quote(out.string()) + " --report " +
                     quote(rep.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("subdividing again"), std::string::npos) << r.err;
  const json report = json::parse(slurp(rep));
  EXPECT_GT(report.at("quality").at("scaled_jacobian").at("min").get<double>(), 0.3);
  EXPECT_EQ(report.at("quality").at("irregular_interior_nodes").get<int>(), 0);
}
}  // namespace
