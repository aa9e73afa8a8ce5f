// The medial JSON writer (io/medial_json.hpp) on medial objects built by hand, whose every
// number is known exactly; and write_file_atomic (io/atomic_file.hpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/errors.hpp"
#include "geometry/face_builder.hpp"
#include "io/atomic_file.hpp"
#include "io/medial_json.hpp"

namespace medmesh {
namespace {

using nlohmann::json;
constexpr double kEps = 1e-9;

MedialVertex vertex(Vec2 p, double r, std::vector<ObjectRef> defining) {
  MedialVertex v;
  v.point = Vec3(p);
  v.radius = r;
  v.defining = std::move(defining);
  return v;
}

ObjectRef edge_ref(int id) { return {EntityKind::Edge, id}; }

// Joins v0 -> v1 by a straight medial edge with exact end samples.
int add_line_edge(MedialObject& mo, int v0, int v1, bool primary, std::vector<ObjectRef> defining) {
  MedialEdge e;
  e.v0 = v0;
  e.v1 = v1;
  e.primary = primary;
  e.kind = BisectorKind::Line;
  e.defining = std::move(defining);
  e.geometry = {{mo.vertices[v0].point, mo.vertices[v0].radius}, {mo.vertices[v1].point, mo.vertices[v1].radius}};
  mo.edges.push_back(e);
  const int id = static_cast<int>(mo.edges.size()) - 1;
  mo.vertices[v0].edges.push_back(id);
  mo.vertices[v1].edges.push_back(id);
  return id;
}

void add_touching(MedialObject& mo, int v, ObjectRef entity, Vec2 p) {
  TouchingPoint t;
  t.entity = entity;
  t.point = Vec3(p);
  mo.vertices[v].touching.push_back(t);
}

// Rectangle 4 x 2, edges 0 bottom, 1 right, 2 top, 3 left (build_face numbers from 0 in input
// order). Its medial axis: the primary segment (1, 1)-(3, 1) of radius 1 between bottom and top,
// and four flaps from its ends to the corners, radius falling linearly from 1 to 0.
MedialObject rectangle_medial() {
  auto face = std::make_shared<const Face>(build_face({{{{0, 0}, {4, 0}, {4, 2}, {0, 2}}, {}}}, "rectangle"));
  MedialObject mo;
  mo.dimension = 2;
  mo.face = face;
  mo.tolerance = 1e-12;
  const ObjectRef bottom = edge_ref(0), right = edge_ref(1), top = edge_ref(2), left = edge_ref(3);
  mo.vertices.push_back(vertex({1, 1}, 1, {left, bottom, top}));   // 0
  mo.vertices.push_back(vertex({3, 1}, 1, {right, bottom, top}));  // 1
  mo.vertices.push_back(vertex({0, 0}, 0, {{EntityKind::Vertex, 0}}));  // 2
  mo.vertices.push_back(vertex({4, 0}, 0, {{EntityKind::Vertex, 1}}));  // 3
  mo.vertices.push_back(vertex({4, 2}, 0, {{EntityKind::Vertex, 2}}));  // 4
  mo.vertices.push_back(vertex({0, 2}, 0, {{EntityKind::Vertex, 3}}));  // 5
  add_touching(mo, 0, left, {0, 1});
  add_touching(mo, 0, bottom, {1, 0});
  add_touching(mo, 0, top, {1, 2});
  add_touching(mo, 1, right, {4, 1});
  add_touching(mo, 1, bottom, {3, 0});
  add_touching(mo, 1, top, {3, 2});
  for (int c = 0; c < 4; ++c) add_touching(mo, 2 + c, {EntityKind::Vertex, c}, mo.vertices[2 + c].point.xy());
  add_line_edge(mo, 0, 1, true, {bottom, top});    // 0
  add_line_edge(mo, 0, 2, false, {left, bottom});  // 1
  add_line_edge(mo, 1, 3, false, {bottom, right}); // 2
  add_line_edge(mo, 1, 4, false, {right, top});    // 3
  add_line_edge(mo, 0, 5, false, {top, left});     // 4
  mo.build_index();
  return mo;
}

json parse(const std::string& text) {
  json doc = json::parse(text);  // throws (and fails the test) on invalid JSON
  return doc;
}

void expect_point(const json& p, Vec2 q, const std::string& what) {
  ASSERT_TRUE(p.is_array()) << what;
  ASSERT_GE(p.size(), 2u) << what;
  EXPECT_NEAR(p[0].get<double>(), q.x, kEps) << what;
  EXPECT_NEAR(p[1].get<double>(), q.y, kEps) << what;
}

TEST(MedialJson, DocumentHasEveryRequiredKey) {
  const MedialObject mo = rectangle_medial();
  const json summary = {{"input", "rectangle"}, {"medial_edges", 5}};
  const json doc = parse(medial_to_json(mo, summary));

  EXPECT_EQ(doc.at("format"), "medmesh-medial");
  EXPECT_EQ(doc.at("version"), 1);
  EXPECT_EQ(doc.at("dimension"), 2);
  EXPECT_EQ(doc.at("summary"), summary);

  const json& object = doc.at("object");
  ASSERT_EQ(object.at("vertices").size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const json& v = object["vertices"][i];
    EXPECT_EQ(v.at("id"), mo.face->vertices[i].id);
    expect_point(v.at("point"), mo.face->vertices[i].p, "object vertex");
  }
  ASSERT_EQ(object.at("edges").size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const json& e = object["edges"][i];
    const ObjectEdge& fe = mo.face->edges[i];
    EXPECT_EQ(e.at("id"), fe.id);
    ASSERT_EQ(e.at("vertices").size(), 2u);
    EXPECT_EQ(e["vertices"][0], mo.face->vertices[fe.v0].id);
    EXPECT_EQ(e["vertices"][1], mo.face->vertices[fe.v1].id);
    EXPECT_EQ(e.at("curve"), "line");
    const json& poly = e.at("polyline");
    ASSERT_GE(poly.size(), 2u);
    expect_point(poly.front(), mo.face->vertices[fe.v0].p, "polyline start");
    expect_point(poly.back(), mo.face->vertices[fe.v1].p, "polyline end");
  }
  ASSERT_EQ(object.at("loops").size(), 1u);
  EXPECT_EQ(object["loops"][0], json::array({0, 1, 2, 3}));

  const json& medial = doc.at("medial");
  ASSERT_EQ(medial.at("vertices").size(), mo.vertices.size());
  for (std::size_t i = 0; i < mo.vertices.size(); ++i) {
    const json& v = medial["vertices"][i];
    EXPECT_EQ(v.at("id"), static_cast<int>(i));
    expect_point(v.at("point"), mo.vertices[i].point.xy(), "medial vertex");
    EXPECT_NEAR(v.at("radius").get<double>(), mo.vertices[i].radius, kEps);
    ASSERT_EQ(v.at("defining").size(), mo.vertices[i].defining.size());
    for (std::size_t k = 0; k < mo.vertices[i].defining.size(); ++k) {
      EXPECT_EQ(v["defining"][k].at("kind"), std::string(to_string(mo.vertices[i].defining[k].kind)));
      EXPECT_EQ(v["defining"][k].at("id"), mo.vertices[i].defining[k].id);
    }
    ASSERT_EQ(v.at("touching").size(), mo.vertices[i].touching.size());
    for (std::size_t k = 0; k < mo.vertices[i].touching.size(); ++k)
      expect_point(v["touching"][k], mo.vertices[i].touching[k].point.xy(), "touching point");
    EXPECT_EQ(v.at("edges").get<std::vector<int>>(), mo.vertices[i].edges);
  }

  ASSERT_EQ(medial.at("edges").size(), mo.edges.size());
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    const json& e = medial["edges"][i];
    const MedialEdge& me = mo.edges[i];
    for (const char* key : {"id", "vertices", "primary", "kind", "length", "min_radius", "max_radius",
                            "aspect_ratio", "taper", "max_taper_rate", "defining", "samples"})
      EXPECT_TRUE(e.contains(key)) << "medial edge " << i << " lacks " << key;
    EXPECT_EQ(e["id"], static_cast<int>(i));
    EXPECT_EQ(e["vertices"], json::array({me.v0, me.v1}));
    EXPECT_EQ(e["primary"], me.primary);
    EXPECT_EQ(e["kind"], "line");
    ASSERT_EQ(e["defining"].size(), 2u);
    EXPECT_EQ(e["defining"][0]["kind"], "edge");
    EXPECT_EQ(e["defining"][0]["id"], me.defining[0].id);
    EXPECT_EQ(e["defining"][1]["id"], me.defining[1].id);

    // Samples run from the first vertex to the second, both included.
    const json& s = e["samples"];
    ASSERT_GE(s.size(), 2u);
    for (const json& p : s) ASSERT_EQ(p.size(), 3u);
    expect_point(s.front(), mo.vertices[me.v0].point.xy(), "first sample");
    expect_point(s.back(), mo.vertices[me.v1].point.xy(), "last sample");
    EXPECT_NEAR(s.front()[2].get<double>(), mo.vertices[me.v0].radius, kEps);
    EXPECT_NEAR(s.back()[2].get<double>(), mo.vertices[me.v1].radius, kEps);
  }

  // Exact values: the primary edge has length 2 and radius 1 throughout.
  const json& e0 = medial["edges"][0];
  EXPECT_NEAR(e0["length"].get<double>(), 2.0, kEps);
  EXPECT_NEAR(e0["min_radius"].get<double>(), 1.0, kEps);
  EXPECT_NEAR(e0["max_radius"].get<double>(), 1.0, kEps);
  EXPECT_NEAR(e0["aspect_ratio"].get<double>(), 0.5, kEps);
  EXPECT_NEAR(e0["taper"].get<double>(), 1.0, kEps);
  EXPECT_NEAR(e0["max_taper_rate"].get<double>(), 0.0, kEps);
  for (const json& p : e0["samples"]) EXPECT_NEAR(p[2].get<double>(), 1.0, kEps);
  // A flap: length sqrt 2, radius 1 -> 0, mean radius 1/2, dr/ds = 1/sqrt 2, taper 0.
  const json& e1 = medial["edges"][1];
  EXPECT_NEAR(e1["length"].get<double>(), std::sqrt(2.0), kEps);
  EXPECT_NEAR(e1["min_radius"].get<double>(), 0.0, kEps);
  EXPECT_NEAR(e1["max_radius"].get<double>(), 1.0, kEps);
  EXPECT_NEAR(e1["aspect_ratio"].get<double>(), 0.5 / std::sqrt(2.0), kEps);
  EXPECT_NEAR(e1["taper"].get<double>(), 0.0, kEps);
  EXPECT_NEAR(e1["max_taper_rate"].get<double>(), 1.0 / std::sqrt(2.0), 1e-6);
  // Every flap sample is on the diagonal y = x with radius = its distance to the corner's sides.
  for (const json& p : e1["samples"]) {
    const double x = p[0].get<double>(), y = p[1].get<double>(), r = p[2].get<double>();
    EXPECT_NEAR(x, y, kEps);
    EXPECT_NEAR(r, std::min(x, y), kEps);
  }
}

TEST(MedialJson, SampleStepBoundsTheSpacing) {
  const MedialObject mo = rectangle_medial();
  for (double step : {0.5, 0.1, 0.03}) {
    MedialJsonOptions o;
    o.sample_step = step;
    const json doc = parse(medial_to_json(mo, nullptr, o));
    EXPECT_TRUE(doc.at("summary").is_null());
    const json& s = doc["medial"]["edges"][0]["samples"];
    ASSERT_GE(s.size(), static_cast<std::size_t>(std::ceil(2.0 / step)) + 1);
    for (std::size_t k = 1; k < s.size(); ++k) {
      const double d = std::hypot(s[k][0].get<double>() - s[k - 1][0].get<double>(),
                                  s[k][1].get<double>() - s[k - 1][1].get<double>());
      EXPECT_LE(d, step * (1 + 1e-9));
      EXPECT_GT(d, 0.0);
    }
  }
  // The default step is 1% of the face diagonal (sqrt 20 here).
  const json doc = parse(medial_to_json(mo, nullptr));
  const json& s = doc["medial"]["edges"][0]["samples"];
  EXPECT_GE(s.size(), static_cast<std::size_t>(std::ceil(2.0 / (0.01 * std::sqrt(20.0)))) + 1);
  const json& poly = doc["object"]["edges"][0]["polyline"];  // bottom edge, length 4
  EXPECT_GE(poly.size(), static_cast<std::size_t>(std::ceil(4.0 / (0.01 * std::sqrt(20.0)))) + 1);
}

TEST(MedialJson, InfiniteAspectRatioIsNull) {
  MedialObject mo = rectangle_medial();
  // A zero-length edge at (2, 1) between bottom and top: aspect ratio radius / 0 = infinity.
  mo.vertices.push_back(vertex({2, 1}, 1, {edge_ref(0), edge_ref(2)}));
  mo.vertices.push_back(vertex({2, 1}, 1, {edge_ref(0), edge_ref(2)}));
  const int n = static_cast<int>(mo.vertices.size());
  add_line_edge(mo, n - 2, n - 1, true, {edge_ref(0), edge_ref(2)});
  mo.build_index();

  const std::string text = medial_to_json(mo, nullptr);
  EXPECT_EQ(text.find("Infinity"), std::string::npos);
  EXPECT_EQ(text.find("inf"), std::string::npos);
  EXPECT_EQ(text.find("NaN"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  const json doc = parse(text);
  const json& e = doc["medial"]["edges"].back();
  EXPECT_TRUE(e.at("aspect_ratio").is_null());
  EXPECT_NEAR(e.at("length").get<double>(), 0.0, kEps);
  for (const char* key : {"min_radius", "max_radius"}) EXPECT_NEAR(e.at(key).get<double>(), 1.0, kEps);
}

TEST(MedialJson, ArcEdgesArePolylinesOnTheCircle) {
  // Stadium: semicircles of radius 1 about (0, 0) and (4, 0); its medial axis is the segment
  // between the centres, radius 1, equidistant from the two straight sides.
  auto face = std::make_shared<const Face>(
      build_face({{{{0, -1}, {4, -1}, {4, 1}, {0, 1}}, {0, 1, 0, 1}}}, "stadium"));
  MedialObject mo;
  mo.face = face;
  mo.vertices.push_back(vertex({0, 0}, 1, {edge_ref(0), edge_ref(2), edge_ref(3)}));
  mo.vertices.push_back(vertex({4, 0}, 1, {edge_ref(0), edge_ref(2), edge_ref(1)}));
  add_line_edge(mo, 0, 1, true, {edge_ref(0), edge_ref(2)});
  mo.build_index();
  MedialJsonOptions o;
  o.sample_step = 10;  // coarse: arcs are then bounded by the 5 degree angle
  const json doc = parse(medial_to_json(mo, nullptr, o));
  const json& edges = doc["object"]["edges"];
  ASSERT_EQ(edges.size(), 4u);
  for (int i : {1, 3}) {
    const json& e = edges[i];
    EXPECT_EQ(e["curve"], "arc");
    const Vec2 c = i == 1 ? Vec2{4, 0} : Vec2{0, 0};
    const json& poly = e["polyline"];
    EXPECT_GE(poly.size(), 180u / 5u + 1u);
    for (const json& p : poly)
      EXPECT_NEAR(std::hypot(p[0].get<double>() - c.x, p[1].get<double>() - c.y), 1.0, 1e-12);
    for (std::size_t k = 1; k < poly.size(); ++k) {
      const double chord = std::hypot(poly[k][0].get<double>() - poly[k - 1][0].get<double>(),
                                      poly[k][1].get<double>() - poly[k - 1][1].get<double>());
      EXPECT_LE(chord, 2 * std::sin(0.5 * 5.0 * std::numbers::pi / 180.0) + 1e-12);
    }
  }
  EXPECT_EQ(edges[0]["curve"], "line");
  EXPECT_EQ(edges[0]["polyline"].size(), 2u);  // length 4 < step 10: just the ends
}

// ------------------------------------------------------------------ write_file_atomic

std::filesystem::path fresh_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("medmesh-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, WritesAndReplacesWithoutLeavingTemporaries) {
  const auto dir = fresh_dir("atomic");
  const auto path = dir / "out.json";
  write_file_atomic(path.string(), "first");
  EXPECT_EQ(slurp(path), "first");
  const std::string big(1 << 20, 'x');
  write_file_atomic(path.string(), big);
  EXPECT_EQ(slurp(path), big);
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);  // no "<path>.tmp-..." left behind
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, MissingFolderIsAnInputError) {
  const auto dir = fresh_dir("atomic-missing");
  const auto path = dir / "no" / "such" / "out.json";
  try {
    write_file_atomic(path.string(), "x");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("cannot write " + path.string() + ": ", 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  // A folder where the file should go is refused too, and left alone.
  std::filesystem::create_directories(dir / "taken");
  EXPECT_THROW(write_file_atomic((dir / "taken").string(), "x"), InputError);
  EXPECT_TRUE(std::filesystem::is_directory(dir / "taken"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace medmesh
