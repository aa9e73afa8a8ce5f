// The medial surface of solids (issue 4, item 9) against CGAL's raw Delaunay_triangulation_3 of
// the same boundary samples, in the same process. A plain program (one run per solid is long
// enough to time; scripts/bench-medial-3d runs it once per model to measure each peak memory).
//
//   bench_medial_3d INPUT [--step S] [--repeat N]
// INPUT: box | cylinder | sphere | torus (analytic solids of tests/support/analytic_solids) or a
// CAD/STL file (read with read_solids; every solid of the file in turn).
// Prints one line per solid: name samples sampling delaunay grouping refinement assembly total
// raw_delaunay ratio peak_MB vertices edges faces. With MEDMESH_BENCH_HASH set, also a digest of
// each medial object on stderr (to check that a change keeps the output: same digest). The process
// heap is set up as the medmesh command's (configure_process_heap), for both runs; with --repeat N
// the two alternate, and each figure is the best of its N runs.
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <exception>
#include <string>
#include <vector>

#include "core/process_heap.hpp"
#include "io/solid_reader.hpp"
#include "medial/medial_surface_3d.hpp"
#include "support/analytic_solids.hpp"

using namespace medmesh;

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using DT = CGAL::Delaunay_triangulation_3<K>;

/// One raw triangulation of the points, in seconds.
double raw_delaunay_seconds(const std::vector<K::Point_3>& p) {
  auto t0 = std::chrono::steady_clock::now();
  DT dt(p.begin(), p.end());
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (dt.number_of_vertices() == 0) std::fprintf(stderr, "empty triangulation\n");
  return s;
}

double peak_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_medial_3d INPUT [--step S] [--repeat N]\n");
    return 2;
  }
  // The heap as the medmesh command has it (core/process_heap.hpp), for both runs alike: freed
  // memory kept (huge pages with MEDMESH_HUGE_PAGES=1).
  configure_process_heap();
  std::string input = argv[1];
  double step = 0;
  int repeat = 1;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--step")) step = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeat")) repeat = std::max(1, std::atoi(argv[i + 1]));
  }
  try {
    std::vector<std::pair<std::string, SolidPtr>> solids;
    if (input == "box") solids.push_back({"box 10x8x2", test::make_box_solid(10, 8, 2)});
    else if (input == "cylinder") solids.push_back({"cylinder R2 h10", test::make_cylinder_solid(2, 10)});
    else if (input == "sphere") solids.push_back({"sphere R3", test::make_sphere_solid(3)});
    else if (input == "torus") solids.push_back({"torus 5/1", test::make_torus_solid(5, 1)});
    else {
      std::string base = input.substr(input.find_last_of('/') + 1);
      for (Solid& s : read_solids(input))
        solids.push_back({base + "#" + std::to_string(s.id), std::make_shared<Solid>(std::move(s))});
    }
    for (const auto& [name, solid] : solids) {
      MedialSurfaceOptions opt;
      opt.sample_step = step > 0 ? step * solid->diagonal() : 0;
      std::vector<Vec3> samples;
      opt.samples_out = &samples;
      MedialSurfaceStats best;
      MedialObject mo;
      // The two runs alternate (medial, raw, medial, raw, ...), best of `repeat` each, so that a
      // slower spell of a shared machine weighs on both alike. The peak memory is the medial
      // run's: taken before the first raw triangulation.
      std::vector<K::Point_3> points;
      double raw = 1e300, peak = 0;
      for (int r = 0; r < repeat; ++r) {
        MedialSurfaceStats st;
        mo = compute_medial_surface(solid, opt, &st);
        if (r == 0 || st.seconds_total < best.seconds_total) best = st;
        if (r == 0) {
          peak = peak_mb();
          points.reserve(samples.size());
          for (const Vec3& v : samples) points.emplace_back(v.x, v.y, v.z);
        }
        raw = std::min(raw, raw_delaunay_seconds(points));
      }
      if (std::getenv("MEDMESH_BENCH_HASH")) {
        // A digest of the result, to compare two builds (same input -> same output).
        std::uint64_t h = 1469598103934665603ull;
        auto mix = [&](double x) {
          std::uint64_t b;
          std::memcpy(&b, &x, sizeof b);
          h = (h ^ b) * 1099511628211ull;
        };
        for (const auto& v : mo.vertices) mix(v.point.x), mix(v.point.y), mix(v.point.z);
        for (const auto& e : mo.edges)
          for (const auto& s : e.geometry) mix(s.p.x), mix(s.p.y), mix(s.p.z), mix(s.r);
        for (const auto& f : mo.faces) {
          for (const auto& s : f.points) mix(s.p.x), mix(s.p.y), mix(s.p.z), mix(s.r);
          for (const auto& t : f.triangles) mix(t[0]), mix(t[1]), mix(t[2]);
        }
        std::fprintf(stderr, "%s digest %016llx\n", name.c_str(), static_cast<unsigned long long>(h));
      }
      if (std::getenv("MEDMESH_BENCH_DETAIL")) {
        // The finer steps, summed by name (the sheet rounds repeat some), in order of first use.
        std::vector<std::pair<std::string, double>> sum;
        for (const auto& [what, s] : best.detail) {
          auto it = std::find_if(sum.begin(), sum.end(), [&](const auto& x) { return x.first == what; });
          if (it == sum.end()) sum.emplace_back(what, s);
          else it->second += s;
        }
        for (const auto& [what, n] : best.counts) std::fprintf(stderr, "%s  %-36s %8ld\n", name.c_str(), what.c_str(), n);
        for (const auto& [what, s] : sum)
          std::fprintf(stderr, "%s  %-36s %7.3f s %5.1f%%\n", name.c_str(), what.c_str(), s, 100 * s / best.seconds_total);
      }
      std::printf("%s %ld %.3f %.3f %.3f %.3f %.3f %.3f %.3f %.2f %.0f %zu %zu %zu\n", name.c_str(),
                  best.boundary_samples, best.seconds_sampling, best.seconds_delaunay, best.seconds_grouping,
                  best.seconds_refinement, best.seconds_assembly, best.seconds_total, raw, best.seconds_total / raw,
                  peak, mo.vertices.size(), mo.edges.size(), mo.faces.size());
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_medial_3d: %s: %s\n", input.c_str(), e.what());
    return 1;
  }
  return 0;
}
