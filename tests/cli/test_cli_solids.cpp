// End-to-end tests of `medmesh medial SOLID` and `medmesh inspect SOLID` (issue 4, item 6): exit
// codes 0/2/3, one-line errors, no partial output, the JSON fields with the exact figures of a
// box, the .vtu read back by meshio (Debian's /usr/bin/python3).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "support/cli_fixture.hpp"

namespace {

using namespace medmesh::testing::cli;
namespace fs = std::filesystem;
using nlohmann::json;

// ASCII STL of the box [0, lx] x [0, ly] x [0, lz], two outward triangles per side.
std::string box_stl(double lx, double ly, double lz, bool drop_one = false) {
  const double c[8][3] = {{0, 0, 0}, {lx, 0, 0}, {lx, ly, 0}, {0, ly, 0},
                          {0, 0, lz}, {lx, 0, lz}, {lx, ly, lz}, {0, ly, lz}};
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  std::ostringstream s;
  s.precision(17);
  s << "solid box\n";
  int n = 0;
  for (const auto& q : quads)
    for (int t = 0; t < 2; ++t) {
      if (drop_one && n++ == 0) continue;
      const int ids[3] = {q[0], q[t + 1], q[t + 2]};
      s << " facet normal 0 0 0\n  outer loop\n";
      for (int k : ids) s << "   vertex " << c[k][0] << " " << c[k][1] << " " << c[k][2] << "\n";
      s << "  endloop\n endfacet\n";
    }
  s << "endsolid box\n";
  return s.str();
}

class CliSolids : public Cli {
 protected:
  fs::path box(double lx = 4, double ly = 3, double lz = 1) {
    const fs::path p = dir_ / "box.stl";
    spit(p, box_stl(lx, ly, lz));
    return p;
  }
};

// A cube has no primary sheet (its flaps run to radius 0 at the edges): the summary's wall
// thickness is its side, as `inspect` reports it.
TEST_F(CliSolids, CubeWallThicknessIsItsSide) {
  const fs::path in = box(2, 2, 2);
  Result r = run("medial " + quote(in.string()) + " -o " + quote(path("cube.json").string()) + " --summary --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const json summary = json::parse(r.out);
  EXPECT_EQ(summary.at("primary_faces"), 0);
  EXPECT_NEAR(summary.at("min_wall_thickness").get<double>(), 2.0, 0.02);
  r = run("inspect " + quote(in.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("minimum wall thickness: 2"), std::string::npos) << r.out;
}

TEST_F(CliSolids, BoxStlGivesTheExactSheetInJsonAndVtu) {
  const fs::path in = box();
  const fs::path out = path("box.json"), vtu = path("box.vtu");
  Result r = run("medial " + quote(in.string()) + " -o " + quote(out.string()) + " --vtu " + quote(vtu.string()) +
                 " --summary --quiet --sample-step 0.1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const json summary = json::parse(r.out);
  EXPECT_EQ(summary.at("dimension"), 3);
  EXPECT_EQ(summary.at("solids"), 1);
  EXPECT_NEAR(summary.at("min_wall_thickness").get<double>(), 1.0, 0.01);
  EXPECT_GT(summary.at("boundary_samples").get<long>(), 0);

  const json doc = json::parse(slurp(out));
  EXPECT_EQ(doc.at("format"), "medmesh-medial");
  EXPECT_EQ(doc.at("dimension"), 3);
  EXPECT_EQ(doc.at("summary"), summary);
  EXPECT_EQ(doc.at("object").at("faces").size(), 6u);  // the STL's six planar patches
  const json& faces = doc.at("medial").at("faces");
  ASSERT_FALSE(faces.empty());
  // The sheet between the two largest faces: area (L - H)(W - H) = 6, radius H/2 = 0.5.
  double best = 0;
  const json* sheet = nullptr;
  for (const json& f : faces) {
    for (const char* k : {"id", "defining", "primary", "area", "min_radius", "max_radius", "edges", "points", "triangles"})
      ASSERT_TRUE(f.contains(k)) << k;
    for (const json& d : f.at("defining")) EXPECT_EQ(d.at("kind"), "face");
    for (const json& p : f.at("points")) ASSERT_EQ(p.size(), 4u);
    if (f.at("area").get<double>() > best) {
      best = f.at("area").get<double>();
      sheet = &f;
    }
  }
  ASSERT_NE(sheet, nullptr);
  EXPECT_TRUE(sheet->at("primary").get<bool>());
  EXPECT_NEAR(sheet->at("area").get<double>(), 6.0, 0.06);
  EXPECT_NEAR(sheet->at("min_radius").get<double>(), 0.5, 0.005);
  EXPECT_NEAR(sheet->at("max_radius").get<double>(), 0.5, 0.005);
  EXPECT_EQ(sheet->at("defining").size(), 2u);
  for (const json& e : doc.at("medial").at("edges"))
    for (const json& s : e.at("samples")) ASSERT_EQ(s.size(), 4u);

  // The .vtu in meshio: triangles with cell data medial_face and primary, point data radius.
  const fs::path script = dir_ / "read.py";
  spit(script, "import sys, meshio\n"
               "m = meshio.read(sys.argv[1])\n"
               "tri = sum(len(c.data) for c in m.cells if c.type == 'triangle')\n"
               "faces = set()\n"
               "for i, c in enumerate(m.cells):\n"
               "    if c.type == 'triangle': faces |= set(int(x) for x in m.cell_data['medial_face'][i])\n"
               "print(tri, len(faces), float(m.point_data['radius'].max()), 'primary' in m.cell_data)\n");
  Result py = run_program(kPython, quote(script.string()) + " " + quote(vtu.string()));
  ASSERT_EQ(py.code, 0) << py.err;
  std::istringstream s(py.out);
  std::size_t tri = 0, nfaces = 0;
  double rmax = 0;
  std::string has_primary;
  s >> tri >> nfaces >> rmax >> has_primary;
  std::size_t expected_tri = 0;
  for (const json& f : faces) expected_tri += f.at("triangles").size();
  EXPECT_EQ(tri, expected_tri);
  EXPECT_EQ(nfaces, faces.size());
  EXPECT_NEAR(rmax, 0.5, 0.005);
  EXPECT_EQ(has_primary, "True");
}

TEST_F(CliSolids, InspectReportsTheWallThickness) {
  const fs::path in = box(5, 4, 0.5);
  Result r = run("inspect " + quote(in.string()) + " --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("minimum wall thickness: "), std::string::npos) << r.out;
  const auto at = r.out.find("minimum wall thickness: ") + std::string("minimum wall thickness: ").size();
  EXPECT_NEAR(std::stod(r.out.substr(at)), 0.5, 0.005) << r.out;
  EXPECT_NE(r.out.find("thin regions"), std::string::npos);  // 0.25 / 5.8 < 0.1: the plate is thin
  EXPECT_EQ(r.out.find("thin regions (max radius / extent below the threshold): 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("constrictions: "), std::string::npos);
}

TEST_F(CliSolids, SeveralSolidsInOneFileAreHandledOneByOne) {
  const fs::path in = step("two.step", "gmsh.model.occ.addBox(0, 0, 0, 4, 3, 1)\n"
                                       "gmsh.model.occ.addBox(10, 0, 0, 2, 2, 0.5)\n");
  if (in.empty()) GTEST_SKIP() << "cannot write a STEP file with gmsh here";
  const fs::path out = path("two.json"), vtu = path("two.vtu");
  Result r = run("medial " + quote(in.string()) + " -o " + quote(out.string()) + " --vtu " + quote(vtu.string()) +
                 " --quiet --sample-step 0.1");
  ASSERT_EQ(r.code, 0) << r.err;
  const json doc = json::parse(slurp(out));
  ASSERT_EQ(doc.at("solids").size(), 2u);
  EXPECT_EQ(doc.at("summary").at("solids"), 2);
  std::set<int> ids;
  double walls[2];
  for (int i = 0; i < 2; ++i) {
    const json& s = doc.at("solids")[i];
    ids.insert(s.at("solid").at("id").get<int>());
    EXPECT_FALSE(s.at("medial").at("faces").empty());
    walls[i] = s.at("summary").at("min_wall_thickness").get<double>();
  }
  EXPECT_EQ(ids.size(), 2u);
  EXPECT_NEAR(std::min(walls[0], walls[1]), 0.5, 0.005);
  EXPECT_NEAR(std::max(walls[0], walls[1]), 1.0, 0.01);
  Result py = run_program(kPython, "-c " + quote("import sys, meshio; m = meshio.read(sys.argv[1]); "
                                                 "print(len(set(int(x) for a in m.cell_data['solid'] for x in a)))") +
                                       " " + quote(vtu.string()));
  ASSERT_EQ(py.code, 0) << py.err;
  EXPECT_EQ(std::stoi(py.out), 2);
}

TEST_F(CliSolids, BadSolidInputExitsThreeWithOneLineAndNoFile) {
  const fs::path garbage = dir_ / "garbage.stl", open = dir_ / "open.stl", empty = dir_ / "empty.stl";
  spit(garbage, "this is not an STL file at all\n");
  spit(open, box_stl(4, 3, 1, true));
  spit(empty, "");
  for (const fs::path& in : {garbage, open, empty, dir_ / "missing.stl"}) {
    for (const std::string cmd : {"medial", "inspect"}) {
      std::string args = cmd + " " + quote(in.string());
      if (cmd == "medial")
        args += " -o " + quote(path("out.json").string()) + " --vtu " + quote(path("out.vtu").string()) + " --summary";
      Result r = run(args);
      EXPECT_EQ(r.code, 3) << args << "\n" << r.err;
      expect_one_error_line(r);
      EXPECT_TRUE(r.out.empty()) << r.out;
      EXPECT_TRUE(work_files().empty()) << "a failed run left a file: " << args;
    }
  }
}

// A step that would take more samples than memory holds is refused before the run (as `mesh`
// refuses a size of too many elements): the box's 38 area units at 0.003 come to about 8 million.
TEST_F(CliSolids, TooSmallASampleStepIsRefusedWithoutForce) {
  const fs::path in = box();
  for (const std::string cmd : {"medial", "inspect"}) {
    std::string args = cmd + " " + quote(in.string()) + " --sample-step 0.003";
    if (cmd == "medial") args += " -o " + quote(path("out.json").string()) + " --summary";
    const auto t0 = std::chrono::steady_clock::now();
    Result r = run(args);
    EXPECT_EQ(r.code, 3) << args << "\n" << r.err;
    expect_one_error_line(r);
    EXPECT_NE(r.err.find("--sample-step 0.003"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_TRUE(work_files().empty());
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  }
  Result r = run("medial --help");
  EXPECT_NE(r.out.find("--force"), std::string::npos);
}

TEST_F(CliSolids, UsageErrorsExitTwo) {
  const fs::path in = box();
  for (const std::string extra : {"--svg x.svg -o y.json", "--feature-angle 0 -o y.json", "--feature-angle 200 -o y.json",
                                  "--sample-step -1 -o y.json", ""}) {
    Result r = run("medial " + quote(in.string()) + " " + extra);
    EXPECT_EQ(r.code, 2) << extra << "\n" << r.err;
    expect_one_error_line(r);
  }
  Result r = run("inspect " + quote(in.string()) + " --thin-ratio 0");
  EXPECT_EQ(r.code, 2) << r.err;
  r = run("medial " + quote(in.string()) + " --face 1 --summary");  // --face is for CAD files
  EXPECT_EQ(r.code, 2) << r.err;
  expect_one_error_line(r);
  EXPECT_TRUE(work_files().empty());
}

TEST_F(CliSolids, UnwritableVtuLeavesNoJson) {
  const fs::path in = box();
  Result r = run("medial " + quote(in.string()) + " -o " + quote(path("out.json").string()) + " --vtu " +
                 quote(path("no/such/dir/out.vtu").string()));
  EXPECT_EQ(r.code, 3) << r.err;
  expect_one_error_line(r);
  EXPECT_TRUE(work_files().empty());
}

TEST_F(CliSolids, StepFileWithoutFaceIsASolidWithFaceAPlanarFace) {
  const fs::path in = step("plate.step", "gmsh.model.occ.addBox(0, 0, 0, 4, 3, 1)\n");
  if (in.empty()) GTEST_SKIP() << "cannot write a STEP file with gmsh here";
  Result r = run("medial " + quote(in.string()) + " --summary --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  json s = json::parse(r.out);
  EXPECT_EQ(s.at("dimension"), 3);
  EXPECT_EQ(s.at("object_faces"), 6);
  EXPECT_NEAR(s.at("min_wall_thickness").get<double>(), 1.0, 0.01);
  r = run("medial " + quote(in.string()) + " --face 6 --summary --quiet");  // the top face, 4 x 3
  ASSERT_EQ(r.code, 0) << r.err;
  s = json::parse(r.out);
  EXPECT_FALSE(s.contains("dimension") && s.at("dimension") == 3);
  EXPECT_NEAR(s.at("min_radius").get<double>(), 1.5, 1e-6);
}

// A STEP file of surfaces only gets the hint to --face, with the planar faces' tags; a long list is
// cut short (a part of 1606 faces once made a line of 8 kB).
TEST_F(CliSolids, SurfacesWithoutASolidGetAShortHintToFace) {
  const fs::path in = step("sheets.step",
                           "for i in range(20):\n"
                           "    gmsh.model.occ.addRectangle(0, 0, 2 * i, 4, 3)\n");
  if (in.empty()) GTEST_SKIP() << "cannot write a STEP file with gmsh here";
  for (const std::string cmd : {"medial", "inspect"}) {
    Result r = run(cmd + " " + quote(in.string()) + (cmd == "medial" ? " --summary" : ""));
    EXPECT_EQ(r.code, 3) << r.err;
    expect_one_error_line(r);
    EXPECT_NE(r.err.find("but no solid"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--face TAG"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(", ... (20 in all)"), std::string::npos) << r.err;
    EXPECT_LT(r.err.size(), 400u) << r.err;
  }
}

TEST_F(CliSolids, HelpDocumentsTheSolidOptions) {
  Result r = run("medial --help");
  ASSERT_EQ(r.code, 0);
  for (const char* opt : {"--vtu", "--feature-angle", "solids", "--face"})
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
  r = run("inspect --help");
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--thin-ratio"), std::string::npos);
}

}  // namespace
