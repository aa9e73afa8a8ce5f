// End-to-end tests of `medmesh subdivide SOLID -o kernels.step --report report.json` (issue 5,
// item 3): the STEP file read back by Gmsh's Python API holds the kernels as named solids whose
// volumes match the report and sum to the part's; exit codes 2 and 3 with one line and no file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/cli_fixture.hpp"

namespace {

using namespace medmesh::testing::cli;
namespace fs = std::filesystem;
using nlohmann::json;

class CliSubdivideSolid : public Cli {
 protected:
  fs::path plate_with_boss() {
    return step("boss.step",
                "p = gmsh.model.occ.addBox(0, 0, 0, 8, 6, 0.5)\n"
                "b = gmsh.model.occ.addCylinder(4, 3, 0.5, 0, 0, 1.5, 1)\n"
                "gmsh.model.occ.fuse([(3, p)], [(3, b)])\n");
  }
};

TEST_F(CliSubdivideSolid, KernelsAreNamedSolidsOfTheStepFile) {
  const fs::path in = plate_with_boss();
  if (in.empty()) GTEST_SKIP() << "cannot write a STEP file with gmsh here";
  const fs::path out = path("kernels.step"), rep = path("report.json");
  Result r = run("subdivide " + quote(in.string()) + " -o " + quote(out.string()) + " --report " + quote(rep.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(slurp(rep));
  const auto& kernels = j.at("kernels");
  ASSERT_GE(kernels.size(), 2u);
  const double volume = j.at("solid_volume").get<double>();
  EXPECT_NEAR(volume, 8 * 6 * 0.5 + M_PI * 1.5, 1e-6 * volume);
  EXPECT_LE(j.at("volume_error").get<double>(), 1e-6);
  EXPECT_GT(j.at("hex_share").get<double>(), 0);
  EXPECT_LE(j.at("hex_share").get<double>(), 1);
  EXPECT_GE(j.at("cuts").at("applied").get<int>(), 1);
  // Read back with Gmsh: one volume per kernel, the names of the report, the volumes of the report.
  std::size_t n = 0;
  double sum = 0;
  for (const auto& [v, name] : step_volumes(out)) {
    sum += v;
    bool found = false;
    for (const auto& k : kernels) {
      const std::string kn = k.at("name").get<std::string>();
      if (name.size() >= kn.size() && name.compare(name.size() - kn.size(), kn.size(), kn) == 0) {
        found = true;
        EXPECT_NEAR(v, k.at("volume").get<double>(), 1e-6 * volume) << kn;
      }
    }
    EXPECT_TRUE(found) << "no kernel named like " << name;
    ++n;
  }
  EXPECT_EQ(n, kernels.size());
  EXPECT_NEAR(sum, volume, 1e-6 * volume);
}

// A file of three solids (a plate, a block, a plate with a boss): each is cut on its own and all
// kernels go to the one STEP file, each name starting with its solid's tag; the report has one
// object per solid and the totals.
TEST_F(CliSubdivideSolid, EverySolidOfAFileIsCut) {
  const fs::path in = step("three.step",
                           "gmsh.model.occ.addBox(0, 0, 0, 10, 8, 1)\n"
                           "gmsh.model.occ.addBox(20, 0, 0, 4, 4, 4)\n"
                           "p = gmsh.model.occ.addBox(30, 0, 0, 10, 10, 1)\n"
                           "b = gmsh.model.occ.addBox(34, 4, 1, 2, 2, 5)\n"
                           "gmsh.model.occ.fuse([(3, p)], [(3, b)])\n");
  if (in.empty()) GTEST_SKIP() << "cannot write a STEP file with gmsh here";
  const fs::path out = path("kernels.step"), rep = path("report.json");
  Result r = run("subdivide " + quote(in.string()) + " -o " + quote(out.string()) + " --report " + quote(rep.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(slurp(rep));
  const auto& solids = j.at("solids");
  ASSERT_EQ(solids.size(), 3u);
  const double volumes[3] = {80, 64, 100 + 20};
  std::size_t kernels = 0;
  double sum = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& s = solids[i];
    EXPECT_EQ(s.at("solid").get<int>(), static_cast<int>(i + 1));
    EXPECT_NEAR(s.at("solid_volume").get<double>(), volumes[i], 1e-6 * volumes[i]);
    EXPECT_NEAR(s.at("kernel_volume_sum").get<double>(), volumes[i], 1e-6 * volumes[i]);
    for (const auto& k : s.at("kernels"))
      EXPECT_EQ(k.at("name").get<std::string>().rfind("solid " + std::to_string(i + 1) + " kernel ", 0), 0u) << k.dump();
    kernels += s.at("kernels").size();
    sum += s.at("kernel_volume_sum").get<double>();
  }
  EXPECT_GE(solids[2].at("kernels").size(), 2u);  // the plate with its boss is cut
  EXPECT_NEAR(j.at("kernel_volume_sum").get<double>(), sum, 1e-9 * sum);
  // Read back with Gmsh: every kernel of every solid, with its name and volume.
  std::size_t n = 0;
  double read_sum = 0;
  for (const auto& [v, full] : step_volumes(out)) {
    const std::string name = full.substr(full.rfind('/') + 1);
    bool found = false;
    for (const auto& s : solids)
      for (const auto& k : s.at("kernels"))
        if (k.at("name").get<std::string>() == name) {
          found = true;
          EXPECT_NEAR(v, k.at("volume").get<double>(), 1e-6 * v) << name;
        }
    EXPECT_TRUE(found) << "no kernel named " << name;
    read_sum += v;
    ++n;
  }
  EXPECT_EQ(n, kernels);
  EXPECT_NEAR(read_sum, 264, 1e-6 * 264);
}

TEST_F(CliSubdivideSolid, BadInputExitsThreeUsageTwoAndNoFile) {
  const fs::path garbage = dir_ / "garbage.step", stl = dir_ / "part.stl";
  spit(garbage, "ISO-10303-21;\nthis is not a STEP file\n");
  spit(stl, "solid x\nendsolid x\n");
  const std::string o = " -o " + quote(path("k.step").string()) + " --report " + quote(path("r.json").string());
  for (const fs::path& in : {garbage, stl, dir_ / "missing.step"}) {
    Result r = run("subdivide " + quote(in.string()) + o);
    EXPECT_EQ(r.code, 3) << in << "\n" << r.err;
    expect_one_error_line(r);
    EXPECT_TRUE(work_files().empty());
  }
  const fs::path in = plate_with_boss();
  if (in.empty()) GTEST_SKIP() << "cannot write a STEP file with gmsh here";
  for (const std::string extra : {"-o " + quote(path("k.json").string()), o + " --thin-ratio -1",
                                  o + " --sample-step 0", o + " --svg " + quote(path("k.svg").string())}) {
    Result r = run("subdivide " + quote(in.string()) + " " + extra);
    EXPECT_EQ(r.code, 2) << extra << "\n" << r.err;
    expect_one_error_line(r);
    EXPECT_TRUE(work_files().empty());
  }
}

}  // namespace
