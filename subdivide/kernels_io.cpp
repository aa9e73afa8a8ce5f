#include "subdivide/kernels_io.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace medmesh::subdivide {

namespace {
nlohmann::json points_json(const std::vector<Vec2>& p) {
  nlohmann::json a = nlohmann::json::array();
  for (Vec2 q : p) a.push_back({q.x, q.y});
  return a;
}
}  // namespace

nlohmann::json kernels_to_json(const Subdivision2D& sd) {
  nlohmann::json j;
  j["format"] = "medmesh-kernels";
  j["version"] = 1;
  j["dimension"] = 2;
  j["face_area"] = sd.face->area();
  j["area"] = sd.total_area();
  nlohmann::json curves = nlohmann::json::array();
  for (std::size_t c = 0; c < sd.curves.size(); ++c) {
    const KernelCurve& cu = sd.curves[c];
    nlohmann::json o{{"id", c},
                     {"kind", cu.role == CurveRole::Cut ? "cut" : "boundary"},
                     {"length", cu.length},
                     {"kernels", {cu.kernels[0], cu.kernels[1]}}};
    if (cu.role == CurveRole::Boundary) o["edge"] = cu.object_edge;
    else o["reason"] = cu.reason;
    o["polyline"] = points_json(sd.use_polyline({static_cast<int>(c), false}));
    curves.push_back(std::move(o));
  }
  j["curves"] = std::move(curves);
  nlohmann::json ks = nlohmann::json::array();
  for (std::size_t k = 0; k < sd.kernels.size(); ++k) {
    const Kernel& K = sd.kernels[k];
    nlohmann::json o{{"id", k},
                     {"scheme", K.scheme == KernelSchemeHint::Mapped ? "mapped" : "midpoint"},
                     {"area", K.area},
                     {"centre", {K.centre.x, K.centre.y}}};
    nlohmann::json sides = nlohmann::json::array();
    for (int s = 0; s < K.num_sides(); ++s) {
      auto uses = K.side(s);
      bool all_cut = true, all_boundary = true;
      nlohmann::json cids = nlohmann::json::array(), edges = nlohmann::json::array();
      std::vector<Vec2> pl;
      for (const CurveUse& u : uses) {
        const KernelCurve& cu = sd.curves[u.curve];
        all_cut = all_cut && cu.role == CurveRole::Cut;
        all_boundary = all_boundary && cu.role == CurveRole::Boundary;
        cids.push_back(u.curve);
        if (cu.role == CurveRole::Boundary && (edges.empty() || edges.back() != cu.object_edge))
          edges.push_back(cu.object_edge);
        auto p = sd.use_polyline(u);
        pl.insert(pl.end(), pl.empty() ? p.begin() : p.begin() + 1, p.end());
      }
      // Every piece of the side: a boundary piece with its CAD edge, or a cut with the kernel across.
      nlohmann::json pieces = nlohmann::json::array();
      for (const CurveUse& u : uses) {
        const KernelCurve& cu = sd.curves[u.curve];
        if (cu.role == CurveRole::Boundary)
          pieces.push_back({{"curve", u.curve}, {"kind", "boundary"}, {"edge", cu.object_edge}});
        else
          pieces.push_back({{"curve", u.curve}, {"kind", "cut"}, {"neighbour", cu.kernels[u.reversed ? 0 : 1]}});
      }
      nlohmann::json so{{"kind", all_cut ? "cut" : all_boundary ? "boundary" : "mixed"},
                        {"curves", cids},
                        {"pieces", std::move(pieces)},
                        {"polyline", points_json(pl)}};
      if (!edges.empty()) so["edges"] = edges;
      if (all_cut) {  // the kernel across
        const KernelCurve& cu = sd.curves[uses.front().curve];
        so["neighbour"] = cu.kernels[uses.front().reversed ? 0 : 1];
      }
      sides.push_back(std::move(so));
    }
    o["sides"] = std::move(sides);
    o["polygon"] = points_json(sd.boundary_polygon(K.boundary));
    ks.push_back(std::move(o));
  }
  j["kernels"] = std::move(ks);
  return j;
}

std::string kernels_to_svg(const Subdivision2D& sd, int pixels) {
  Box2 b = sd.face->bbox();
  double w = b.hi.x - b.lo.x, h = b.hi.y - b.lo.y, pad = 0.04 * std::max(w, h);
  double vx = b.lo.x - pad, vy = -(b.hi.y + pad), vw = w + 2 * pad, vh = h + 2 * pad;
  double px = vw / pixels;  // one pixel in model units
  std::ostringstream s;
  s.precision(10);
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << pixels << "\" height=\""
    << std::max(1.0, std::round(pixels * vh / vw)) << "\" viewBox=\"" << vx << ' ' << vy << ' ' << vw << ' ' << vh
    << "\">\n<g transform=\"scale(1,-1)\">\n";
  for (std::size_t k = 0; k < sd.kernels.size(); ++k) {
    const Kernel& K = sd.kernels[k];
    auto poly = sd.boundary_polygon(K.boundary);
    s << "<path fill=\"" << (K.scheme == KernelSchemeHint::Mapped ? "#cfe3f7" : "#f7e3c5")
      << "\" stroke=\"none\" d=\"";
    for (std::size_t i = 0; i < poly.size(); ++i) s << (i ? 'L' : 'M') << poly[i].x << ' ' << poly[i].y << ' ';
    s << "Z\"><title>kernel " << k << " (" << K.num_sides() << " sides)</title></path>\n";
  }
  for (std::size_t c = 0; c < sd.curves.size(); ++c) {
    const KernelCurve& cu = sd.curves[c];
    auto p = sd.use_polyline({static_cast<int>(c), false});
    s << "<polyline fill=\"none\" stroke=\"" << (cu.role == CurveRole::Cut ? "#c0392b" : "#000000")
      << "\" stroke-width=\"" << (cu.role == CurveRole::Cut ? 1.5 : 2.0) * px << "\" points=\"";
    for (Vec2 q : p) s << q.x << ',' << q.y << ' ';
    s << "\"/>\n";
  }
  for (const Kernel& K : sd.kernels)
    for (int c : K.corners) {
      Vec2 q = sd.nodes[sd.use_start(K.boundary[c])].p;
      q = q + (K.centre - q) * 0.06;  // inside the kernel, so corners of neighbours stay apart
      s << "<circle cx=\"" << q.x << "\" cy=\"" << q.y << "\" r=\"" << 3 * px << "\" fill=\"#2c3e50\"/>\n";
    }
  s << "</g>\n";
  for (std::size_t k = 0; k < sd.kernels.size(); ++k)
    s << "<text x=\"" << sd.kernels[k].centre.x << "\" y=\"" << -sd.kernels[k].centre.y << "\" font-size=\""
      << 12 * px << "\" text-anchor=\"middle\" fill=\"#555\">" << k << "</text>\n";
  s << "</svg>\n";
  return s.str();
}

}  // namespace medmesh::subdivide
