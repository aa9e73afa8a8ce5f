// Cost of SurfaceGeometry::closest_point (the medial surface calls it 10^5-10^6 times): per face
// kind of CAD solids read through read_solids (analytic plane, cylinder, sphere, torus; a sampled
// B-spline face) and an STL patch, from random points around the solid.
//   ./build/tests/benchmarks/bench_surface_geometry
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "io/solid_reader.hpp"
#include "support/test_solids.hpp"

namespace {

using namespace medmesh;

struct Case {
  std::vector<Solid> solids;
  int face = -1;
  std::vector<Vec3> points;
};

Case make_case(const std::string& path, SurfaceKind kind, const SolidReadOptions& options = {}) {
  Case c;
  c.solids = read_solids(path, options);
  const Solid& s = c.solids[0];
  for (const SolidFace& f : s.faces)
    if (f.kind == kind && c.face < 0) c.face = f.id;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-0.7, 0.7);
  Vec3 mid = (s.box_lo + s.box_hi) * 0.5;
  for (int i = 0; i < 4096; ++i) c.points.push_back(mid + Vec3{U(rng), U(rng), U(rng)} * s.diagonal());
  return c;
}

void run(benchmark::State& state, const Case& c) {
  if (c.face < 0) {
    state.SkipWithError("no face of that kind");
    return;
  }
  const SurfaceGeometry& g = *c.solids[0].geometry;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(g.closest_point(c.face, c.points[i++ & 4095]));
  }
  state.SetItemsProcessed(static_cast<long>(state.iterations()));
}

void BM_Plane(benchmark::State& st) {
  static Case c = make_case(test::box_step(4, 3, 1), SurfaceKind::Plane);
  run(st, c);
}
void BM_Cylinder(benchmark::State& st) {
  static Case c = make_case(test::cylinder_step(1, 5), SurfaceKind::Cylinder);
  run(st, c);
}
void BM_Sphere(benchmark::State& st) {
  static Case c = make_case(test::sphere_step(1), SurfaceKind::Sphere);
  run(st, c);
}
void BM_Torus(benchmark::State& st) {
  static Case c = make_case(test::torus_step(2, 0.5), SurfaceKind::Torus);
  run(st, c);
}
void BM_BSpline(benchmark::State& st) {
  static Case c = make_case(test::loft_step(), SurfaceKind::BSpline);
  run(st, c);
}
void BM_BSplineThroughGmsh(benchmark::State& st) {
  static Case c = [] {
    SolidReadOptions o;
    o.sample_free_form = false;
    return make_case(test::loft_step(), SurfaceKind::BSpline, o);
  }();
  run(st, c);
}
void BM_StlPatch(benchmark::State& st) {
  static Case c = [] {
    auto cad = read_solids(test::cylinder_step(1, 5));
    std::string path = (std::filesystem::path(test::solid_fixture_dir()) / "bench_cylinder.stl").string();
    test::write_stl_binary(cad[0], path);
    return make_case(path, SurfaceKind::Mesh);
  }();
  run(st, c);
}

BENCHMARK(BM_Plane);
BENCHMARK(BM_Cylinder);
BENCHMARK(BM_Sphere);
BENCHMARK(BM_Torus);
BENCHMARK(BM_BSpline);
BENCHMARK(BM_BSplineThroughGmsh);
BENCHMARK(BM_StlPatch);

}  // namespace

BENCHMARK_MAIN();
