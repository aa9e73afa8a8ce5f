// Decomposition of a solid into kernels from its medial surface (issue 5, items 1-2), after the
// "Isolation of extruded regions" of Price, Stops & Butlin, "A medial object toolkit for meshing
// and other applications" (IMR 1995):
//  - candidate medial faces are those whose two defining entities (toolkit function 4) are object
//    faces; a candidate with taper (across the face) near 1 and aspect ratio (mean radius over the
//    square root of its area, intermediate function 2) under `thin_ratio` marks a thin extruded
//    region between its two faces (0 = every extruded region);
//  - the region is cut out one radius inside its bounding medial edges; between two planar parallel
//    faces the radius is half their distance everywhere on the sheet, and the bounding edges at a
//    junction lie under the re-entrant edges where other material meets the faces, i.e. on the rim
//    of the overlap of the two faces seen along their normal. The rim is taken from the faces'
//    edges (exact) rather than the medial face's triangulation, whose rim is ragged. A cut spans
//    from one defining face to the other: the offset rim curve extruded along the normal, slightly
//    beyond both faces (a plane along each straight side of the rim, a B-spline through the offset
//    points of the edge polylines' vertices where the rim is curved);
//  - no cut where the region ends at the solid's own boundary (the paper's end regions): where the
//    solid does not go on just beyond the rim (a wall closing the region, a hole through it);
//  - an open cut curve is extended along its end tangents until it leaves the solid, so it splits
//    it; a cut that still leaves a face inside a kernel is dropped (occ_cuts.hpp);
//  - cuts of different regions in one plane that overlap become one face (coplanar_cuts.hpp);
//  - junctions left to tets are capped where a rib or boss meets its plate (junction_caps);
//  - the cuts are applied with occ::fragment (occ_cuts.hpp): the kernels share their faces.
// Thin regions between other faces (coaxial cylinders, tapered walls) are reported but not cut.
// A solid that is one sweep as a whole (sweep_recognition.hpp: translational or rotational) is not
// cut; a chain of sweeps (a pipe run) is cut at its seams instead (decompose_at_seams).
#pragma once
#include <string>
#include <vector>

#include "geometry/solid.hpp"
#include "medial/medial_object.hpp"
#include "subdivide/kernel_model.hpp"

namespace medmesh::subdivide {

struct DecompositionOptions {
  /// A candidate region is thin when its medial face's aspect ratio (area-weighted mean radius /
  /// sqrt(area)) is below this. 0 = every extruded region, whatever its aspect. Default 0.25.
  double thin_ratio = 0.25;
  /// Taper across the medial face at least this counts as "near 1". The taper is the 5th over the
  /// 95th percentile of its radius by area (each node weighted by a third of its triangles' area:
  /// robust against the rims, where the radius leaves the wall's and the nodes are denser).
  /// Default 0.8.
  double min_taper = 0.8;
  /// Two planar defining faces are parallel when their outward normals are opposite within this
  /// angle (radians). Default 1e-3.
  double parallel_tolerance = 1e-3;
  /// The cut faces reach beyond both defining faces by this fraction of the region's thickness.
  /// Default 0.05.
  double overshoot = 0.05;
  /// Cap the junctions left to tets where a rib or a boss meets its plate (a planar face on the
  /// loop where the plate's face meets the walls rising from it), so that both pieces can be
  /// swept; kept only when the hex share of the volume grows. Default true.
  bool junction_caps = true;
  /// Merge the straight cuts of different regions that lie in one plane and overlap into one
  /// face, after moving parallel overlapping cuts closer than a radius onto one plane
  /// (coplanar_cuts.hpp: the feet of crossing ribs). A merged cut that the fragment drops as a
  /// whole is tried as its members again; one parallel to a kept junction cap is left out when
  /// that joins kernels at no loss of hex share (the ribs above a capped crossing: one sweep).
  /// Default true.
  bool merge_coplanar_cuts = true;
  /// When the solid stays whole (no cut planned, the cuts split nothing, or the cuts failed and
  /// the result falls back to one tet kernel): true = the model is that one kernel, its BREP
  /// written (what `subdivide` writes out); false = a model with no kernels and no file, for
  /// callers that mesh an uncut solid by other means (`mesh` gives it tets from the solid it has:
  /// the one-kernel BREP would cost a cut, a write and a surface meshing to read back; cuts that
  /// split nothing are then not read back either, and fallback_reason says so). Default true.
  bool whole_when_uncut = true;
  /// decompose_at_seams: where the solid has no smooth planar seams, cut a prism with steps at its
  /// levels instead (level_sections: a shaft with a keyway along part of it). `mesh` turns it off
  /// for solids that may have thin regions (plates with ribs and bosses keep the medial
  /// decomposition). Default true.
  bool levels = true;
  /// The convenience overload: medial surface sample step (0 = 1% of the diagonal, its default).
  double sample_step = 0;
  /// Folder of the kernels' BREP file. Empty = the system's temporary folder.
  std::string work_dir;
  /// Seconds each OpenCASCADE fragment may take (fragment_solid). One that runs out ends the
  /// cutting: no further tries, the solid stays whole (the report says why). Default 30.
  double fragment_time_limit = 30;
  /// Where the cuts leave out a cut of which some pieces split the solid (a cut along a medial
  /// edge that runs on past its region into a wider flange), cut again keeping those pieces
  /// (fragment_solid's trim_cuts), and keep that when the hex volume grows (i18o_s22: a wall
  /// boxed in as a sweep where all three cuts were dropped; i11o_s1 20% -> 29% hex). The whole
  /// cuts come first: trimmed pieces can split the kernels that the junction caps make sweeps
  /// (crossing ribs). false: never trimmed, as before 2026-12-25. Default true.
  bool trim_cuts = true;
};

/// One candidate extruded region: medial faces with the same pair of defining object faces.
struct ExtrudedRegion {
  std::vector<int> medial_faces;
  int face_a = -1, face_b = -1;   ///< the defining object faces
  double aspect_ratio = 0;        ///< of its largest medial face
  double taper = 1;               ///< taper of its largest medial face (see DecompositionOptions::min_taper)
  double thickness = 0;           ///< distance between the planes (planar parallel faces), else 2 r
  bool thin = false;              ///< passed the taper and aspect tests
  bool planar_parallel = false;
  /// Between two coaxial cylinders, each a full ring bounded by circles across the axis (a tube's
  /// wall, a cup's side): cut across the axis one radius inside each end at a junction.
  bool coaxial = false;
  int junction_edges = 0;         ///< runs of its rim at a junction (they get cuts)
  int end_edges = 0;              ///< rim loops with a part at an end region (no cut there)
  int cuts = 0;                   ///< cut sheets planned around it
  std::string note;               ///< why it was not isolated, if it was not
};

struct DecompositionReport {
  bool whole_sweep = false;       ///< the solid is one sweep: not cut
  int candidate_faces = 0;        ///< medial faces defined by two object faces
  std::vector<ExtrudedRegion> regions;
  int cuts_planned = 0, cuts_applied = 0, cuts_dropped = 0;
  int cuts_trimmed = 0;  ///< of the applied cuts, those kept in part (DecompositionOptions::trim_cuts)
  int junction_caps = 0;          ///< caps applied at junctions (DecompositionOptions::junction_caps)
  int straight_cuts = 0, curved_cuts = 0, closed_cuts = 0;
  int merged_cuts = 0;            ///< planned cuts merged into coplanar sections (coplanar_cuts.hpp)
  int snapped_cuts = 0;           ///< planned cuts moved onto a parallel cut's plane first
  /// Remarks on the run (cuts left out and why).
  std::vector<std::string> notes;
  /// Set when the decomposition fell back to one tet kernel: why.
  std::string fallback_reason;
  double volume_error = 0;        ///< |sum of kernel volumes - solid volume| / solid volume
  double seconds = 0;
};

/// The taper across a sheet that DecompositionOptions::min_taper is compared with: the 5th over the
/// 95th percentile of its radius by area (toolkit::face_taper's min / max is thrown off by the few
/// nodes at a sheet's rim that the medial surface places off the sheet; counting nodes instead of
/// area over-weights the rims, where the nodes are denser). 0 for a sheet without area.
double sheet_taper(const MedialFace& f);

/// Cuts `solid` into kernels from its medial object. The kernels' BREP is written to a new file in
/// options.work_dir (the caller owns it). Never throws for a valid CAD solid: if the cutting fails,
/// the result is one Tet kernel (the whole solid) and report->fallback_reason says why (no kernel
/// and no file with options.whole_when_uncut false, also when no cut is planned).
/// \pre medial is the medial surface of `solid` (compute_medial_surface); `solid` was read by
///      read_solids from a STEP/BREP/IGES file (solid.source, volume solid.id).
/// \throw InputError if the solid is not from a CAD file (an STL has no BREP to cut) or its file
///        cannot be read again; InvalidArgument for a 2D medial object or bad options.
KernelModel decompose_solid(const Solid& solid, const MedialObject& medial, const DecompositionOptions& options = {},
                            DecompositionReport* report = nullptr);

/// False when no thin extruded region can be isolated in `solid`, decided without its medial surface
/// (to skip that cost): between two planar parallel faces facing each other across a thickness t the
/// sheet's radius is t / 2 and its area at most the smaller face's area A, so its aspect ratio is at
/// least (t / 2) / sqrt(A); when that reaches options.thin_ratio for every such pair, no region is thin.
/// The same bound holds between two coaxial cylinders (t the difference of their radii). Always true
/// for thin_ratio 0. Only planar parallel and coaxial regions are cut (see above), so false means
/// decompose_solid would leave the solid whole.
/// \pre solid.boundary tagged by face (as read_solids gives).
bool may_have_thin_regions(const Solid& solid, const DecompositionOptions& options = {});

/// The thinnest wall of the pairs may_have_thin_regions looks at (every pair of facing planar
/// faces and of coaxial cylinders for thin_ratio 0): the smallest t among those that pass its
/// bound; infinite when none does. A medial surface meant to find those regions needs samples
/// closer than that across them (the medial surface's step: `mesh` takes at most twice it).
/// \pre as may_have_thin_regions.
double thinnest_candidate_wall(const Solid& solid, const DecompositionOptions& options = {});

/// A solid that is a chain of sweeps (a pipe run: straight, bend, straight) cut at the planar
/// sections of its smooth seams (seam_split.hpp) into kernels that are all sweeps (translational
/// or rotational), sharing their faces. The model has no kernels (and no file is left) when the
/// solid has no such seam, the cut fails, or a piece is no sweep; report->fallback_reason then
/// says why. Needs no medial surface. The caller owns km.brep_path.
/// \pre as decompose_solid.
/// \throw InputError as decompose_solid.
KernelModel decompose_at_seams(const Solid& solid, const DecompositionOptions& options = {},
                               DecompositionReport* report = nullptr);

/// The same, computing the medial surface first (options.sample_step).
KernelModel decompose_solid(const Solid& solid, const DecompositionOptions& options = {},
                            DecompositionReport* report = nullptr);

}  // namespace medmesh::subdivide
