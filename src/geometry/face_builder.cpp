#include "geometry/face_builder.hpp"

#include <cmath>
#include <sstream>

#include "core/errors.hpp"

namespace medmesh {

Face build_face(const std::vector<LoopInput>& loops, const std::string& source,
                std::vector<std::string>* warnings) {
  Face face;
  face.source = source;
  if (loops.empty()) throw InputError(source + ": the face has no loops");
  int next_vertex = 0, next_edge = 0;
  std::size_t total = 0;
  for (const LoopInput& in : loops) total += in.points.size();
  face.vertices.reserve(total);
  face.edges.reserve(total);  // ObjectEdge is large: no reallocation copies
  for (std::size_t li = 0; li < loops.size(); ++li) {
    const LoopInput& in = loops[li];
    if (!in.bulges.empty() && in.bulges.size() != in.points.size()) {
      std::ostringstream m;
      m << source << ": loop " << li << " has " << in.points.size() << " points but " << in.bulges.size()
        << " bulges";
      throw InputError(m.str());
    }
    std::vector<Vec2> pts;
    std::vector<double> bul;
    for (std::size_t i = 0; i < in.points.size(); ++i) {
      Vec2 p = in.points[i];
      double b = in.bulges.empty() ? 0.0 : in.bulges[i];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(b)) {
        std::ostringstream m;
        m << source << ": loop " << li << " point " << i << " has a non-finite value";
        throw InputError(m.str());
      }
      if (!pts.empty() && pts.back() == p) {
        if (warnings) {
          std::ostringstream m;
          m << source << ": loop " << li << " point " << i << " repeats the previous point; dropped";
          warnings->push_back(m.str());
        }
        // The bulge of the dropped point's piece is the one that matters (the previous piece has length 0).
        bul.back() = b;
        continue;
      }
      pts.push_back(p);
      bul.push_back(b);
    }
    while (pts.size() > 1 && pts.back() == pts.front()) {
      if (warnings) {
        std::ostringstream m;
        m << source << ": loop " << li << " ends on its first point; the repeat is dropped";
        warnings->push_back(m.str());
      }
      pts.pop_back();
      bul.pop_back();
    }
    bool has_arc = false;
    for (double b : bul) has_arc = has_arc || b != 0;
    std::size_t need = has_arc ? 2 : 3;
    if (pts.size() < need) {
      std::ostringstream m;
      m << source << ": loop " << li << " has " << pts.size() << " distinct point" << (pts.size() == 1 ? "" : "s")
        << ", needs at least " << need;
      throw InputError(m.str());
    }
    Loop loop;
    int first_vertex = static_cast<int>(face.vertices.size());
    for (const Vec2& p : pts) face.vertices.push_back({next_vertex++, p});
    for (std::size_t i = 0; i < pts.size(); ++i) {
      ObjectEdge e;
      e.id = next_edge++;
      e.v0 = first_vertex + static_cast<int>(i);
      e.v1 = first_vertex + static_cast<int>((i + 1) % pts.size());
      e.param0 = 0;
      e.param1 = 1;
      Vec2 a = pts[i], b = pts[(i + 1) % pts.size()];
      double bulge = bul[i];
      if (bulge != 0) {
        double theta = 4 * std::atan(bulge);
        double c = dist(a, b);
        Vec2 u = (b - a) / c;
        e.kind = CurveKind::Arc;
        e.curve_name = "arc";
        e.radius = c / (2 * std::fabs(std::sin(theta / 2)));
        e.center = (a + b) * 0.5 + perp(u) * (0.5 * c / std::tan(theta / 2));
        e.angle0 = std::atan2(a.y - e.center.y, a.x - e.center.x);
        e.sweep = theta;
      }
      loop.edges.push_back(static_cast<int>(face.edges.size()));
      face.edges.push_back(e);
    }
    face.loops.push_back(loop);
  }
  face.normalise();
  return face;
}

}  // namespace medmesh
