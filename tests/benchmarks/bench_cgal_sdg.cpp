// Benchmarks the choice of Voronoi backend for the 2D medial axis: CGAL's segment Delaunay graph
// (Segment_Delaunay_graph_2, the dual of the segment Voronoi diagram) against the Boost.Polygon
// segment Voronoi diagram that compute_medial_axis_2d is built on, on the same input: the n
// boundary segments of the closed star polygon medmesh::testing::star_polygon(n, kSeed), snapped to
// the int32 grid exactly as in bench_medial_2d.cpp (bounding box centred at 0, half the larger
// extent at 2^30). Only the construction is timed.
//
//   BM_BoostVoronoiRaw/n  bp::construct_voronoi of the snapped segments.
//   BM_CgalSdg/n          CGAL::Segment_Delaunay_graph_2 of the same polygon: the n vertices
//                         (doubles, exactly the int32 grid values) and the n segments between them
//                         given as index pairs, inserted with sdg.insert_segments(points, indices),
//                         the method of CGAL's sdg-fast-sp-polygon example for a polygon (points
//                         spatially sorted and inserted first, then each segment between the two
//                         vertex handles).
//
// Traits (non-intersecting input, as a simple polygon's boundary is):
//   CGAL::Segment_Delaunay_graph_filtered_traits_without_intersections_2<CGAL::Simple_cartesian<double>>
// with its defaults: CM = Field_with_sqrt_tag, EK = Simple_cartesian<Gmpq> (MP_Float without GMP),
// EM = Integral_domain_without_division_tag, FK = Simple_cartesian<Interval_nt<false>>,
// FM = Field_with_sqrt_tag. The filtered traits make the predicates exact themselves, so the
// construction kernel is the plain double Simple_cartesian (as in CGAL's examples), not Epick.
//
// n = 1k, 10k, 100k (see the note at the registrations for 1M).
// Built only with -DMEDMESH_BUILD_CGAL_BENCH=ON (CGAL headers compile slowly); scripts/bench-medial
// builds and runs it.
#include <benchmark/benchmark.h>

#include <CGAL/Segment_Delaunay_graph_2.h>
#include <CGAL/Segment_Delaunay_graph_filtered_traits_2.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <boost/polygon/point_data.hpp>
#include <boost/polygon/segment_data.hpp>
#include <boost/polygon/voronoi.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <vector>

#include "snapped_segments.hpp"
#include "support/test_faces.hpp"

namespace {

namespace bp = boost::polygon;
using medmesh::bench::IPoint;
using medmesh::bench::ISegment;

using CK = CGAL::Simple_cartesian<double>;
using Gt = CGAL::Segment_Delaunay_graph_filtered_traits_without_intersections_2<CK>;
using SDG2 = CGAL::Segment_Delaunay_graph_2<Gt>;

constexpr std::uint32_t kSeed = 1;  // kSeed of bench_medial_2d.cpp

using medmesh::bench::snapped_segments;

std::vector<ISegment> star_segments(int n) {
  return snapped_segments(medmesh::testing::star_polygon(n, kSeed));
}

// The closed chain of snapped segments as CGAL input: its vertices and index pairs (k, k + 1).
struct Polygon {
  std::vector<CK::Point_2> points;
  std::vector<std::pair<std::size_t, std::size_t>> indices;
};

Polygon to_cgal(const std::vector<ISegment>& segs) {
  Polygon p;
  const std::size_t m = segs.size();
  p.points.reserve(m);
  p.indices.reserve(m);
  for (std::size_t k = 0; k < m; ++k) {
    if (!(segs[k].high() == segs[(k + 1) % m].low())) {
      std::fprintf(stderr, "bench_cgal_sdg: snapped segments are not a closed chain at %zu\n", k);
      std::abort();
    }
    p.points.emplace_back(double(segs[k].low().x()), double(segs[k].low().y()));  // exact
    p.indices.emplace_back(k, (k + 1) % m);
  }
  return p;
}

void BM_BoostVoronoiRaw(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<ISegment> segs = star_segments(n);
  std::size_t cells = 0, edges = 0;
  for (auto _ : state) {
    bp::voronoi_diagram<double> vd;
    bp::construct_voronoi(segs.begin(), segs.end(), &vd);
    cells = vd.num_cells();
    edges = vd.num_edges() / 2;
    benchmark::DoNotOptimize(edges);
  }
  state.SetComplexityN(n);
  state.counters["segments"] = static_cast<double>(segs.size());
  state.counters["sites"] = static_cast<double>(cells);
  state.counters["voronoi_edges"] = static_cast<double>(edges);
}

void BM_CgalSdg(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<ISegment> segs = star_segments(n);
  const Polygon poly = to_cgal(segs);
  std::size_t sites = 0, edges = 0;
  bool valid = true;
  for (auto _ : state) {
    SDG2 sdg;
    sdg.insert_segments(poly.points, poly.indices.begin(), poly.indices.end());
    sites = sdg.number_of_vertices();     // point and segment sites
    edges = sdg.tds().number_of_edges();  // Delaunay edges = Voronoi edges (with those at infinity)
    benchmark::DoNotOptimize(edges);
    if (n <= 10000) {  // untimed sanity check on the small inputs
      state.PauseTiming();
      valid = valid && sdg.is_valid(false, 0);
      state.ResumeTiming();
    }
  }
  state.SetComplexityN(n);
  state.counters["segments"] = static_cast<double>(segs.size());
  state.counters["sites"] = static_cast<double>(sites);
  state.counters["voronoi_edges"] = static_cast<double>(edges);
  state.counters["valid"] = valid ? 1 : 0;
  if (sites != 2 * segs.size()) state.SkipWithError("CGAL SDG: expected one point and one segment site per edge");
  if (!valid) state.SkipWithError("CGAL SDG: is_valid() failed");
}

}  // namespace

// No n = 1M: the CGAL construction grows faster than n log n on these polygons (about 20 s at
// n = 100k on a 2-core 2.1 GHz machine, 35x the time of 10k), so 1M would take far over a minute.
BENCHMARK(BM_BoostVoronoiRaw)->Arg(1000)->Arg(10000)->Arg(100000)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CgalSdg)->Arg(1000)->Arg(10000)->Arg(100000)
    ->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
