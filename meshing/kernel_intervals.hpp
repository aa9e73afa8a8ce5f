// Interval assignment over the hex kernels of a solid (issue 5, item 5): one number of mesh edges
// per CAD curve of the fragmented model, chosen together for every sweep and mapped kernel, so that
// two kernels sharing a curve (and the faces around it) put the same number of nodes there and can
// share one mesh of their common face. This is the 3D interval assignment of sweeping and mapping
// schemes (Mitchell, "High fidelity interval assignment", 1997; Mitchell, "Simple and fast interval
// assignment using nonlinear and piecewise linear objectives", 2013), built on the 2D solver
// (interval_assignment.hpp).
//
// Variables: every curve of a hex kernel (one per BREP edge id, so a curve shared by kernels is
// one variable), the layers of every sweep, and the curves of every sweep's source-face kernel
// subdivision (medial axis and subdivide_face, as the sweep mesher makes it). Constraints, all of
// the form "sum over a set of curves = sum over another set" (written as mapped 4-sided rows with a
// free dummy on the other two sides), plus the 2D rows of each source face:
//  - sweep: each linking curve (a kernel edge on neither the source nor the target face) = its
//    layers; where a linking side has a vertex part way (a neighbour's corner imprinted on it),
//    the layers are split in bands between the heights of such vertices (one variable each, their
//    sum = the layers) and each linking curve = the bands it spans; each source curve = the target curve it is swept onto; each source curve = the sum
//    of its pieces in the source face's subdivision, whose own kernels (mapped or midpoint) must
//    be feasible too;
//  - mapped (a logical cube): the four edges of each logical direction are equal.
// Targets: length / size for curves, height / size for layers (or the fixed `layers`); the 2D
// targets of the source faces as the quad mesher sets them (size, arcs, tips). Objective: the
// squared stretch (IntervalObjective::StretchSquared: symmetric in the ratio, and it shares an
// excess out over a chain of curves).
//
// If the source faces' 2D rows make the whole problem infeasible, it is solved again without them
// (the quad mesher may then add corners to meet the totals it is given); if that fails too, the
// call throws and the caller meshes each kernel on its own.
#pragma once
#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "geometry/solid.hpp"
#include "meshing/quad_mesher_2d.hpp"
#include "meshing/sweep_mesher.hpp"
#include "subdivide/mapped_recognition.hpp"
#include "subdivide/sweep_recognition.hpp"

namespace medmesh::meshing {

/// A hex kernel to assign: a sweep (sweep set) or a logical cube (cube set). The solid's edge ids
/// are the model's (all kernels read from one BREP file), so shared curves are recognised by id.
struct HexKernelIntervals {
  int kernel = -1;                  ///< caller's index, used as the key of the result
  const Solid* solid = nullptr;     ///< \pre not null, read with read_solids (topology, polylines)
  bool sweep = true;                ///< true: `sweep_spec` is used; false: `cube`
  subdivide::SweepSpec sweep_spec;
  subdivide::MappedSpec cube;
};

struct KernelIntervalOptions {
  /// Target element size. \pre > 0.
  double size = 1.0;
  /// Layers of every sweep, fixed; 0 (default): free, with target height / size.
  int layers = 0;
  /// Bends (rotational sweeps): the volume their straight-edged layers may lose, as a fraction of
  /// the bend's (min_sweep_layers). Default 0.0005.
  double bend_volume_budget = 0.0005;
  /// Options of the source faces' quad mesher (targets of their curves); its size is replaced.
  QuadMeshOptions quad;
  /// Branching budget of the solver per connected component (IntervalOptions). Default 1000.
  int max_branch_nodes = 1000;
};

struct KernelIntervals {
  std::map<int, int> edge_intervals;           ///< BREP edge id -> intervals
  std::map<int, int> layers;                   ///< sweep kernel -> layers
  /// Sweep kernel -> heights of its layer planes 0..layers as fractions of the sweep (0 to 1), for
  /// a sweep whose linking sides have vertices part way (SweepMeshOptions::layer_fractions); a
  /// kernel not in it has uniform layers.
  std::map<int, std::vector<double>> layer_fractions;
  /// Where the nodes of some curves lie (for the quad mesher of a face that has them:
  /// QuadMeshOptions::edge_gradings): linking curves spanning several such bands; target curves of
  /// several source curves; and an edge between two source faces of a split source side that one
  /// face's subdivision cuts into pieces and the other has whole, at that face's pieces (each piece
  /// even), where every hex kernel with it meshes it from a source face and no other kernel has
  /// its swept image.
  std::map<int, QuadMeshOptions::EdgeGrading> edge_gradings;
  std::map<int, std::array<int, 3>> mapped;    ///< cube kernel -> intervals along logical i, j, k
  /// Source face id -> the medial subdivision its rows came from, for the sweep mesher to mesh
  /// (SweepMeshOptions::source_subdivisions) instead of computing it again.
  std::map<int, std::shared_ptr<const subdivide::Subdivision2D>> source_subdivisions;
  bool with_source_faces = true;  ///< false: solved without the source faces' 2D rows
  bool optimal = true;            ///< the solver proved its optimum
  double cost = 0;
  int variables = 0, rows = 0;
  double seconds = 0;
  std::vector<std::string> notes;  ///< e.g. a source face that could not be read (its rows left out)
};

/// The fewest layers of a sweep: 1; for a rotational sweep (a bend) enough that no layer turns by
/// more than sqrt(6 budget) radians. A layer of straight-edged hexes between two sections turned by
/// theta holds sin(theta) / theta ~ 1 - theta^2 / 6 of the bend's volume there (its section, seen
/// along the chord, times the chord through the section's centroid), whatever the section: a
/// 90-degree bend of a pipe in 9 layers loses 0.5% of its volume, in 29 (budget 0.0005) 0.05%.
/// \pre budget > 0.
int min_sweep_layers(const subdivide::SweepSpec& sweep, double bend_volume_budget);

/// Assigns intervals to every curve of `kernels` together, as described above.
/// \throw InvalidArgument for size <= 0, layers < 0 or a null solid.
/// \throw InputError (IntervalInfeasible) if even the rows without the source faces have no
///        integer solution (e.g. a fixed layer count that two kernels' shared curves forbid).
KernelIntervals assign_kernel_intervals(const std::vector<HexKernelIntervals>& kernels,
                                        const KernelIntervalOptions& options = {});

/// Puts what `iv` assigned to sweep kernel `kernel` into the sweep mesher's options: its layers
/// (and their fractions), every curve's total and grading, the source faces' subdivisions.
/// \return false (options unchanged) if `iv` has no layers for that kernel.
bool use_kernel_intervals(const KernelIntervals& iv, int kernel, SweepMeshOptions& options);

}  // namespace medmesh::meshing
