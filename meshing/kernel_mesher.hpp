// Conformal meshing of the kernels of a solid and their assembly into one mesh (issue 5, items 4-6).
//
// Input: a subdivide::KernelModel, the kernels of one solid fragmented so that neighbours share
// faces. Every sweep (or mapped) kernel that is a translational sweep is meshed all-hex by
// sweep_mesh (one-to-one sweeping, Blacker 1996); one that is no sweep but a logical cube by
// mapped_mesh (transfinite interpolation, taking the nodes the sweeps put on its edges, so that
// their shared faces can agree); every other kernel by TetGen (mesh_volume_tets)
// with pyramids on the hex quads it touches, so that hex-dominant meshes stay conformal
// (the "pyramid transition" of Owen, Canann & Saigal, "Pyramid elements for maintaining
// tetrahedra to hexahedra conformability", 1997).
//
// Conformity across kernels:
//  - Two hex kernels sharing a face or a curve must have the same nodes there. The node counts of
//    every curve, the layers of every sweep and the intervals of every logical cube are chosen
//    together first (interval assignment over the hex kernels, kernel_intervals.hpp); the sweeps'
//    source faces are then meshed with those counts on their curves. Where two kernels still differ
//    (a face split differently by the two source-face subdivisions, or no assignment), the smaller
//    kernel (by volume) is meshed with tets instead, with a warning naming it.
//  - The faces of tet kernels are meshed once for the whole model by Gmsh's 2D mesher (in a forked
//    child, meshing/gmsh_surface_module.cpp), with the node count of every curve the hex kernels
//    mesh fixed (transfinite curves); Gmsh's nodes on those curves are then replaced by the hex
//    nodes matched by order along the curve, so the match is topological even where positions
//    differ slightly. A face shared by a tet and a hex kernel takes the hex quads (pyramids there).
//  - If the tets of a kernel cannot be made on that boundary, its hex neighbours are meshed with
//    tets too (warning) and the model is meshed again. If Gmsh's surface mesher fails on the model
//    (after attempts without curvature sizing and with other algorithms), every kernel is meshed
//    with tets on the triangulation the solid reader made of the whole model (warning).
//
// Assembly: one node numbering; cells carry the kernel index (position in model.kernels);
// boundary facets only on faces of one kernel, tagged with the ORIGINAL face of the input solid
// (KernelModel::original_face); faces shared by two kernels carry no facet. kernel_names and
// kernel_schemes are filled, so the writers give a physical group per kernel and per CAD face.
// The result is checked (mesh_assembly_check.hpp) before it is returned.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "meshing/mesh.hpp"
#include "meshing/quad_mesher_2d.hpp"
#include "meshing/sweep_mesher.hpp"
#include "meshing/tet_mesher.hpp"
#include "subdivide/kernel_model.hpp"

namespace medmesh::meshing {

struct KernelMeshOptions {
  /// Target element size (absolute). \pre > 0.
  double size = 1.0;
  /// Layers of every sweep; 0 (default): from the sweep height and the size.
  int layers = 0;
  /// The most hexes one sweep may make (SweepMeshOptions::max_hexes; UsageError past it). 0
  /// (default): no limit.
  double max_hexes_per_sweep = 0;
  /// false: every kernel with tets (the CLI's --scheme tet). Default true.
  bool hex = true;
  /// Interval assignment over all hex kernels together (kernel_intervals.hpp), so that shared
  /// curves get one node count; a sweep whose source face another sweep meshed already then
  /// sweeps those quads (stacked sweeps share the face). false: each hex kernel takes its counts
  /// and meshes its source on its own (and a pair that disagrees loses the smaller one to tets).
  /// Default true.
  bool assign_intervals = true;
  /// Options of the source-face quad mesher (its size is replaced by `size`).
  QuadMeshOptions quad;
  /// Bends: the volume their layers may lose, as a fraction of the bend's (min_sweep_layers).
  /// Default 0.0005 (SweepMeshOptions::bend_volume_budget).
  double bend_volume_budget = 0.0005;
  /// Options of the tet mesher (size and kernel are replaced by `size` and the kernel index).
  TetMeshOptions tet;
  /// Curved faces of the tet kernels: at most `elements_per_circle` and at least
  /// `min_elements_per_circle` elements per full circle, in between the chords that keep the
  /// faceted model's volume within `volume_tolerance` of the CAD volume with the fewest triangles
  /// (geometry/curvature_size.hpp; 0: elements_per_circle alone). Defaults 26, 8, 0.004: 26 per
  /// circle alone keeps every shared model within 0.45%, and the budget thins out small holes
  /// and fillets within 0.4%, four fifths of the 0.5% the meshes promise (0.0025 before
  /// 2026-12-25: 1.2x-1.6x the triangles on the shared models' fillets and holes, for errors the
  /// promise does not need).
  double elements_per_circle = 26;
  double min_elements_per_circle = 8;
  double volume_tolerance = 0.004;
  /// Longest time Gmsh's surface mesher may take, in seconds. Default 120.
  double surface_timeout_seconds = 120;
  /// Called with one line per stage and per kernel (progress for a command line); may be empty.
  std::function<void(const std::string&)> progress;
};

/// What happened to one kernel.
struct KernelOutcome {
  int volume = -1;                ///< volume tag in the BREP
  std::string name;
  subdivide::KernelScheme requested = subdivide::KernelScheme::Tet;
  MeshScheme scheme = MeshScheme::Unspecified;  ///< the scheme taken
  std::size_t cells = 0;
  double mesh_volume = 0;         ///< sum of its cells' volumes
  double cad_volume = 0;          ///< OCC volume of the kernel (as read)
  std::string fallback;           ///< why a hex kernel was meshed with tets; empty otherwise
};

struct KernelMeshReport {
  std::vector<KernelOutcome> kernels;   ///< one per model kernel, same order
  double mesh_volume = 0, hex_volume = 0;
  double hex_share = 0;                 ///< hex_volume / mesh_volume
  std::vector<std::string> warnings;    ///< one line each (the fallbacks)
  bool intervals_assigned = false;      ///< the hex kernels' counts came from one interval assignment
  std::vector<std::string> interval_notes;
  double seconds_intervals = 0;
  int attempts = 0;                     ///< times the tet kernels were meshed (> 1 after a fallback)
  double seconds_hex = 0, seconds_surface = 0, seconds_tet = 0;
};

/// Meshes every kernel of `model` and assembles one conformal mesh, as described above.
/// \pre model.brep_path names the fragmented kernels; model.kernels[i].volume are volumes of it.
/// \throw InvalidArgument for a size <= 0 or layers < 0.
/// \throw InputError for an unreadable BREP, a kernel volume missing from it, a face of one kernel
///        with no original face, or a face of more than two kernels.
/// \throw InternalError when TetGen fails on a kernel with no hex neighbour left to give up (or
///        on the reader's triangulation), or when the assembled mesh fails its checks.
Mesh mesh_kernels(const subdivide::KernelModel& model, const KernelMeshOptions& options = {},
                  KernelMeshReport* report = nullptr);

}  // namespace medmesh::meshing
