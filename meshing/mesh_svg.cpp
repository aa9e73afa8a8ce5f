#include "meshing/mesh_svg.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "meshing/quality.hpp"

namespace medmesh::meshing {

std::string mesh_to_svg(const Mesh& m, int pixels) {
  Box2 b;
  for (const auto& p : m.nodes) b.add(p.xy());
  double w = b.hi.x - b.lo.x, h = b.hi.y - b.lo.y, pad = 0.03 * std::max(w, h);
  double vx = b.lo.x - pad, vy = -(b.hi.y + pad), vw = w + 2 * pad, vh = h + 2 * pad;
  double px = vw / pixels;
  std::ostringstream s;
  s.precision(9);
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\""
    << pixels << "\" height=\"" << std::max(1.0, std::round(pixels * vh / vw)) << "\" viewBox=\"" << vx << ' ' << vy
    << ' ' << vw << ' ' << vh << "\">\n<g transform=\"scale(1,-1)\" stroke-linejoin=\"round\">\n";
  // Edges between kernels: drawn after the cells.
  std::map<std::pair<int, int>, std::vector<int>> edge_kernels;
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    auto ids = m.cell(c);
    double q = cell_scaled_jacobian(m, c);
    // white at 1, red at <= 0.3
    double t = std::clamp((q - 0.3) / 0.7, 0.0, 1.0);
    int g = static_cast<int>(120 + 135 * t);
    s << "<path fill=\"rgb(255," << g << ',' << g << ")\" stroke=\"#555\" stroke-width=\"" << 0.6 * px << "\" d=\"";
    for (std::size_t i = 0; i < ids.size(); ++i) s << (i ? 'L' : 'M') << m.nodes[ids[i]].x << ' ' << m.nodes[ids[i]].y << ' ';
    s << "Z\"/>\n";
    for (std::size_t i = 0; i < ids.size(); ++i) {
      int a = ids[i], bb = ids[(i + 1) % ids.size()];
      edge_kernels[{std::min(a, bb), std::max(a, bb)}].push_back(m.cell_kernel[c]);
    }
  }
  s << "<path fill=\"none\" stroke=\"#1f4e79\" stroke-width=\"" << 1.6 * px << "\" d=\"";
  for (auto& [e, ks] : edge_kernels)
    if (ks.size() == 2 && ks[0] != ks[1])
      s << 'M' << m.nodes[e.first].x << ' ' << m.nodes[e.first].y << 'L' << m.nodes[e.second].x << ' ' << m.nodes[e.second].y << ' ';
  s << "\"/>\n<path fill=\"none\" stroke=\"#000\" stroke-width=\"" << 2.2 * px << "\" d=\"";
  for (std::size_t f = 0; f < m.num_facets(); ++f) {
    auto ids = m.facet(f);
    s << 'M' << m.nodes[ids[0]].x << ' ' << m.nodes[ids[0]].y << 'L' << m.nodes[ids[1]].x << ' ' << m.nodes[ids[1]].y << ' ';
  }
  s << "\"/>\n</g>\n</svg>\n";
  return s.str();
}

}  // namespace medmesh::meshing
