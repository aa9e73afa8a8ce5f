// Robustness sweep of the quad mesher (not a test: it takes a minute): meshes the random faces
// testing::random_face(seed, 3, arcs) for seeds [first, last], with and without arcs, at
// H = sqrt(area / 600), and counts the faces whose mesh misses a goal of issue 3 (conformal, area
// within 1e-9 / 0.5% with arcs, min scaled Jacobian >= 0.3) or that fail.
//   build/tests/benchmarks/quad_random_faces 31 130
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "medial/medial_axis_2d.hpp"
#include "meshing/quad_mesher_2d.hpp"
#include "meshing/quality.hpp"
#include "subdivide/medial_subdivision_2d.hpp"
#include "support/test_faces.hpp"

using namespace medmesh;

int main(int argc, char** argv) {
  const int first = argc > 1 ? std::atoi(argv[1]) : 31, last = argc > 2 ? std::atoi(argv[2]) : 130;
  int total = 0, failed = 0, missed = 0;
  double worst = 1;
  for (int seed = first; seed <= last; ++seed)
    for (int arcs = 0; arcs < 2; ++arcs) {
      ++total;
      try {
        auto f = std::make_shared<const Face>(testing::random_face(seed, 3, arcs != 0));
        MedialObject mo = compute_medial_axis_2d(f);
        auto sd = subdivide::subdivide_face(mo);
        meshing::QuadMeshOptions o;
        o.size = std::sqrt(f->area() / 600);
        meshing::Mesh m = meshing::mesh_quads(sd, o);
        meshing::QualityReport q = meshing::quality_report(m);
        double area = 0;
        for (std::size_t c = 0; c < m.num_cells(); ++c) {
          auto v = m.cell(c);
          for (int i = 0; i < 4; ++i) area += 0.5 * cross(m.nodes[v[i]].xy(), m.nodes[v[(i + 1) % 4]].xy());
        }
        const double rel = std::abs(area / f->area() - 1);
        worst = std::min(worst, q.min_scaled_jacobian);
        if (q.min_scaled_jacobian < 0.3 || !q.conformity.conforming() || rel > (arcs ? 5e-3 : 1e-9)) {
          ++missed;
          std::printf("seed %d%s: min scaled Jacobian %.3f, conformal %d, area error %.2g\n", seed,
                      arcs ? " arcs" : "", q.min_scaled_jacobian, q.conformity.conforming() ? 1 : 0, rel);
        }
      } catch (const std::exception& e) {
        ++failed;
        std::printf("seed %d%s: %s\n", seed, arcs ? " arcs" : "", e.what());
      }
    }
  std::printf("%d faces: %d failed, %d missed a goal, worst min scaled Jacobian %.3f\n", total, failed, missed, worst);
  return 0;
}
