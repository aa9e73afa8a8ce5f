#include "meshing/size_field.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "toolkit/toolkit.hpp"

namespace medmesh::meshing {

namespace {
// Medial samples in a uniform bucket grid, for nearest-sample queries.
struct SampleGrid {
  std::vector<MedialSample> samples;
  Box2 box;
  int nx = 1, ny = 1;
  double cell = 1;
  std::vector<std::vector<int>> buckets;

  void build() {
    for (const auto& s : samples) box.add(s.p.xy());
    double w = std::max(box.hi.x - box.lo.x, 1e-12), h = std::max(box.hi.y - box.lo.y, 1e-12);
    cell = std::sqrt(w * h / std::max<std::size_t>(1, samples.size())) * 2;
    cell = std::max(cell, std::max(w, h) / 512);
    nx = std::max(1, static_cast<int>(std::ceil(w / cell)));
    ny = std::max(1, static_cast<int>(std::ceil(h / cell)));
    buckets.assign(nx * ny, {});
    for (int i = 0; i < static_cast<int>(samples.size()); ++i) buckets[index(samples[i].p.xy())].push_back(i);
  }
  int index(Vec2 p) const {
    int i = std::clamp(static_cast<int>((p.x - box.lo.x) / cell), 0, nx - 1);
    int j = std::clamp(static_cast<int>((p.y - box.lo.y) / cell), 0, ny - 1);
    return j * nx + i;
  }
  double radius_near(Vec2 p) const {
    int ci = std::clamp(static_cast<int>((p.x - box.lo.x) / cell), 0, nx - 1);
    int cj = std::clamp(static_cast<int>((p.y - box.lo.y) / cell), 0, ny - 1);
    double best = INFINITY, r = samples.empty() ? INFINITY : samples[0].r;
    for (int ring = 0; ring < std::max(nx, ny); ++ring) {
      for (int j = cj - ring; j <= cj + ring; ++j)
        for (int i = ci - ring; i <= ci + ring; ++i) {
          if (i < 0 || j < 0 || i >= nx || j >= ny) continue;
          if (std::max(std::abs(i - ci), std::abs(j - cj)) != ring) continue;
          for (int k : buckets[j * nx + i]) {
            double d = dist(samples[k].p.xy(), p);
            if (d < best) { best = d; r = samples[k].r; }
          }
        }
      if (best < ring * cell) break;  // nothing in further rings can be closer
    }
    return r;
  }
};
}  // namespace

std::function<double(Vec2)> medial_size_field(const MedialObject& mo, const MedialSizeOptions& o) {
  auto grid = std::make_shared<SampleGrid>();
  double step = std::max(o.size / 4, 1e-9);
  for (std::size_t e = 0; e < mo.edges.size(); ++e) {
    if (!mo.edges[e].primary) continue;
    for (const auto& s : toolkit::resample(mo, static_cast<int>(e), step)) grid->samples.push_back(s);
  }
  for (const auto& v : mo.vertices)
    if (v.radius > 0) grid->samples.push_back({v.point, v.radius});
  grid->build();
  return [grid, o](Vec2 p) {
    double r = grid->radius_near(p);
    return std::clamp(2 * r / o.layers, o.min_fraction * o.size, o.size);
  };
}

}  // namespace medmesh::meshing
