#include "io/medial_svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <locale>
#include <numbers>
#include <sstream>

#include "toolkit/toolkit.hpp"

namespace medmesh {
namespace {

constexpr double kPi = std::numbers::pi;

// Coordinates are written with y negated so that +y points up in the picture; text stays upright
// because no mirroring transform is used.
struct Writer {
  std::ostringstream s;
  Writer() {
    s.imbue(std::locale::classic());
    s.precision(9);
  }
  Writer& xy(Vec2 p) {
    s << p.x << ',' << 0.0 - p.y;
    return *this;
  }
};

std::string colour(double t) {
  // Blue (small radius) through cyan, green, yellow to red (large), a "jet"-like ramp.
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0, 1.0);
  auto ramp = [&](double c) { return std::clamp(1.5 - std::fabs(4.0 * t - c), 0.0, 1.0); };
  const int r = static_cast<int>(std::lround(255 * ramp(3.0)));
  const int g = static_cast<int>(std::lround(255 * ramp(2.0)));
  const int b = static_cast<int>(std::lround(255 * ramp(1.0)));
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", r, g, b);
  return buf;
}

void boundary_path(Writer& w, const Face& face) {
  for (const Loop& loop : face.loops) {
    if (loop.edges.empty()) continue;
    w.s << 'M';
    w.xy(face.vertices[face.edges[loop.edges.front()].v0].p);
    for (int ei : loop.edges) {
      const ObjectEdge& e = face.edges[ei];
      switch (e.kind) {
        case CurveKind::Line:
          w.s << " L";
          w.xy(face.vertices[e.v1].p);
          break;
        case CurveKind::Arc: {
          // Pieces of at most a quarter turn, so the large-arc flag is always 0 and full
          // circles (v0 == v1) are drawn too. With y flipped, counter-clockwise is sweep-flag 0.
          const int n = std::max(1, static_cast<int>(std::ceil(std::fabs(e.sweep) / (kPi / 2) - 1e-9)));
          for (int k = 1; k <= n; ++k) {
            Vec2 p = k == n ? face.vertices[e.v1].p : e.point_at(face, double(k) / n);
            w.s << " A" << e.radius << ',' << e.radius << " 0 0," << (e.sweep > 0 ? 0 : 1) << ' ';
            w.xy(p);
          }
          break;
        }
        case CurveKind::Polyline:
          for (std::size_t i = 1; i < e.polyline.size(); ++i) {
            w.s << " L";
            w.xy(e.polyline[i]);
          }
          w.s << " L";
          w.xy(face.vertices[e.v1].p);
          break;
      }
    }
    w.s << " Z ";
  }
}

}  // namespace

std::string medial_to_svg(const MedialObject& mo, double sample_step) {
  // Extent: the face, or the medial object if there is no face.
  Box2 box;
  if (mo.face) box = mo.face->bbox();
  for (const auto& v : mo.vertices) box.add(v.point.xy());
  if (!(box.hi.x >= box.lo.x)) box = Box2{{0, 0}, {1, 1}};
  const double w0 = box.hi.x - box.lo.x, h0 = box.hi.y - box.lo.y;
  double size = std::max(w0, h0);
  if (!(size > 0)) size = 1;
  const double margin = 0.05 * size;
  const double vx = box.lo.x - margin, vy = -(box.hi.y + margin);
  const double vw = w0 + 2 * margin, vh = h0 + 2 * margin;
  const double diag = std::hypot(w0, h0) > 0 ? std::hypot(w0, h0) : size;
  const double step = sample_step > 0 && std::isfinite(sample_step) ? sample_step : 0.01 * diag;

  // Radius range over the medial edges (and vertices).
  double rmin = INFINITY, rmax = -INFINITY;
  std::vector<std::vector<MedialSample>> samples(mo.edges.size());
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    samples[i] = toolkit::resample(mo, static_cast<int>(i), step);
    for (const MedialSample& s : samples[i])
      if (std::isfinite(s.r)) {
        rmin = std::min(rmin, s.r);
        rmax = std::max(rmax, s.r);
      }
  }
  for (const auto& v : mo.vertices)
    if (std::isfinite(v.radius)) {
      rmin = std::min(rmin, v.radius);
      rmax = std::max(rmax, v.radius);
    }
  if (!(rmax >= rmin)) rmin = rmax = 0;
  auto t_of = [&](double r) { return rmax > rmin ? (r - rmin) / (rmax - rmin) : 0.5; };

  Writer w;
  const double pixels = 800;
  w.s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << pixels << "\" height=\""
      << std::max(1.0, std::round(pixels * vh / vw)) << "\" viewBox=\"" << vx << ' ' << vy << ' ' << vw << ' '
      << vh << "\">\n";
  w.s << "<title>medmesh medial axis" << (mo.face && !mo.face->source.empty() ? " of " : "");
  if (mo.face) {
    for (char c : mo.face->source) {  // escape for XML text
      if (c == '<') w.s << "&lt;";
      else if (c == '>') w.s << "&gt;";
      else if (c == '&') w.s << "&amp;";
      else w.s << c;
    }
  }
  w.s << "</title>\n";
  w.s << "<defs><linearGradient id=\"radius\" x1=\"0\" y1=\"0\" x2=\"1\" y2=\"0\">";
  for (int k = 0; k <= 8; ++k) w.s << "<stop offset=\"" << k / 8.0 << "\" stop-color=\"" << colour(k / 8.0) << "\"/>";
  w.s << "</linearGradient></defs>\n";

  // The face.
  if (mo.face) {
    w.s << "<path id=\"face\" fill=\"#e6e6e6\" fill-rule=\"evenodd\" stroke=\"#000000\" stroke-width=\""
        << 0.002 * diag << "\" stroke-linejoin=\"round\" d=\"";
    boundary_path(w, *mo.face);
    w.s << "\"/>\n";
  }

  // Maximal discs at the medial vertices.
  w.s << "<g id=\"discs\" fill=\"none\" stroke=\"#5a6e8c\" stroke-opacity=\"0.5\" stroke-width=\"" << 0.001 * diag
      << "\">\n";
  for (const auto& v : mo.vertices) {
    if (!(v.radius > 0) || !std::isfinite(v.radius)) continue;
    w.s << "<circle cx=\"" << v.point.x << "\" cy=\"" << 0.0 - v.point.y << "\" r=\"" << v.radius << "\"/>\n";
  }
  w.s << "</g>\n";

  // Medial edges, one line per segment coloured by the segment's mean radius.
  w.s << "<g id=\"medial\" fill=\"none\" stroke-linecap=\"round\">\n";
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    const bool primary = mo.edges[i].primary;
    w.s << "<g class=\"" << (primary ? "primary" : "flap") << "\" stroke-width=\""
        << (primary ? 0.004 : 0.002) * diag << '"';
    if (!primary) w.s << " stroke-dasharray=\"" << 0.008 * diag << ',' << 0.005 * diag << '"';
    w.s << ">";
    const auto& ss = samples[i];
    for (std::size_t k = 1; k < ss.size(); ++k) {
      w.s << "<line x1=\"" << ss[k - 1].p.x << "\" y1=\"" << 0.0 - ss[k - 1].p.y << "\" x2=\"" << ss[k].p.x
          << "\" y2=\"" << 0.0 - ss[k].p.y << "\" stroke=\"" << colour(t_of(0.5 * (ss[k - 1].r + ss[k].r))) << "\"/>";
    }
    w.s << "</g>\n";
  }
  w.s << "</g>\n";

  // Medial vertices as small dots.
  w.s << "<g id=\"vertices\" fill=\"#000000\">\n";
  for (const auto& v : mo.vertices)
    w.s << "<circle cx=\"" << v.point.x << "\" cy=\"" << 0.0 - v.point.y << "\" r=\"" << 0.003 * diag << "\"/>\n";
  w.s << "</g>\n";

  // Legend: one row in the bottom margin, "radius min [colour bar] max", clear of the face.
  {
    std::ostringstream lo, hi;
    lo.imbue(std::locale::classic());
    hi.imbue(std::locale::classic());
    lo.precision(4);
    hi.precision(4);
    lo << "radius " << rmin;
    hi << rmax;
    const double font = 0.6 * margin;
    const double baseline = -box.lo.y + 0.8 * margin;  // below the face (y is flipped)
    const double x0 = vx + margin;
    const double bar_x = x0 + 0.6 * font * static_cast<double>(lo.str().size()) + 0.4 * font;
    const double bar_w = 0.2 * vw, bar_h = 0.7 * font;
    w.s << "<g id=\"legend\" font-family=\"sans-serif\" font-size=\"" << font << "\" fill=\"#000000\">\n"
        << "<text x=\"" << x0 << "\" y=\"" << baseline << "\">" << lo.str() << "</text>\n"
        << "<rect x=\"" << bar_x << "\" y=\"" << baseline - bar_h << "\" width=\"" << bar_w << "\" height=\""
        << bar_h << "\" fill=\"url(#radius)\" stroke=\"#808080\" stroke-width=\"" << 0.001 * diag << "\"/>\n"
        << "<text x=\"" << bar_x + bar_w + 0.4 * font << "\" y=\"" << baseline << "\">" << hi.str() << "</text>\n"
        << "</g>\n";
  }
  w.s << "</svg>\n";
  return w.s.str();
}

}  // namespace medmesh
