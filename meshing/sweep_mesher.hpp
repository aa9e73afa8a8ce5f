// All-hex meshing of a translational sweep (issue 5, item 4): the source face is meshed with the
// 2D medial quad mesher (quad_mesher_2d.hpp: medial axis, kernels, interval assignment, TFI and
// midpoint subdivision) in its plane's 2D frame, and the quads are extruded in layers along the
// sweep direction to the target face (one-to-one sweeping, Blacker 1996). Every node of layer k is
// the source node translated by k * height / layers (or by the given fraction of the height for
// layer k: SweepMeshOptions::layer_fractions): the linking faces (which contain the sweep
// direction) are met exactly, and the side quads are structured. A rotational sweep (a bend) turns
// the source nodes about its axis by the same fractions of its angle instead.
#pragma once
#include <array>
#include <map>
#include <memory>
#include <string>

#include "geometry/face.hpp"
#include "geometry/solid.hpp"
#include "meshing/mesh.hpp"
#include "meshing/quad_mesher_2d.hpp"
#include "subdivide/kernels_2d.hpp"
#include "subdivide/sweep_recognition.hpp"

namespace medmesh::meshing {

struct SweepMeshOptions {
  /// Target element size. \pre > 0. It also sets quad.size.
  double size = 1.0;
  /// Number of layers from source to target; 0 (default): round(height / size), but at least
  /// min_sweep_layers (kernel_intervals.hpp) with bend_volume_budget (bends: fine enough to keep
  /// their volume).
  int layers = 0;
  /// The most hexes the sweep may make (source quads x layers): past it, UsageError naming the
  /// layers, before any hex is made (a --layers of 10^8 would fill the memory). 0 (default): no
  /// limit.
  double max_hexes = 0;
  /// Bends: the volume their layers may lose, as a fraction of the bend's. Default 0.0005: with
  /// the source arcs' chords (QuadMeshOptions::arc_area_budget, 0.004 of the section) a swept
  /// kernel keeps its volume within 0.45%.
  double bend_volume_budget = 0.0005;
  /// Heights of the layer planes 0..layers as fractions of the sweep height: layers + 1 values
  /// from 0 to 1, increasing (KernelIntervals::layer_fractions puts a plane through every vertex
  /// part way along a linking side). Empty (default): uniform, k / layers. Used only with layers > 0.
  std::vector<double> layer_fractions;
  /// Options of the source-face quad mesher (its `size` is replaced by `size`).
  QuadMeshOptions quad;
  /// Kernel id given to every hex. Default 0.
  int kernel = 0;
  /// Source face id -> its medial subdivision, made already (KernelIntervals::source_subdivisions);
  /// a face not in it is read and subdivided here. Default none.
  std::map<int, std::shared_ptr<const subdivide::Subdivision2D>> source_subdivisions;
  /// Source face id -> its quads as corner points in space, given by a neighbouring kernel that
  /// meshed that face already (a sweep stacked on another: its source is the other's target). Such
  /// a face is not meshed again: its quads are swept as they are, so both kernels share them.
  /// Their boundary edges take the face's CAD edge they lie on. Default none.
  std::map<int, std::vector<std::array<Vec3, 4>>> source_quads;
};

struct SweepMeshStats {
  int layers = 0;
  std::size_t source_quads = 0;
  std::size_t source_kernels = 0;   ///< 2D kernels of the source face
  double seconds_read = 0, seconds_source = 0, seconds_extrude = 0;
};

/// Sweeps the quad mesh of `source` (a planar face in the 2D frame `frame` = origin, u axis, v axis
/// of its plane in 3D) along `sweep`. Hex8 cells carry `options.kernel`; boundary Quad4 facets are
/// oriented outwards and carry the source face id, the target face id, and for side quads the
/// linking face of the source edge they sweep (sweep.linking_face_of_edge).
/// \pre source is the source face of `sweep` in that frame.
/// \throw InvalidArgument for a size <= 0, layers < 0, or layer_fractions not layers + 1 increasing
///        values from 0 to 1.
/// \throw InternalError if a source boundary edge has no linking face or a hex comes out inverted.
/// \throw UsageError if the hexes would pass options.max_hexes.
/// \throw IntervalInfeasible, InternalError from mesh_quads.
Mesh sweep_mesh(const FacePtr& source, const std::array<Vec3, 3>& frame, const subdivide::SweepSpec& sweep,
                const SweepMeshOptions& options = {}, SweepMeshStats* stats = nullptr);

/// The same on a CAD solid: reads the source face from solid.source (io/cad_face.hpp, read_cad_face,
/// whose ids are the solid's Gmsh tags). A source side of several faces (sweep.source_faces) is
/// meshed face by face (options from source_face_quad_options) and joined where their boundary
/// nodes coincide; the source facets carry the face they lie on.
/// \throw InputError if a source face cannot be read as a planar face.
/// \throw InternalError if the source faces' meshes do not match along their common curves (give
///        them the same totals there: QuadMeshOptions::edge_intervals); as sweep_mesh otherwise.
Mesh sweep_mesh(const Solid& solid, const subdivide::SweepSpec& sweep, const SweepMeshOptions& options = {},
                SweepMeshStats* stats = nullptr);

/// The quad mesher's options for one face of a sweep's source side of area `side_area` (the sum
/// over source_faces): the arcs' chord budget (QuadMeshOptions::arc_area_budget, a fraction of the
/// face's area) scaled by side_area / face_area, so that it stays a fraction of the whole section
/// and a small face (a boss's footprint) does not force many intervals onto the arc it shares.
/// A rotational sweep's section keeps every arc within its share (QuadMeshOptions::
/// net_opposite_arcs false: its arcs' errors weigh by their distance from the axis).
QuadMeshOptions source_face_quad_options(QuadMeshOptions quad, double face_area, double side_area, bool rotational = false);

/// The quad mesh of a planar face by the medial quad mesher (medial axis, subdivide_face,
/// mesh_quads), subdividing again with one bisecting cut per reflex corner if the kernels admit no
/// interval assignment (as `medmesh quad` does). `kernels` receives the number of 2D kernels.
/// \throw InternalError if both subdivisions fail.
Mesh mesh_face_quads(const FacePtr& face, const QuadMeshOptions& options, std::size_t* kernels = nullptr);

}  // namespace medmesh::meshing
