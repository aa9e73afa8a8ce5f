#include "subdivide/mapped_recognition.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

namespace medmesh::subdivide {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// Corners of each logical edge, in MappedSpec::edges order.
constexpr int kEdgeCorners[12][2] = {{0, 1}, {3, 2}, {4, 5}, {7, 6}, {0, 3}, {1, 2},
                                     {4, 7}, {5, 6}, {0, 4}, {1, 5}, {3, 7}, {2, 6}};
// Corners of each logical side, in MappedSpec::faces order.
constexpr int kFaceCorners[6][4] = {{0, 3, 7, 4}, {1, 2, 6, 5}, {0, 1, 5, 4},
                                    {3, 2, 6, 7}, {0, 1, 2, 3}, {4, 5, 6, 7}};

// Unit tangent of edge e leaving vertex v (from its polyline; the chord if it has no interior point).
Vec3 tangent_from(const SolidEdge& e, int v, const std::map<int, Vec3>& point) {
  const auto& pl = e.polyline;
  Vec3 d;
  if (pl.size() >= 2)
    d = v == e.v0 ? pl[1] - pl[0] : pl[pl.size() - 2] - pl.back();
  else
    d = point.at(v == e.v0 ? e.v1 : e.v0) - point.at(v);
  const double n = norm(d);
  return n > 0 ? d / n : d;
}

}  // namespace

MappedRecognition recognise_mapped(const Solid& s, const MappedRecognitionOptions& options) {
  MappedRecognition r;
  auto fail = [&](std::string why) {
    r.reason = std::move(why);
    return r;
  };
  if (s.vertices.size() != 8 || s.edges.size() != 12 || s.faces.size() != 6)
    return fail("not a logical cube: " + std::to_string(s.vertices.size()) + " vertices, " +
                std::to_string(s.edges.size()) + " edges, " + std::to_string(s.faces.size()) +
                " faces (a cube has 8, 12, 6)");
  std::map<int, Vec3> point;
  for (const SolidVertex& v : s.vertices) point[v.id] = v.point;
  std::map<std::pair<int, int>, int> edge_between;  // (lower vertex id, higher) -> edge index
  std::map<int, std::vector<int>> neighbours;
  for (std::size_t i = 0; i < s.edges.size(); ++i) {
    const SolidEdge& e = s.edges[i];
    if (e.v0 < 0 || e.v1 < 0 || e.v0 == e.v1 || !point.count(e.v0) || !point.count(e.v1))
      return fail("not a logical cube: edge " + std::to_string(e.id) + " is closed or has no end vertices");
    if (e.faces.size() != 2 || e.faces[0] == e.faces[1])
      return fail("not a logical cube: edge " + std::to_string(e.id) + " is a seam");
    const auto key = std::minmax(e.v0, e.v1);
    if (!edge_between.emplace(std::pair{key.first, key.second}, static_cast<int>(i)).second)
      return fail("not a logical cube: two edges join vertices " + std::to_string(key.first) + " and " +
                  std::to_string(key.second));
    neighbours[e.v0].push_back(e.v1);
    neighbours[e.v1].push_back(e.v0);
  }
  for (const auto& [v, n] : neighbours)
    if (n.size() != 3)
      return fail("not a logical cube: vertex " + std::to_string(v) + " has " + std::to_string(n.size()) +
                  " edges (3 at every corner of a cube)");
  std::map<std::set<int>, int> face_of_corners;
  for (const SolidFace& f : s.faces) {
    if (f.edges.size() != 4 || f.vertices.size() != 4)
      return fail("not a logical cube: face " + std::to_string(f.id) + " has " + std::to_string(f.edges.size()) +
                  " edges (4 on every side of a cube)");
    face_of_corners[std::set<int>(f.vertices.begin(), f.vertices.end())] = f.id;
  }
  auto edge_index = [&](int a, int b) {
    const auto it = edge_between.find(std::minmax(a, b));
    return it == edge_between.end() ? -1 : it->second;
  };
  auto tangent = [&](int from, int to) {
    return tangent_from(s.edges[static_cast<std::size_t>(edge_index(from, to))], from, point);
  };

  // Corner 0: the smallest vertex id; its neighbours give corners 1, 3, 4 (right-handed).
  std::array<int, 8> c{};
  c.fill(-1);
  c[0] = neighbours.begin()->first;
  const auto& n0 = neighbours.begin()->second;
  c[1] = n0[0], c[3] = n0[1], c[4] = n0[2];
  if (dot(cross(tangent(c[0], c[1]), tangent(c[0], c[3])), tangent(c[0], c[4])) < 0) std::swap(c[1], c[3]);
  // The fourth corner of the side through three known corners.
  auto fourth = [&](int a, int b, int d) {
    for (const auto& [corners, id] : face_of_corners)
      if (corners.count(a) && corners.count(b) && corners.count(d))
        for (int v : corners)
          if (v != a && v != b && v != d) return v;
    return -1;
  };
  c[2] = fourth(c[0], c[1], c[3]);
  c[5] = fourth(c[0], c[1], c[4]);
  c[7] = fourth(c[0], c[3], c[4]);
  for (const auto& [v, n] : neighbours)
    if (std::find(c.begin(), c.end(), v) == c.end()) c[6] = v;
  if (std::set<int>(c.begin(), c.end()).size() != 8 || *std::min_element(c.begin(), c.end()) < 0)
    return fail("not a logical cube: its sides do not close around the corners");

  MappedSpec& spec = r.spec;
  spec.corners = c;
  for (int k = 0; k < 12; ++k) {
    const int e = edge_index(c[static_cast<std::size_t>(kEdgeCorners[k][0])], c[static_cast<std::size_t>(kEdgeCorners[k][1])]);
    if (e < 0) return fail("not a logical cube: no edge between two corners of one side");
    spec.edges[static_cast<std::size_t>(k)] = s.edges[static_cast<std::size_t>(e)].id;
  }
  for (int f = 0; f < 6; ++f) {
    std::set<int> corners;
    for (int k = 0; k < 4; ++k) corners.insert(c[static_cast<std::size_t>(kFaceCorners[f][k])]);
    const auto it = face_of_corners.find(corners);
    if (it == face_of_corners.end()) return fail("not a logical cube: no face through the four corners of a side");
    spec.faces[static_cast<std::size_t>(f)] = it->second;
  }
  if (std::set<int>(spec.faces.begin(), spec.faces.end()).size() != 6)
    return fail("not a logical cube: two sides are the same face");

  // Near-right corners: the three angles between the edges at every corner and every dihedral.
  double worst = 0;
  std::string where;
  for (int v : c) {
    const auto& n = neighbours.at(v);
    for (int a = 0; a < 3; ++a)
      for (int b = a + 1; b < 3; ++b) {
        const double angle = std::acos(std::clamp(dot(tangent(v, n[static_cast<std::size_t>(a)]),
                                                      tangent(v, n[static_cast<std::size_t>(b)])), -1.0, 1.0));
        const double dev = std::abs(angle * kDeg - 90);
        if (dev > worst) worst = dev, where = "the corner at vertex " + std::to_string(v);
      }
  }
  for (const SolidEdge& e : s.edges) {
    const double dev = std::abs(e.dihedral * kDeg - 90);
    if (dev > worst) worst = dev, where = "the dihedral angle along edge " + std::to_string(e.id);
  }
  spec.worst_corner_deviation_degrees = worst;
  if (worst > options.max_corner_deviation_degrees) {
    return fail("a logical cube, but " + where + " is " + std::to_string(static_cast<int>(std::lround(worst))) +
                " degrees from a right angle (at most " +
                std::to_string(static_cast<int>(options.max_corner_deviation_degrees)) + ")");
  }
  r.mappable = true;
  return r;
}

}  // namespace medmesh::subdivide
