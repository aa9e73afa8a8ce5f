// The medial surface of a solid (issue 4, item 3), following the domain-Delaunay approach of
// Sheehy, Armstrong & Robinson, "Shape description by medial surface construction" (IEEE TVCG 1996):
// the Voronoi diagram of boundary samples tagged by object face, whose inner Voronoi vertices are
// grouped by their defining faces into medial faces, edges and vertices, then refined onto the
// exact bisectors with closest-point queries.
#pragma once
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "geometry/solid.hpp"
#include "medial/medial_object.hpp"

namespace medmesh {

struct MedialSurfaceOptions {
  /// Largest spacing of medial edge samples and edge length of medial face triangles, absolute.
  /// 0 = 1% of the solid's bounding-box diagonal (the default).
  double sample_step = 0;
  /// Number of threads (0 = all cores). The result does not depend on it (nor on the run).
  int threads = 0;
  /// Called with a stage name and a fraction in [0, 1] on long runs (may be empty).
  std::function<void(const std::string& stage, double fraction)> progress;
  /// If set, receives the final boundary samples (for the benchmark against the raw triangulation).
  std::vector<Vec3>* samples_out = nullptr;
};

/// Figures of a run, for reports and the benchmark.
struct MedialSurfaceStats {
  long boundary_samples = 0;
  double seconds_sampling = 0;    ///< both sampling passes (with the coarse triangulation)
  double seconds_delaunay = 0;    ///< the Delaunay triangulation of the final samples
  double seconds_grouping = 0;    ///< inner Voronoi vertices and their defining faces
  double seconds_refinement = 0;  ///< onto the exact equidistant loci (parallel), with the sheet
                                  ///< nodes refined once coarsening kept them
  double seconds_assembly = 0;    ///< sheets, chains, vertices, triangulation splitting (without
                                  ///< those refinements)
  double seconds_total = 0;
  /// The same time in finer steps, in order (name, seconds): where the stages spend it.
  std::vector<std::pair<std::string, double>> detail;
  /// Counts of a run (name, count): cells, sheet nodes, refinements.
  std::vector<std::pair<std::string, long>> counts;
};

/// The sample step compute_medial_surface takes when MedialSurfaceOptions::sample_step is 0: 1% of
/// the solid's bounding-box diagonal.
inline double default_sample_step(const Solid& solid) { return 0.01 * solid.diagonal(); }

/// About how many boundary samples compute_medial_surface takes at `sample_step` (0: its default,
/// 1% of the diagonal): those of the boundary sampled at the step everywhere, which most of a
/// boundary is (a box, a cylinder: 0.76-0.99 of the count); thin regions, sampled down to a quarter
/// of the step, add up to 16 times that locally. A run holds 2-4 kB per sample at its peak: read
/// this before a run with a small step.
/// \pre sample_step >= 0.
double estimated_boundary_samples(const Solid& solid, double sample_step = 0);

/// The medial object (dimension 3) of `solid`: medial faces with triangulations and radii,
/// medial edges as polylines with radii, medial vertices with touching points; flaps to convex
/// edges marked primary = false. The result keeps `solid` for the toolkit.
/// \pre solid was produced by read_solids (closed, outward-oriented boundary, volume > 0).
/// \throw InvalidArgument on a null solid, a negative sample_step or threads.
/// \throw InternalError if the construction breaks down.
MedialObject compute_medial_surface(SolidPtr solid, const MedialSurfaceOptions& options = {},
                                    MedialSurfaceStats* stats = nullptr);

}  // namespace medmesh
