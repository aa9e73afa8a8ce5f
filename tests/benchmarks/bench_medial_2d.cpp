// Benchmarks of the 2D medial axis (compute_medial_axis_2d) against the raw Boost.Polygon segment
// Voronoi diagram it is built on, on star-shaped polygons of n = 1k, 10k, 100k and 1M segments
// (medmesh::testing::star_polygon(n, kSeed)).
//
//   BM_BoostVoronoiRaw/n  construct_voronoi of the polygon's segments snapped to int32 exactly as
//                         compute_medial_axis_2d snaps them (bounding box centred at 0, half the
//                         larger extent at 2^30); only the construction is timed.
//   BM_MedialAxis/n       compute_medial_axis_2d on the same (validated) face; the stats stages are
//                         reported as counters (seconds per iteration).
// Both report peak_MB (getrusage ru_maxrss, the high-water mark reset before the timed loop where
// the kernel allows it: peak_reset = 1) and base_MB (resident set before the timed loop).
//
// With MEDMESH_BENCH_FACE=<face.json> two more benchmarks run on that face file:
// BM_BoostVoronoiRawFile and BM_MedialAxisFile (scripts/bench-medial uses them to compare the raw
// construction with the full `medmesh medial` command on the same input). If the file has as many
// vertices as star_polygon(n, seed) they are compared (counter matches_star, seed from
// MEDMESH_BENCH_STAR_SEED, default kSeed).
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <boost/polygon/point_data.hpp>
#include <boost/polygon/segment_data.hpp>
#include <boost/polygon/voronoi.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "geometry/face_validation.hpp"
#include "io/face_json.hpp"
#include "medial/medial_axis_2d.hpp"
#include "snapped_segments.hpp"
#include "support/test_faces.hpp"

namespace {

using medmesh::Face;
using medmesh::FacePtr;
namespace bp = boost::polygon;
using medmesh::bench::IPoint;
using medmesh::bench::ISegment;

constexpr std::uint32_t kSeed = 1;

// ------------------------------------------------------------------ memory

double peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

double current_rss_mb() {
  long pages_total = 0, pages_resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages_total, &pages_resident) != 2) pages_resident = 0;
    std::fclose(f);
  }
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// Returns freed memory to the system and resets the peak RSS to the current RSS (Linux >= 4.0:
// "5" to /proc/self/clear_refs), so that each benchmark reports its own peak. False if refused.
bool reset_peak_rss() {
  malloc_trim(0);
  FILE* f = std::fopen("/proc/self/clear_refs", "w");
  if (!f) return false;
  bool ok = std::fputs("5", f) >= 0;
  ok = std::fclose(f) == 0 && ok;
  return ok;
}

// ------------------------------------------------------------------ inputs

FacePtr make_star(int n) {
  auto face = std::make_shared<const Face>(medmesh::testing::star_polygon(n, kSeed));
  medmesh::validate_face(*face);  // precondition of compute_medial_axis_2d
  return face;
}

using medmesh::bench::snapped_segments;

// ------------------------------------------------------------------ the two measurements

void run_raw(benchmark::State& state, std::vector<ISegment> segs, std::int64_t complexity_n) {
  bool reset = reset_peak_rss();
  double base = current_rss_mb();
  std::size_t edges = 0;
  for (auto _ : state) {
    bp::voronoi_diagram<double> vd;
    bp::construct_voronoi(segs.begin(), segs.end(), &vd);
    edges = vd.num_edges() / 2;
    benchmark::DoNotOptimize(edges);
  }
  state.SetComplexityN(complexity_n);
  state.counters["segments"] = static_cast<double>(segs.size());
  state.counters["voronoi_edges"] = static_cast<double>(edges);
  state.counters["base_MB"] = base;
  state.counters["peak_MB"] = peak_rss_mb();
  state.counters["peak_reset"] = reset ? 1 : 0;
}

void run_medial(benchmark::State& state, const FacePtr& face, std::int64_t complexity_n) {
  using benchmark::Counter;
  bool reset = reset_peak_rss();
  double base = current_rss_mb();
  double s_sites = 0, s_voronoi = 0, s_extract = 0, s_refine = 0;
  medmesh::MedialAxis2DStats stats;
  std::size_t medial_vertices = 0, medial_edges = 0;
  for (auto _ : state) {
    stats = {};
    medmesh::MedialObject mo = medmesh::compute_medial_axis_2d(face, {}, &stats);
    medial_vertices = mo.vertices.size();
    medial_edges = mo.edges.size();
    benchmark::DoNotOptimize(mo.edges.data());
    s_sites += stats.seconds_sites;
    s_voronoi += stats.seconds_voronoi;
    s_extract += stats.seconds_extract;
    s_refine += stats.seconds_refine;
  }
  state.SetComplexityN(complexity_n);
  state.counters["sites"] = static_cast<double>(stats.sites);
  state.counters["voronoi_edges"] = static_cast<double>(stats.voronoi_edges);
  state.counters["s_sites"] = Counter(s_sites, Counter::kAvgIterations);
  state.counters["s_voronoi"] = Counter(s_voronoi, Counter::kAvgIterations);
  state.counters["s_extract"] = Counter(s_extract, Counter::kAvgIterations);
  state.counters["s_refine"] = Counter(s_refine, Counter::kAvgIterations);
  state.counters["medial_vertices"] = static_cast<double>(medial_vertices);
  state.counters["medial_edges"] = static_cast<double>(medial_edges);
  state.counters["base_MB"] = base;
  state.counters["peak_MB"] = peak_rss_mb();
  state.counters["peak_reset"] = reset ? 1 : 0;
}

void BM_BoostVoronoiRaw(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<ISegment> segs;
  {
    FacePtr face = make_star(n);
    segs = snapped_segments(*face);
  }  // only the segments stay in memory
  run_raw(state, std::move(segs), n);
}

void BM_MedialAxis(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  FacePtr face = make_star(n);
  run_medial(state, face, n);
}

// ------------------------------------------------------------------ on a face file

FacePtr read_face_file(const std::string& path) {
  auto face = std::make_shared<const Face>(medmesh::read_face_json(path));  // parses and validates
  return face;
}

double matches_star(const Face& face) {
  const char* s = std::getenv("MEDMESH_BENCH_STAR_SEED");
  std::uint32_t seed = s ? static_cast<std::uint32_t>(std::strtoul(s, nullptr, 10)) : kSeed;
  Face star = medmesh::testing::star_polygon(static_cast<int>(face.vertices.size()), seed);
  if (star.vertices.size() != face.vertices.size()) return 0;
  for (std::size_t i = 0; i < star.vertices.size(); ++i)
    if (!(star.vertices[i].p == face.vertices[i].p)) return 0;
  return 1;
}

void BM_BoostVoronoiRawFile(benchmark::State& state, const std::string& path) {
  std::vector<ISegment> segs;
  double match = 0;
  std::int64_t n = 0;
  {
    FacePtr face = read_face_file(path);
    segs = snapped_segments(*face);
    match = matches_star(*face);
    n = static_cast<std::int64_t>(face->edges.size());
  }
  run_raw(state, std::move(segs), n);
  state.counters["matches_star"] = match;
}

void BM_MedialAxisFile(benchmark::State& state, const std::string& path) {
  FacePtr face = read_face_file(path);
  run_medial(state, face, static_cast<std::int64_t>(face->edges.size()));
}

void register_benchmarks() {
  for (auto* b : {benchmark::RegisterBenchmark("BM_BoostVoronoiRaw", BM_BoostVoronoiRaw),
                  benchmark::RegisterBenchmark("BM_MedialAxis", BM_MedialAxis)}) {
    b->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000);
    b->Unit(benchmark::kMillisecond)->UseRealTime()->Complexity(benchmark::oNLogN);
  }
  if (const char* path = std::getenv("MEDMESH_BENCH_FACE"); path && *path) {
    std::string p = path;
    benchmark::RegisterBenchmark("BM_BoostVoronoiRawFile", BM_BoostVoronoiRawFile, p)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark("BM_MedialAxisFile", BM_MedialAxisFile, p)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  register_benchmarks();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
