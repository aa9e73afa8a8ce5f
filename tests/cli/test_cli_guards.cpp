// End-to-end tests of the command's guards against runs that would fill the memory or the disk or
// destroy the input: each is refused quickly with one line on stderr, no output file, and the
// input untouched (cases found by an independent sweep on 2026-12-25).
#include <chrono>

#include "support/cli_fixture.hpp"

namespace {

using namespace medmesh::testing::cli;
namespace fs = std::filesystem;

class CliGuards : public Cli {
 protected:
  // Runs the command, returns its result and seconds.
  std::pair<Result, double> timed(const std::string& args) {
    const auto t0 = std::chrono::steady_clock::now();
    Result r = run(args);
    return {r, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
  }
};

// A face's medial edges written at a tiny --sample-step: 10^10 samples took all the memory.
TEST_F(CliGuards, FaceSampleStepThatWouldFillTheMemoryIsRefused) {
  const fs::path out = path("m.json"), svg = path("m.svg");
  for (const std::string& step : {"1e-9", "1e-6"}) {
    SCOPED_TRACE(step);
    auto [r, seconds] = timed("medial " + quote(sample("bracket.json")) + " --sample-step " + step + " -o " +
                              quote(out.string()) + " --svg " + quote(svg.string()));
    EXPECT_EQ(r.code, 3) << r.err;
    expect_one_error_line(r);
    EXPECT_NE(r.err.find("medial edge samples"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
    EXPECT_LT(seconds, 30);
    EXPECT_TRUE(fs::is_empty(dir_ / "work"));
  }
  // A fine step that is still reasonable runs (the bracket's medial edges are about 40 long).
  Result ok = run("medial " + quote(sample("bracket.json")) + " --sample-step 1e-4 -o " + quote(out.string()));
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(out));
}

// The sample estimate of a solid is past any integer type at a step of 1e-9: the message says
// a number, not -9223372036854775808.
TEST_F(CliGuards, SolidSampleCountBeyondIntegersIsANumber) {
  const fs::path in = step("box.step", "gmsh.model.occ.addBox(0, 0, 0, 10, 8, 2)\n");
  if (in.empty()) GTEST_SKIP() << "no Gmsh Python here";
  Result r = run("medial " + quote(in.string()) + " --sample-step 1e-9 -o " + quote(path("m.json").string()));
  EXPECT_EQ(r.code, 3) << r.err;
  expect_one_error_line(r);
  EXPECT_EQ(r.err.find("-9223372036854775808"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("e+"), std::string::npos) << r.err;  // about 4.6e+20 boundary samples
}

// --size far too small for a CAD solid: refused from its volume before its boundary is
// triangulated (which took 114 s at 0.02 and then ran out of time at 0.01).
TEST_F(CliGuards, TinySizeIsRefusedBeforeTheBoundaryIsTriangulated) {
  const fs::path in = step("box.step", "gmsh.model.occ.addBox(0, 0, 0, 10, 8, 2)\n");
  if (in.empty()) GTEST_SKIP() << "no Gmsh Python here";
  for (const std::string& size : {"0.01", "1e-5"}) {
    SCOPED_TRACE(size);
    auto [r, seconds] = timed("mesh " + quote(in.string()) + " --size " + size + " -o " + quote(path("out.msh").string()));
    EXPECT_EQ(r.code, 3) << r.err;
    expect_one_error_line(r);
    EXPECT_NE(r.err.find("would give about"), std::string::npos) << r.err;
    EXPECT_LT(seconds, 20);
    EXPECT_TRUE(fs::is_empty(dir_ / "work"));
  }
  // An STL goes through the same check (read_solids), after its read.
  const fs::path stl = step("box.stl", "gmsh.model.occ.addBox(0, 0, 0, 10, 8, 2)\ngmsh.model.occ.synchronize()\n"
                                       "gmsh.model.mesh.generate(2)\n");
  ASSERT_FALSE(stl.empty());
  Result r = run("mesh " + quote(stl.string()) + " --size 0.01 -o " + quote(path("out.msh").string()));
  EXPECT_EQ(r.code, 3) << r.err;
  expect_one_error_line(r);
  // 160 / 0.01^3 hexes.
  const std::size_t at = r.err.find("would give about ");
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_NEAR(std::stod(r.err.substr(at + 17)), 1.6e8, 10) << r.err;
  EXPECT_TRUE(fs::is_empty(dir_ / "work"));
}

// --layers beyond the element limit: refused before any layer is made (it was std::bad_alloc, and
// 10^6 layers wrote 18 million hexes); a sweep of a handful of layers still runs.
TEST_F(CliGuards, HugeLayerCountIsRefused) {
  const fs::path in = step("box.step", "gmsh.model.occ.addBox(0, 0, 0, 10, 8, 2)\n");
  if (in.empty()) GTEST_SKIP() << "no Gmsh Python here";
  const fs::path out = path("l.msh");
  for (const std::string& layers : {"100000000", "1000000"}) {
    SCOPED_TRACE(layers);
    auto [r, seconds] = timed("mesh " + quote(in.string()) + " --size 2 --layers " + layers + " -o " + quote(out.string()) + " --quiet");
    EXPECT_EQ(r.code, 2) << r.err;
    expect_one_error_line(r);
    EXPECT_NE(r.err.find("layers"), std::string::npos) << r.err;
    EXPECT_LT(seconds, 60);
    EXPECT_FALSE(fs::exists(out));
  }
  Result ok = run("mesh " + quote(in.string()) + " --size 2 --layers 3 -o " + quote(out.string()));
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(out));
}

// An output path that is the input file: refused, the input unchanged.
TEST_F(CliGuards, OutputThatIsTheInputIsRefused) {
  const fs::path face = path("face.json");
  fs::copy_file(sample("bracket.json"), face);
  const std::string face_text = slurp(face);
  const fs::path in = step("plate.step", "gmsh.model.occ.addBox(0, 0, 0, 10, 8, 2)\n");
  std::vector<std::string> runs = {
      "medial " + quote(face.string()) + " -o " + quote(face.string()),
      "medial " + quote(face.string()) + " -o " + quote(path("m.json").string()) + " --svg " + quote(face.string()),
      "quad " + quote(face.string()) + " --size 0.5 -o " + quote(path("q.msh").string()) + " --svg " + quote(face.string()),
  };
  std::string solid_text;
  if (!in.empty()) {
    solid_text = slurp(in);
    runs.push_back("subdivide " + quote(in.string()) + " -o " + quote(in.string()));
    runs.push_back("mesh " + quote(in.string()) + " --size 1 -o " + quote(path("out.msh").string()) + " --kernels " +
                   quote(in.string()));
  }
  for (const std::string& args : runs) {
    SCOPED_TRACE(args);
    Result r = run(args);
    EXPECT_EQ(r.code, 3) << r.err;
    expect_one_error_line(r);
    EXPECT_NE(r.err.find("input file"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(face), face_text);
    if (!in.empty()) EXPECT_EQ(slurp(in), solid_text);
    for (const auto& name : work_files()) EXPECT_EQ(name, "face.json") << "a file was left";
  }
}

}  // namespace
