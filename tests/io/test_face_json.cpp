// The JSON face format: parsing, normalisation, ids, and every kind of bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>
#include <unistd.h>
#include <vector>

#include "core/errors.hpp"
#include "io/face_json.hpp"
#include "support/error_checks.hpp"

namespace medmesh {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

using testing::input_error;

std::string parse_error(const std::string& text) {
  return input_error([&] { parse_face_json(text, "face.json"); });
}

// A folder of this process's test files, removed at exit.
std::filesystem::path temp_dir() {
  struct Dir {
    std::filesystem::path path;
    Dir() : path(std::filesystem::temp_directory_path() / ("medmesh_face_json_" + std::to_string(::getpid()))) {
      std::filesystem::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

const char* kSquare = R"({"loops": [{"points": [[0, 0], [1, 0], [1, 1], [0, 1]]}]})";

TEST(FaceJson, ValidSquare) {
  Face f = parse_face_json(kSquare, "square.json");
  ASSERT_EQ(f.loops.size(), 1u);
  EXPECT_EQ(f.vertices.size(), 4u);
  ASSERT_EQ(f.edges.size(), 4u);
  for (const auto& e : f.edges) EXPECT_EQ(e.kind, CurveKind::Line);
  EXPECT_DOUBLE_EQ(f.area(), 1.0);
  EXPECT_EQ(f.source, "square.json");
}

TEST(FaceJson, BulgeOneIsASemicircle) {
  // A D shape: the straight piece (0,0)-(2,0), then bulge 1 from (2,0) back to (0,0): a
  // counter-clockwise semicircle of radius 1 about (1, 0).
  Face f = parse_face_json(R"({"loops": [{"points": [[0, 0], [2, 0]], "bulges": [0, 1]}]})", "d.json");
  ASSERT_EQ(f.edges.size(), 2u);
  const ObjectEdge* arc = nullptr;
  for (const auto& e : f.edges)
    if (e.kind == CurveKind::Arc) arc = &e;
  ASSERT_NE(arc, nullptr);
  EXPECT_EQ(arc->id, 1);
  EXPECT_NEAR(arc->radius, 1.0, 1e-15);
  EXPECT_NEAR(arc->center.x, 1.0, 1e-15);
  EXPECT_NEAR(arc->center.y, 0.0, 1e-15);
  EXPECT_NEAR(std::fabs(arc->sweep), kPi, 1e-15);
  Vec2 top = arc->point_at(f, 0.5);
  EXPECT_NEAR(top.x, 1.0, 1e-14);
  EXPECT_NEAR(top.y, 1.0, 1e-14);
  EXPECT_NEAR(f.area(), kPi / 2, 1e-14);
}

TEST(FaceJson, TwoBulgesOfOneMakeACircle) {
  Face f = parse_face_json(R"({"loops": [{"points": [[-3, 0], [3, 0]], "bulges": [1, 1]}]})", "circle.json");
  for (const auto& e : f.edges) {
    EXPECT_EQ(e.kind, CurveKind::Arc);
    EXPECT_NEAR(e.radius, 3.0, 1e-14);
    EXPECT_NEAR(norm(e.center), 0.0, 1e-14);
  }
  EXPECT_NEAR(f.area(), 9 * kPi, 1e-12);
}

TEST(FaceJson, ClockwiseOuterLoopIsReversed) {
  // Outer loop given clockwise, hole given counter-clockwise: normalised to the opposite.
  Face f = parse_face_json(R"({"loops": [
      {"points": [[0, 0], [0, 4], [4, 4], [4, 0]]},
      {"points": [[1, 1], [2, 1], [2, 2], [1, 2]]}]})",
                           "cw.json");
  EXPECT_GT(f.loop_area(0), 0);
  EXPECT_DOUBLE_EQ(f.loop_area(0), 16.0);
  EXPECT_LT(f.loop_area(1), 0);
  EXPECT_DOUBLE_EQ(f.area(), 15.0);
  // Every loop is a chain in loop order, with the interior on the left.
  for (const Loop& l : f.loops)
    for (std::size_t k = 0; k < l.edges.size(); ++k)
      EXPECT_EQ(f.edges[l.edges[k]].v1, f.edges[l.edges[(k + 1) % l.edges.size()]].v0);
  EXPECT_TRUE(f.contains({0.5, 0.5}));
  EXPECT_FALSE(f.contains({1.5, 1.5}));
}

TEST(FaceJson, IdsAreNumberedInFileOrder) {
  const std::vector<Vec2> pts{{0, 0}, {4, 0}, {4, 4}, {0, 4}, {1, 1}, {1, 2}, {2, 2}, {2, 1}};
  Face f = parse_face_json(R"({"loops": [
      {"points": [[0, 0], [4, 0], [4, 4], [0, 4]]},
      {"points": [[1, 1], [1, 2], [2, 2], [2, 1]]}]})",
                           "ids.json");
  ASSERT_EQ(f.vertices.size(), 8u);
  for (int id = 0; id < 8; ++id) EXPECT_EQ(f.vertices[f.vertex_index(id)].p, pts[id]) << "vertex " << id;
  // Edge i of a loop joins its points i and i+1 (in either direction after normalisation).
  const int first[] = {0, 0, 0, 0, 4, 4, 4, 4};
  for (int id = 0; id < 8; ++id) {
    const ObjectEdge& e = f.edges[f.edge_index(id)];
    int a = f.vertices[e.v0].id, b = f.vertices[e.v1].id;
    int next = first[id] + (id - first[id] + 1) % 4;
    EXPECT_TRUE((a == id && b == next) || (a == next && b == id)) << "edge " << id;
  }
}

TEST(FaceJson, DuplicatePointsAreDroppedWithWarnings) {
  std::vector<std::string> warnings;
  Face f = parse_face_json(R"({"loops": [{"points": [[0, 0], [1, 0], [1, 0], [1, 1], [0, 1], [0, 0]]}]})",
                           "dup.json", &warnings);
  EXPECT_EQ(f.vertices.size(), 4u);
  EXPECT_EQ(f.edges.size(), 4u);
  EXPECT_DOUBLE_EQ(f.area(), 1.0);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_THAT(warnings[0], HasSubstr("loop 0 point 2"));
  EXPECT_THAT(warnings[1], HasSubstr("first point"));
}

TEST(FaceJson, WrittenFaceReadsBackTheSame) {
  Face f = parse_face_json(R"({"loops": [
      {"points": [[0, 0], [6, 0], [6, 2], [0, 2]], "bulges": [0, 0.5, 0, -0.25]},
      {"points": [[2, 1], [3, 1]], "bulges": [1, 1]}]})",
                           "a.json");
  Face g = parse_face_json(face_to_json(f), "b.json");
  EXPECT_NEAR(g.area(), f.area(), 1e-12 * f.area());
  EXPECT_EQ(g.loops.size(), f.loops.size());
  EXPECT_EQ(g.edges.size(), f.edges.size());
}

// The usual layout is read by a strict fast reader, anything else by the general one (an extra
// key forces it): both give the same face, bit for bit, on numbers of every JSON form.
TEST(FaceJson, FastAndGeneralReadersAgree) {
  const std::string loops = R"("loops": [
      {"bulges": [0, 0.5, -0, 1e-3], "points": [[-0, 0], [6.25, -0.0], [6, 2E0], [0.1, 2.000000000000000000001]]},
      {"points": [[2.5, 1], [3, 1], [3, 1.5e0], [275e-2, 1.75E+0]]}])";
  for (const std::string& text : {"{" + loops + "}", "{\n\t" + loops + "  }\r\n"}) {
    std::vector<std::string> wf, wg;
    Face f = parse_face_json(text, "f.json", &wf);
    Face g = parse_face_json("{\"name\": \"x\", " + loops + "}", "f.json", &wg);
    ASSERT_EQ(f.vertices.size(), g.vertices.size());
    for (std::size_t i = 0; i < f.vertices.size(); ++i) {
      EXPECT_EQ(f.vertices[i].p.x, g.vertices[i].p.x);
      EXPECT_EQ(f.vertices[i].p.y, g.vertices[i].p.y);
      EXPECT_EQ(std::signbit(f.vertices[i].p.x), std::signbit(g.vertices[i].p.x));
    }
    ASSERT_EQ(f.edges.size(), g.edges.size());
    for (std::size_t i = 0; i < f.edges.size(); ++i) {
      EXPECT_EQ(f.edges[i].kind, g.edges[i].kind);
      EXPECT_EQ(f.edges[i].sweep, g.edges[i].sweep);
    }
    EXPECT_EQ(wf, wg);
  }
}

// ------------------------------------------------------------------ bad input

TEST(FaceJson, MalformedJsonIsRejected) {
  std::string m = parse_error(R"({"loops": [{"points": [[0, 0], [1, 0],, [1, 1]]}]})");
  EXPECT_THAT(m, HasSubstr("face.json"));
  EXPECT_THAT(m, HasSubstr("malformed JSON"));
  EXPECT_THAT(m, HasSubstr("byte 39"));
  EXPECT_EQ(m.find('\n'), std::string::npos);
}

TEST(FaceJson, MissingLoopsIsRejected) {
  EXPECT_THAT(parse_error(R"({"points": []})"), HasSubstr("missing \"loops\""));
  EXPECT_THAT(parse_error(R"([1, 2])"), HasSubstr("\"loops\""));
}

TEST(FaceJson, LoopWithoutPointsIsRejected) {
  EXPECT_THAT(parse_error(R"({"loops": [{"pts": [[0, 0], [1, 0], [1, 1]]}]})"),
              HasSubstr("loop 0 has no \"points\" array"));
}

TEST(FaceJson, NonNumericCoordinateIsRejected) {
  std::string m = parse_error(R"({"loops": [{"points": [[0, 0], [1, "x"], [1, 1]]}]})");
  EXPECT_THAT(m, HasSubstr("loop 0 point 1"));
  EXPECT_THAT(m, HasSubstr("not an array of 2 numbers"));
  EXPECT_THAT(parse_error(R"({"loops": [{"points": [[0, 0], [1, 0, 2], [1, 1]]}]})"), HasSubstr("loop 0 point 1"));
}

TEST(FaceJson, HugeNumberIsNonFinite) {
  std::string m = parse_error(R"({"loops": [{"points": [[0, 0], [1e400, 0], [1, 1]]}]})");
  EXPECT_THAT(m, HasSubstr("non-finite"));
  EXPECT_THAT(m, HasSubstr("1e400"));
  EXPECT_THAT(m, HasSubstr("byte"));
}

TEST(FaceJson, FewerThanThreePointsIsRejected) {
  std::string m = parse_error(R"({"loops": [{"points": [[0, 0], [1, 0]]}]})");
  EXPECT_THAT(m, HasSubstr("loop 0"));
  EXPECT_THAT(m, HasSubstr("at least 3"));
}

TEST(FaceJson, BulgesOfTheWrongLengthAreRejected) {
  EXPECT_THAT(parse_error(R"({"loops": [{"points": [[0, 0], [1, 0], [1, 1]], "bulges": [0, 0]}]})"),
              HasSubstr("3 points but 2 bulges"));
  EXPECT_THAT(parse_error(R"({"loops": [{"points": [[0, 0], [1, 0], [1, 1]], "bulges": [0, "a", 0]}]})"),
              HasSubstr("not an array of numbers"));
}

TEST(FaceJson, CollinearPointsHaveZeroArea) {
  std::string m = parse_error(R"({"loops": [{"points": [[0, 0], [1, 1], [2, 2]]}]})");
  EXPECT_THAT(m, HasSubstr("loop 0 has zero area"));
}

TEST(FaceJson, BowTieSelfIntersects) {
  std::string m = parse_error(R"({"loops": [{"points": [[0, 0], [2, 2], [2, 0], [0, 2]]}]})");
  EXPECT_THAT(m, HasSubstr("face.json: loop 0 self-intersects near (1, 1)"));
}

TEST(FaceJson, HoleOutsideTheOuterLoopIsRejected) {
  std::string m = parse_error(R"({"loops": [
      {"points": [[0, 0], [4, 0], [4, 4], [0, 4]]},
      {"points": [[5, 1], [6, 1], [6, 2], [5, 2]]}]})");
  EXPECT_THAT(m, HasSubstr("loop 1 (a hole) lies outside the outer loop"));
}

TEST(FaceJson, OverlappingHolesAreRejected) {
  std::string m = parse_error(R"({"loops": [
      {"points": [[0, 0], [10, 0], [10, 10], [0, 10]]},
      {"points": [[1, 1], [4, 1], [4, 4], [1, 4]]},
      {"points": [[3, 3], [6, 3], [6, 6], [3, 6]]}]})");
  EXPECT_THAT(m, HasSubstr("loops 1 and 2 (holes) overlap"));
}

TEST(FaceJson, MissingFileIsRejected) {
  std::string path = (temp_dir() / "no_such_face.json").string();
  std::string m = input_error([&] { read_face_json(path); });
  EXPECT_THAT(m, HasSubstr(path));
  EXPECT_THAT(m, HasSubstr("no such file"));
}

TEST(FaceJson, DirectoryIsUnreadable) {
  std::string path = temp_dir().string();
  std::string m = input_error([&] { read_face_json(path); });
  EXPECT_THAT(m, HasSubstr(path));
  EXPECT_THAT(m, HasSubstr("directory"));
}

TEST(FaceJson, FileIsReadWithItsNameAsSource) {
  std::string path = (temp_dir() / "square.json").string();
  std::ofstream(path) << kSquare;
  Face f = read_face_json(path);
  EXPECT_EQ(f.source, path);
  EXPECT_DOUBLE_EQ(f.area(), 1.0);
  std::ofstream(path) << R"({"loops": [{"points": [[0, 0], [2, 2], [2, 0], [0, 2]]}]})";
  EXPECT_THAT(input_error([&] { read_face_json(path); }), HasSubstr(path + ": loop 0 self-intersects"));
}

}  // namespace
}  // namespace medmesh
