// All-quad meshing of a face from its kernel subdivision: interval assignment over the kernels'
// curves, transfinite interpolation of 4-sided kernels, midpoint subdivision of 3-, 5- and
// 6-sided ones (Tam & Armstrong 1993), assembly into one conformal mesh (kernels share the
// nodes of their common cuts by construction) and smoothing that never worsens the worst
// element it touches and keeps boundary nodes on the boundary.
#pragma once
#include <functional>
#include <map>

#include "meshing/interval_assignment.hpp"
#include "meshing/mesh.hpp"
#include "subdivide/kernels_2d.hpp"

namespace medmesh::meshing {

struct QuadMeshOptions {
  /// Target element size (edge length). \pre > 0.
  double size = 1.0;
  /// Optional local size (e.g. from the medial radius, --grading); the target is
  /// min(size, size_at(p)) along each curve. Empty: uniform size.
  std::function<double(Vec2)> size_at;
  /// Sweeps of guarded Laplacian smoothing. Default 40.
  int smoothing_sweeps = 40;
  /// Sweeps of local optimisation of the worst elements (maximises the smallest scaled Jacobian
  /// around each node whose elements are below `optimise_below`). Default 30.
  int optimise_sweeps = 30;
  double optimise_below = 0.95;
  /// ... and only around quads within this of the mesh's worst scaled Jacobian (so the work follows
  /// the worst elements). Default 0.3.
  double optimise_band = 0.3;
  /// Kernels whose worst quad is below retry_below are meshed again with their next choice of
  /// logical corners (Kernel::alternatives), up to corner_retries times; the better mesh is kept.
  /// Defaults 0.3 and 2.
  double retry_below = 0.3;
  int corner_retries = 2;
  /// Largest fraction of the face's area that the chords of its arcs may cut off or add, in all
  /// (arcs get at least the intervals this needs). Default 0.004.
  double arc_area_budget = 0.004;
  /// Where a face has arcs turning both ways (an annulus: its outer chords cut area off, its inner
  /// ones add it back), the area error is the losses less the gains, at most the larger of the two
  /// sums: each group may then have the whole budget (shared by length within it) instead of
  /// sharing it with the other. False: the errors added up, as for a rotational sweep's section,
  /// whose outer and inner arcs sweep volumes at different distances from the axis. Default true.
  bool net_opposite_arcs = true;
  /// Tips: a 3-sided kernel with a corner sharper than this (degrees; cusps are 0) gets 2
  /// intervals on the side opposite the corner (when that side is one or two curves; kernels
  /// linked to it take extra corners if needed), so that midpoint subdivision puts a single quad
  /// at the tip, and the curves running into the tip get intervals growing geometrically from it.
  /// Where two tangent curves meet the width falls with the square of the distance: only these
  /// give valid quads there. Default 10.
  double tip_angle = 10.0;
  /// Fixed numbers of intervals of some object edges (object edge id -> total over the edge's
  /// pieces in the subdivision), e.g. from an interval assignment over several faces or kernels
  /// (meshing/kernel_intervals.hpp), so that a neighbour sharing the edge gets the same count.
  /// Edges the face does not have are ignored. Default none.
  std::map<int, int> edge_intervals;
  /// Where the nodes of some of those edges lie, when not uniformly (object edge id -> grading):
  /// the edge_intervals + 1 fractions of its length, 0 to 1, from the end at object vertex
  /// `start_vertex` (e.g. the layers of a sweep whose linking curve spans bands of different
  /// spacing: KernelIntervals::edge_gradings). A grading whose count does not match is ignored.
  /// Default none (uniform nodes over the whole edge).
  struct EdgeGrading {
    int start_vertex = -1;
    std::vector<double> fractions;
  };
  std::map<int, EdgeGrading> edge_gradings;
};

struct QuadMeshStats {
  int kernels_mapped = 0, kernels_midpoint = 0;
  int relaxed_kernels = 0;  ///< kernels given an extra corner to make the intervals feasible
  int corner_retries = 0;   ///< rounds of meshing again with other corners for poor kernels
  double interval_cost = 0;
  bool interval_optimal = true;
  double seconds_intervals = 0, seconds_kernels = 0, seconds_smoothing = 0;
};

/// Meshes every kernel of `sd` with quads. Cells carry their kernel index; boundary line facets
/// carry the object edge id. Nodes on arcs lie exactly on the circle.
/// \throw InvalidArgument for a size <= 0. \throw InternalError if a kernel cannot be meshed.
/// \throw IntervalInfeasible if the kernels admit no interval assignment even with an extra corner
///   on a linked kernel (subdivide differently, e.g. with one cut per reflex corner, and retry).
Mesh mesh_quads(const subdivide::Subdivision2D& sd, const QuadMeshOptions& options = {},
                QuadMeshStats* stats = nullptr);

/// The interval assignment problem mesh_quads solves first on `sd` (before any relaxation):
/// one variable per curve of sd.curves (same index), targets and minima from `options` (size,
/// size_at, arcs, tips; not edge_intervals), and one IntervalKernel per kernel of sd.kernels with
/// its first corners. For callers that tie the face into a larger assignment through its boundary
/// curves (KernelCurve::object_edge of the curves with role Boundary).
/// \throw InvalidArgument for a size <= 0.
IntervalProblem quad_interval_problem(const subdivide::Subdivision2D& sd, const QuadMeshOptions& options);

/// Estimated number of quads for a face of area `area` at element size `size` (for the
/// too-many-elements guard).
double estimate_quads(double area, double size);

}  // namespace medmesh::meshing
