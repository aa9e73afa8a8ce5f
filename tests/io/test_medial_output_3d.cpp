// The medial writers in 3D (issue 4, item 6) on the exact medial surface of a box built by hand:
// the JSON document (every required field, exact figures, read back into triangles whose areas
// are recomputed) and the .vtu (read back by meshio with Debian's /usr/bin/python3).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/errors.hpp"
#include "io/medial_json.hpp"
#include "io/medial_vtu.hpp"
#include "support/box_medial.hpp"
#include "toolkit/toolkit.hpp"

namespace medmesh {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

double triangle_area(const json& pts, const json& t) {
  auto p = [&](int k) { return Vec3(pts[k][0].get<double>(), pts[k][1].get<double>(), pts[k][2].get<double>()); };
  Vec3 a = p(t[0]), b = p(t[1]), c = p(t[2]);
  return 0.5 * norm(cross(b - a, c - a));
}

TEST(MedialJson3D, BoxDocumentHasTheIssueShapeAndExactFigures) {
  auto b = test::make_box_medial(4, 3, 1);
  const json doc = json::parse(medial_to_json(b.mo, json{{"input", "box"}}));
  EXPECT_EQ(doc.at("format"), "medmesh-medial");
  EXPECT_EQ(doc.at("version"), 1);
  EXPECT_EQ(doc.at("dimension"), 3);
  EXPECT_EQ(doc.at("summary").at("input"), "box");
  EXPECT_EQ(doc.at("solid").at("id"), 1);
  EXPECT_NEAR(doc.at("solid").at("volume").get<double>(), 12, 1e-12);

  // Object: faces 1..6 with their ids, vertices with 3D points, edges with polylines.
  const json& obj = doc.at("object");
  ASSERT_EQ(obj.at("faces").size(), 6u);
  std::set<int> ids;
  for (const json& f : obj.at("faces")) {
    ids.insert(f.at("id").get<int>());
    EXPECT_EQ(f.at("kind"), "plane");
    EXPECT_EQ(f.at("edges").size(), 4u);
  }
  EXPECT_EQ(ids, (std::set<int>{1, 2, 3, 4, 5, 6}));
  ASSERT_EQ(obj.at("vertices").size(), 8u);
  EXPECT_EQ(obj.at("vertices")[7].at("point"), json::array({4.0, 3.0, 1.0}));
  ASSERT_EQ(obj.at("edges").size(), 12u);
  EXPECT_EQ(obj.at("edges")[0].at("faces").size(), 2u);
  EXPECT_TRUE(obj.at("edges")[0].at("convex").get<bool>());

  const json& med = doc.at("medial");
  ASSERT_EQ(med.at("vertices").size(), 12u);
  EXPECT_EQ(med.at("vertices")[b.inner_vertex].at("point").size(), 3u);
  EXPECT_EQ(med.at("vertices")[b.inner_vertex].at("touching").size(), 4u);
  EXPECT_EQ(med.at("vertices")[b.inner_vertex].at("touching")[0].size(), 3u);

  // Faces: every field of item 6, exact area and radii.
  ASSERT_EQ(med.at("faces").size(), 13u);
  double total = 0, total_back = 0;
  int primary = 0;
  for (std::size_t i = 0; i < 13; ++i) {
    const json& f = med.at("faces")[i];
    EXPECT_EQ(f.at("id"), static_cast<int>(i));
    for (const char* k : {"defining", "primary", "area", "min_radius", "max_radius", "edges", "points", "triangles"})
      EXPECT_TRUE(f.contains(k)) << k;
    ASSERT_EQ(f.at("defining").size(), 2u);
    for (const json& d : f.at("defining")) EXPECT_EQ(d.at("kind"), "face");
    primary += f.at("primary").get<bool>();
    const MedialFace& mf = b.mo.faces[i];
    ASSERT_EQ(f.at("points").size(), mf.points.size());
    ASSERT_EQ(f.at("triangles").size(), mf.triangles.size());
    for (std::size_t k = 0; k < mf.points.size(); ++k) {
      const json& p = f.at("points")[k];
      ASSERT_EQ(p.size(), 4u);
      EXPECT_DOUBLE_EQ(p[0].get<double>(), mf.points[k].p.x);
      EXPECT_DOUBLE_EQ(p[2].get<double>(), mf.points[k].p.z);
      EXPECT_DOUBLE_EQ(p[3].get<double>(), mf.points[k].r);
    }
    // Read back: the triangles over the written points give the written area.
    double a = 0;
    for (const json& t : f.at("triangles")) a += triangle_area(f.at("points"), t);
    EXPECT_NEAR(a, f.at("area").get<double>(), 1e-12);
    total += f.at("area").get<double>();
    total_back += a;
    EXPECT_EQ(f.at("edges").get<std::vector<int>>(), mf.edges);
  }
  EXPECT_EQ(primary, 1);
  const json& pf = med.at("faces")[b.primary_face];
  EXPECT_NEAR(pf.at("area").get<double>(), 6, 1e-12);
  EXPECT_NEAR(pf.at("min_radius").get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(pf.at("max_radius").get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(pf.at("aspect_ratio").get<double>(), 0.5 / std::sqrt(6.0), 1e-12);
  EXPECT_NEAR(pf.at("aspect_ratio_extent").get<double>(), 0.5 / std::sqrt(13.0), 1e-12);
  EXPECT_EQ(pf.at("defining")[0].at("id"), 5);
  EXPECT_EQ(pf.at("defining")[1].at("id"), 6);
  const double s2 = std::sqrt(2.0);
  EXPECT_NEAR(total, 6 + 4 * s2 * 1.25 + 4 * s2 * 1.75 + 4 * s2 * 0.25, 1e-11);
  EXPECT_NEAR(total_back, total, 1e-11);

  // Edge samples [x, y, z, r] from the first vertex to the second, spaced at most the step
  // (default 1% of the box diagonal), on the sheet side x = z = 1/2 with radius 1/2.
  const double step = 0.01 * std::sqrt(16.0 + 9.0 + 1.0);
  const json& side = med.at("edges")[b.side_edge_y];
  const json& samples = side.at("samples");
  ASSERT_GE(samples.size(), 2u);
  EXPECT_NEAR(side.at("length").get<double>(), 2, 1e-12);
  EXPECT_EQ(side.at("faces").size(), 3u);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    ASSERT_EQ(samples[k].size(), 4u);
    EXPECT_NEAR(samples[k][0].get<double>(), 0.5, 1e-12);
    EXPECT_NEAR(samples[k][2].get<double>(), 0.5, 1e-12);
    EXPECT_NEAR(samples[k][3].get<double>(), 0.5, 1e-12);
    if (k > 0) {
      const double d = std::fabs(samples[k][1].get<double>() - samples[k - 1][1].get<double>());
      EXPECT_LE(d, step + 1e-12);
    }
  }
  EXPECT_NEAR(samples.front()[1].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(samples.back()[1].get<double>(), 2.5, 1e-12);
  EXPECT_GE(samples.size(), static_cast<std::size_t>(std::ceil(2 / step)) + 1);
}

TEST(MedialJson3D, SeveralSolidsGoUnderSolids) {
  auto a = test::make_box_medial(4, 3, 1, 2, 2), b = test::make_box_medial(2, 2, 1, 2, 2);
  const json doc = json::parse(medial_solids_to_json({&a.mo, &b.mo}, {json{{"n", 0}}, json{{"n", 1}}},
                                                     json{{"solids", 2}}));
  EXPECT_EQ(doc.at("format"), "medmesh-medial");
  EXPECT_EQ(doc.at("dimension"), 3);
  ASSERT_EQ(doc.at("solids").size(), 2u);
  EXPECT_EQ(doc.at("summary").at("solids"), 2);
  for (int i = 0; i < 2; ++i) {
    const json& s = doc.at("solids")[i];
    EXPECT_EQ(s.at("summary").at("n"), i);
    EXPECT_EQ(s.at("medial").at("faces").size(), 13u);
    EXPECT_EQ(s.at("object").at("faces").size(), 6u);
    EXPECT_FALSE(s.contains("format"));
  }
  EXPECT_NEAR(doc.at("solids")[1].at("medial").at("faces")[0].at("area").get<double>(), 1.0, 1e-12);
  MedialObject flat;
  EXPECT_THROW(medial_solids_to_json({&flat}, {}, nullptr), InvalidArgument);
}

// ------------------------------------------------------------------ VTU

TEST(MedialVtu, BoxSurfaceReadsBackInMeshio) {
  auto b = test::make_box_medial(4, 3, 1, 3, 2);
  std::size_t nodes = 0, triangles = 0, segments = 0;
  for (const auto& f : b.mo.faces) {
    nodes += f.points.size();
    triangles += f.triangles.size();
  }
  for (const auto& e : b.mo.edges) {
    nodes += e.geometry.size();
    segments += e.geometry.size() - 1;
  }
  const fs::path dir = fs::temp_directory_path() / ("medmesh-vtu-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path vtu = dir / "box.vtu";
  write_medial_vtu(vtu.string(), {&b.mo});
  ASSERT_TRUE(fs::exists(vtu));

  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
  const fs::path script = dir / "read.py", out = dir / "out.json";
  {
    std::ofstream py(script);
    py << "import json, sys, meshio, numpy as np\n"
          "m = meshio.read(sys.argv[1])\n"
          "r = {'points': len(m.points), 'blocks': {}, 'radius': [float(m.point_data['radius'].min()), "
          "float(m.point_data['radius'].max())]}\n"
          "for i, c in enumerate(m.cells):\n"
          "    d = r['blocks'].setdefault(c.type, {'n': 0, 'face': set(), 'edge': set(), 'primary': 0, 'solid': set()})\n"
          "    d['n'] += len(c.data)\n"
          "    d['face'] |= set(int(x) for x in m.cell_data['medial_face'][i])\n"
          "    d['edge'] |= set(int(x) for x in m.cell_data['medial_edge'][i])\n"
          "    d['primary'] += int(np.sum(m.cell_data['primary'][i]))\n"
          "    d['solid'] |= set(int(x) for x in m.cell_data['solid'][i])\n"
          "    if c.type == 'triangle':\n"
          "        p = m.points[c.data]\n"
          "        d['area'] = float(np.sum(np.linalg.norm(np.cross(p[:,1]-p[:,0], p[:,2]-p[:,0]), axis=1)) / 2)\n"
          "for d in r['blocks'].values():\n"
          "    for k in ('face', 'edge', 'solid'): d[k] = sorted(d[k])\n"
          "json.dump(r, open(sys.argv[2], 'w'))\n";
  }
  const std::string cmd = "/usr/bin/python3 '" + script.string() + "' '" + vtu.string() + "' '" + out.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(out);
  const json r = json::parse(in);
  EXPECT_EQ(r.at("points").get<std::size_t>(), nodes);
  EXPECT_DOUBLE_EQ(r.at("radius")[0].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(r.at("radius")[1].get<double>(), 0.5);
  const json& tri = r.at("blocks").at("triangle");
  const json& line = r.at("blocks").at("line");
  EXPECT_EQ(tri.at("n").get<std::size_t>(), triangles);
  EXPECT_EQ(line.at("n").get<std::size_t>(), segments);
  EXPECT_EQ(tri.at("face").size(), 13u);
  EXPECT_EQ(tri.at("edge"), json::array({-1}));
  EXPECT_EQ(line.at("face"), json::array({-1}));
  EXPECT_EQ(line.at("edge").size(), 12u);
  EXPECT_EQ(tri.at("primary").get<std::size_t>(), b.mo.faces[b.primary_face].triangles.size());
  EXPECT_EQ(tri.at("solid"), json::array({1}));
  double area = 0;
  for (std::size_t f = 0; f < b.mo.faces.size(); ++f) area += toolkit::face_area(b.mo, static_cast<int>(f));
  EXPECT_NEAR(tri.at("area").get<double>(), area, 1e-9);
  fs::remove_all(dir);
}

TEST(MedialVtu, BadTriangleIsInvalidArgumentAndNoFile) {
  auto b = test::make_box_medial(4, 3, 1, 2, 2);
  b.mo.faces[3].triangles.push_back({0, 1, 999});
  const fs::path p = fs::temp_directory_path() / ("medmesh-vtu-bad-" + std::to_string(::getpid()) + ".vtu");
  EXPECT_THROW(write_medial_vtu(p.string(), {&b.mo}), InvalidArgument);
  EXPECT_FALSE(fs::exists(p));
}

}  // namespace
}  // namespace medmesh
