// End-to-end tests of the `medmesh` command: exit codes, one-line errors, outputs (checked
// independently with Debian's /usr/bin/python3 and shapely where a reader is needed).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_fixture.hpp"

namespace {

using namespace medmesh::testing::cli;
namespace fs = std::filesystem;
using nlohmann::json;

TEST_F(Cli, HelpOfEverySubcommandExitsZero) {
  for (const std::string args : {"--help", "medial --help", "inspect --help", "medial -h", "inspect -h"}) {
    Result r = run(args);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << args << "\n" << r.out;
  }
  Result r = run("medial --help");
  for (const char* opt : {"--output", "--svg", "--sample-step", "--summary", "--face", "--quiet"})
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
  r = run("inspect --help");
  EXPECT_NE(r.out.find("--top"), std::string::npos);
}

TEST_F(Cli, VersionExitsZero) {
  Result r = run("--version");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("medmesh 0.1.0", 0), 0u) << r.out;
}

TEST_F(Cli, NoArgumentsIsAUsageError) {
  Result r = run("");
  EXPECT_EQ(r.code, 2);
  expect_one_error_line(r);
}

TEST_F(Cli, UnknownOptionIsAUsageError) {
  Result r = run("medial " + quote(sample("slot.json")) + " --summary --bogus");
  EXPECT_EQ(r.code, 2);
  expect_one_error_line(r);
  EXPECT_NE(r.err.find("--bogus"), std::string::npos) << r.err;
  r = run("frobnicate");
  EXPECT_EQ(r.code, 2);
  expect_one_error_line(r);
}

TEST_F(Cli, BadOptionValuesAreUsageErrors) {
  const std::string face = quote(sample("slot.json"));
  for (const std::string extra : {"--sample-step 0", "--sample-step -1", "--sample-step abc"}) {
    Result r = run("medial " + face + " -o " + quote(path("out.json").string()) + " " + extra);
    EXPECT_EQ(r.code, 2) << extra << "\n" << r.err;
    expect_one_error_line(r);
  }
  Result r = run("medial " + face);  // neither -o nor --summary
  EXPECT_EQ(r.code, 2) << r.err;
  expect_one_error_line(r);
  r = run("medial " + face + " --svg " + quote(path("x.svg").string()));  // --svg alone is not enough
  EXPECT_EQ(r.code, 2) << r.err;
  r = run("medial");  // no FACE
  EXPECT_EQ(r.code, 2) << r.err;
  expect_one_error_line(r);
  r = run("inspect " + face + " --top -1");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(work_files().empty());
}

TEST_F(Cli, MissingInputFileIsBadInput) {
  const std::string missing = path("no-such-face.json").string();
  Result r = run("medial " + quote(missing) + " -o " + quote(path("out.json").string()));
  EXPECT_EQ(r.code, 3);
  expect_one_error_line(r);
  EXPECT_NE(r.err.find("no-such-face.json"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  r = run("inspect " + quote(missing));
  EXPECT_EQ(r.code, 3);
  expect_one_error_line(r);
  EXPECT_TRUE(work_files().empty());
}

TEST_F(Cli, MalformedJsonIsBadInputAndLeavesNoFile) {
  const fs::path bad = dir_ / "bad.json";
  for (const std::string text : {"{\"loops\": [", "not json at all", "{\"loops\": [{\"points\": [[0, 0], [1, \"x\"], [1, 1]]}]}",
                                 "{\"loops\": [{\"points\": [[0, 0], [1, 0]]}]}"}) {
    spit(bad, text);
    Result r = run("medial " + quote(bad.string()) + " -o " + quote(path("out.json").string()) + " --svg " +
                   quote(path("out.svg").string()) + " --summary");
    EXPECT_EQ(r.code, 3) << text << "\n" << r.err;
    expect_one_error_line(r);
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_TRUE(work_files().empty()) << "a failed run left a file (input " << text << ")";
  }
}

TEST_F(Cli, UnwritableOutputIsBadInputAndLeavesNoFile) {
  Result r = run("medial " + quote(sample("slot.json")) + " -o " + quote(path("missing/dir/out.json").string()) +
                 " --svg " + quote(path("out.svg").string()));
  EXPECT_EQ(r.code, 3) << r.err;
  expect_one_error_line(r);
  EXPECT_TRUE(work_files().empty());
}

TEST_F(Cli, SummaryIsValidJsonOnEverySample) {
  int samples = 0;
  for (const auto& entry : fs::directory_iterator(kSamples)) {
    if (entry.path().extension() != ".json") continue;
    ++samples;
    const std::string name = entry.path().filename().string();
    Result r = run("medial " + quote(entry.path().string()) + " --summary");
    ASSERT_EQ(r.code, 0) << name << "\n" << r.err;
    json s = json::parse(r.out);  // throws on invalid JSON
    for (const char* key : {"input", "object_vertices", "object_edges", "loops", "medial_vertices", "medial_edges",
                            "primary_edges", "min_radius", "max_radius", "seconds", "voronoi_sites"})
      EXPECT_TRUE(s.contains(key)) << name << " lacks " << key;
    for (const char* key : {"read", "sites", "voronoi", "extract", "refine", "write", "total"}) {
      EXPECT_TRUE(s["seconds"].contains(key)) << name << " lacks seconds." << key;
      EXPECT_GE(s["seconds"].value(key, -1.0), 0.0) << name << " seconds." << key;
    }
    EXPECT_GT(s["medial_edges"].get<int>(), 0) << name;
    EXPECT_GT(s["primary_edges"].get<int>(), 0) << name;
    EXPECT_GT(s["medial_vertices"].get<int>(), 0) << name;
    EXPECT_GT(s["voronoi_sites"].get<int>(), 0) << name;
    EXPECT_EQ(s["input"], entry.path().string());
    EXPECT_GT(s["min_radius"].get<double>(), 0.0) << name;
    EXPECT_GE(s["max_radius"].get<double>(), s["min_radius"].get<double>()) << name;
  }
  EXPECT_EQ(samples, 3);
}

TEST_F(Cli, SampleSummariesHaveKnownCounts) {
  // Sizes of the faces are known exactly from the files.
  struct Case { const char* file; int vertices, edges, loops; double max_radius; };
  for (const Case& c : {Case{"bracket.json", 11, 11, 3, -1}, Case{"slot.json", 4, 4, 1, 1.0},
                        Case{"plate_holes.json", 13, 13, 4, -1}}) {
    Result r = run("medial " + quote(sample(c.file)) + " --summary --quiet");
    ASSERT_EQ(r.code, 0) << c.file << "\n" << r.err;
    json s = json::parse(r.out);
    EXPECT_EQ(s["object_vertices"], c.vertices) << c.file;
    EXPECT_EQ(s["object_edges"], c.edges) << c.file;
    EXPECT_EQ(s["loops"], c.loops) << c.file;
    if (c.max_radius > 0) {  // the slot is 2 wide: the inscribed disc has radius 1 everywhere
      EXPECT_NEAR(s["max_radius"].get<double>(), c.max_radius, 1e-6);
      EXPECT_NEAR(s["min_radius"].get<double>(), c.max_radius, 1e-6);
    }
  }
}

// Independent check of out.json with Debian's python3 + shapely: format keys, and every medial
// sample [x, y, r] lies in the face with |distance to the boundary - r| < 1e-6 * diagonal.
const char* kCheckScript = R"PY(
import json, math, sys
from shapely.geometry import Point, Polygon

face = json.load(open(sys.argv[1]))
doc = json.load(open(sys.argv[2]))
assert doc["format"] == "medmesh-medial", doc.get("format")
assert doc["version"] == 1, doc.get("version")
assert doc["dimension"] == 2, doc.get("dimension")
for key in ("object", "medial", "summary"):
    assert key in doc, key
for key in ("vertices", "edges", "loops"):
    assert key in doc["object"], key
assert len(doc["medial"]["edges"]) > 0

def ring(loop, per_turn=16384):
    pts = [tuple(map(float, p)) for p in loop["points"]]
    bulges = loop.get("bulges") or [0.0] * len(pts)
    out = []
    for i, p in enumerate(pts):
        q = pts[(i + 1) % len(pts)]
        out.append(p)
        b = float(bulges[i])
        if b == 0:
            continue
        theta = 4 * math.atan(b)
        c = math.dist(p, q)
        ux, uy = (q[0] - p[0]) / c, (q[1] - p[1]) / c
        h = 0.5 * c / math.tan(theta / 2)
        cx, cy = 0.5 * (p[0] + q[0]) - uy * h, 0.5 * (p[1] + q[1]) + ux * h
        r = c / (2 * abs(math.sin(theta / 2)))
        a0 = math.atan2(p[1] - cy, p[0] - cx)
        n = max(2, int(math.ceil(abs(theta) / (2 * math.pi) * per_turn)))
        for k in range(1, n):
            a = a0 + theta * k / n
            out.append((cx + r * math.cos(a), cy + r * math.sin(a)))
    return out

loops = [ring(l) for l in face["loops"]]
poly = Polygon(loops[0], loops[1:])
assert poly.is_valid
minx, miny, maxx, maxy = poly.bounds
diag = math.hypot(maxx - minx, maxy - miny)
tol = 1e-6 * diag
boundary = poly.boundary
worst = 0.0
count = 0
def check(x, y, r, what):
    global worst, count
    pt = Point(x, y)
    assert poly.distance(pt) <= 1e-9 * diag, "%s (%g, %g) is outside the face" % (what, x, y)
    err = abs(boundary.distance(pt) - r)
    worst = max(worst, err)
    assert err < tol, "%s (%g, %g): distance to boundary %.12g but r = %.12g" % (what, x, y, boundary.distance(pt), r)
    count += 1
for e in doc["medial"]["edges"]:
    samples = e["samples"]
    assert len(samples) >= 2
    for s in samples:
        assert len(s) == 3
        check(s[0], s[1], s[2], "sample of medial edge %d" % e["id"])
for v in doc["medial"]["vertices"]:
    check(v["point"][0], v["point"][1], v["radius"], "medial vertex %d" % v["id"])
print("ok %d points, worst %.3g of %.3g" % (count, worst, tol))
)PY";

TEST_F(Cli, OutputJsonPassesAnIndependentCheck) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const fs::path out = path("plate_holes-medial.json");
  Result r = run("medial " + quote(sample("plate_holes.json")) + " -o " + quote(out.string()) + " --summary");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out));
  EXPECT_EQ(work_files().size(), 1u);  // no temporary left beside it
  // The summary on stdout is the one embedded in the file.
  const json doc = json::parse(slurp(out));
  EXPECT_EQ(doc.at("summary"), json::parse(r.out));

  const fs::path script = dir_ / "check_medial.py";
  spit(script, kCheckScript);
  Result py = run_program(kPython, quote(script.string()) + " " + quote(sample("plate_holes.json")) + " " +
                                       quote(out.string()));
  EXPECT_EQ(py.code, 0) << py.out << py.err;
  EXPECT_EQ(py.out.rfind("ok ", 0), 0u) << py.out << py.err;
}

TEST_F(Cli, SvgOutput) {
  const fs::path svg = path("bracket.svg");
  Result r = run("medial " + quote(sample("bracket.json")) + " --summary --svg " + quote(svg.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = slurp(svg);
  EXPECT_TRUE(text.rfind("<svg", 0) == 0 || text.rfind("<?xml", 0) == 0) << text.substr(0, 80);
  EXPECT_NE(text.find("viewBox"), std::string::npos);
  EXPECT_NE(text.find("fill-rule=\"evenodd\""), std::string::npos);
  EXPECT_NE(text.find("</svg>"), std::string::npos);
  if (fs::exists(kPython)) {  // well-formed XML
    Result py = run_program(kPython, "-c " + quote("import sys, xml.dom.minidom as m; m.parse(sys.argv[1])") + " " +
                                         quote(svg.string()));
    EXPECT_EQ(py.code, 0) << py.err;
  }
}

TEST_F(Cli, InspectPrintsMinimumThickness) {
  Result r = run("inspect " + quote(sample("bracket.json")));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("minimum thickness"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("maximum thickness"), std::string::npos) << r.out;
  // The slot is 2 wide everywhere.
  r = run("inspect " + quote(sample("slot.json")) + " --top 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("minimum thickness: 2 "), std::string::npos) << r.out;
}

TEST_F(Cli, QuietValidRunPrintsNothingOnStderr) {
  Result r = run("medial " + quote(sample("bracket.json")) + " -o " + quote(path("b.json").string()) + " --svg " +
                 quote(path("b.svg").string()) + " --quiet");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;  // no --summary: nothing on stdout either
  EXPECT_TRUE(fs::exists(path("b.json")));
  EXPECT_TRUE(fs::exists(path("b.svg")));

  // A repeated point is a reading warning: printed without --quiet, silenced with it.
  const fs::path dup = dir_ / "dup.json";
  spit(dup, R"({"loops": [{"points": [[0, 0], [4, 0], [4, 0], [4, 2], [0, 2]]}]})");
  r = run("medial " + quote(dup.string()) + " --summary");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("medmesh: warning: "), std::string::npos) << r.err;
  r = run("medial " + quote(dup.string()) + " --summary --quiet");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_EQ(json::parse(r.out)["object_vertices"], 4);
}

TEST_F(Cli, CadFaceNeedsAFaceTag) {
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  const fs::path brep = dir_ / "plate.brep";
  const fs::path script = dir_ / "make_brep.py";
  spit(script, "import sys, gmsh\n"
               "gmsh.initialize(['', '-v', '0'])\n"
               "gmsh.model.add('plate')\n"
               "gmsh.model.occ.addRectangle(0, 0, 0, 4, 2)\n"
               "gmsh.model.occ.synchronize()\n"
               "gmsh.write(sys.argv[1])\n"
               "gmsh.finalize()\n");
  Result py = run_program(kPython, quote(script.string()) + " " + quote(brep.string()));
  if (py.code != 0 || !fs::exists(brep)) GTEST_SKIP() << "cannot write a BREP with gmsh: " << py.err;

  Result r = run("medial " + quote(brep.string()) + " --summary");
  EXPECT_EQ(r.code, 3) << r.err;
  expect_one_error_line(r);
  EXPECT_NE(r.err.find("--face"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1"), std::string::npos) << r.err;  // lists the planar face tags

  r = run("medial " + quote(brep.string()) + " --face 1 --summary --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  json s = json::parse(r.out);
  EXPECT_GT(s["medial_edges"].get<int>(), 0);
  EXPECT_NEAR(s["min_radius"].get<double>(), 1.0, 1e-6);  // the 4 x 2 rectangle is 2 thick

  r = run("medial " + quote(brep.string()) + " --face 999 --summary");
  EXPECT_EQ(r.code, 3) << r.err;
  expect_one_error_line(r);
}

TEST_F(Cli, VtuOfAPlanarFaceHasTheMedialEdgesAsLines) {
  const fs::path out = path("slot.json"), vtu = path("slot.vtu");
  Result r = run("medial " + quote(sample("slot.json")) + " -o " + quote(out.string()) + " --vtu " +
                 quote(vtu.string()) + " --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const json doc = json::parse(slurp(out));
  std::size_t segments = 0;
  for (const json& e : doc.at("medial").at("edges")) segments += e.at("samples").size() > 0 ? 1 : 0;
  if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " is missing";
  Result py = run_program(kPython, "-c " + quote("import sys, meshio; m = meshio.read(sys.argv[1]); "
                                                 "e = set(int(x) for a in m.cell_data['medial_edge'] for x in a); "
                                                 "print(len(e), [c.type for c in m.cells], "
                                                 "float(m.point_data['radius'].max()))") +
                                       " " + quote(vtu.string()));
  ASSERT_EQ(py.code, 0) << py.err;
  std::istringstream s(py.out);
  std::size_t edges = 0;
  s >> edges;
  EXPECT_EQ(edges, doc.at("medial").at("edges").size()) << py.out;
  EXPECT_EQ(py.out.find("triangle"), std::string::npos) << py.out;
  EXPECT_NE(py.out.find("line"), std::string::npos) << py.out;
  EXPECT_GT(segments, 0u);
  // A bad --vtu folder: exit 3 and neither file.
  r = run("medial " + quote(sample("slot.json")) + " -o " + quote(path("a.json").string()) + " --vtu " +
          quote(path("no/dir/a.vtu").string()));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_FALSE(fs::exists(path("a.json")));
}

}  // namespace
