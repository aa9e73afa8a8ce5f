// Cutting a CAD solid into kernels with OpenCASCADE (issue 5, item 2): the cut surfaces are built
// as OCC faces (a directrix curve extruded along a vector) and applied with occ::fragment, so that
// the kernels share their faces conformally. The Gmsh/OCC code lives in the module medmesh_occ
// (subdivide/occ_cuts_gmsh.cpp), loaded with dlopen on the first call; no Gmsh type appears here.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "core/vec.hpp"

namespace medmesh::subdivide {

/// One cut surface: the directrix swept by `extrusion`.
struct CutSheet {
  std::vector<Vec3> directrix;  ///< >= 2 points (straight: the segment front-back; else a spline through them)
  bool straight = false;
  bool closed = false;          ///< a periodic spline through the points (front and back distinct)
  bool polyline = false;        ///< line segments between the points instead of a spline
  Vec3 extrusion;               ///< the directrix is translated along this to make the face
  /// The directrix lies on a circle of centre `centre` in the plane normal to `extrusion`: the
  /// cut is then that exact circle (closed) or its arc from the first point to the last through
  /// the others, so that the cut faces are cylinders (arcs in the kernels' faces, not splines).
  bool circular = false;
  Vec3 centre;
  /// When not empty, the cut is instead the planar face bounded by curves of the solid itself:
  /// the curve nearest to each of these points (one point per curve, in order around the loop),
  /// e.g. the loop where a boss meets the plate it stands on. Bounded by the exact curves, it
  /// splits the solid there without slivers. directrix and extrusion are then unused.
  std::vector<Vec3> cap_curves;
  /// When true (and cap_curves empty), the cut is the part inside the solid of the planar polygon
  /// `directrix` (closed, >= 3 points): the solid's section there, bounded exactly by its surface,
  /// e.g. across a plate's wall that runs on into the rib standing on it. extrusion is unused.
  bool section = false;
  /// Section only: polygons (closed, >= 3 points each, in the directrix's plane, inside it) cut out
  /// of the directrix polygon, e.g. the hole of the ring where the feet cuts of a box's four walls
  /// meet (their union, merge_coplanar_cuts).
  std::vector<std::vector<Vec3>> holes;
};

struct FragmentResult {
  int volumes = 0;                 ///< kernels written
  std::vector<int> dropped_cuts;   ///< indices of cuts left out: they did not split the solid where
                                   ///< they entered it (a piece of the face stayed inside a kernel)
  std::vector<int> applied_cuts;   ///< indices of cuts that split the solid
  std::vector<int> trimmed_cuts;   ///< the applied cuts of which only some pieces were kept (trim_cuts)
  std::vector<int> trimmable_cuts; ///< dropped cuts with pieces that split: kept in part with trim_cuts
                                   ///< (without it, or when the trimmed fragment was refused)
};

/// Fragments volume `volume` of the CAD file `cad_path` with `cuts` and writes the resulting volumes
/// (only them: pieces of the cut faces outside the solid are removed) to the BREP file `brep_out`.
/// A cut that leaves a piece of face inside a kernel (it does not split the solid there) is dropped
/// and the fragment redone without it. Pieces of caps and sections on the solid's own faces (a
/// disc over a face beyond the material) are neither: they split nothing and stay boundary. With
/// no cuts the solid alone is written.
/// With `trim_cuts`, a cut of which some pieces split the solid and others do not (cut apart by the
/// other cuts or by the solid's faces: a cut along a medial edge that runs on past its region into
/// a wider flange, where it is a slit) keeps the pieces that split: the solid is cut again by them
/// alone (after the cuts that split nothing anywhere are dropped). If that leaves a piece that
/// splits nothing, a volume next to the trimmed pieces under 1e-3 of the solid's (a far piece that
/// clips a sliver), or fails, such cuts are dropped as without trim_cuts.
/// \pre cad_path is a STEP/BREP/IGES file read_solids reads; `volume` is one of its volume tags.
/// With cuts, OpenCASCADE runs in a forked child that is stopped after `time_limit_seconds` (a
/// Boolean of a solid with many cuts can run for many minutes; the shared models' take 0.03-0.9 s).
/// \throw InputError if the file cannot be read or has no such volume; TimeLimitError past the time
///        limit (no file written); InternalError if OCC fails or the module cannot be loaded;
///        InvalidArgument for a malformed cut or a time limit that is not positive.
FragmentResult fragment_solid(const std::string& cad_path, int volume, const std::vector<CutSheet>& cuts,
                              const std::string& brep_out, double time_limit_seconds = 30, bool trim_cuts = true);

/// The volumes of the BREP file `brep_path` as one STEP file's text, each solid (product) named:
/// `names` maps volume tag -> name (volumes without a name keep OCC's). Readers that keep product
/// names (Gmsh, FreeCAD, ...) show them as the solids' names.
/// \throw InternalError if OCC cannot write the file or the solids cannot be matched to the names.
std::string named_step_text(const std::string& brep_path, const std::vector<std::pair<int, std::string>>& names);

/// The volumes of several BREP files (the kernels of the solids of one input) as one STEP file's
/// text: `names[f]` names the volumes of `brep_paths[f]` as above (tags as that file reads alone).
/// \pre names.size() == brep_paths.size().
/// \throw InvalidArgument if the sizes differ or no file is given; InternalError as above.
std::string named_step_text(const std::vector<std::string>& brep_paths,
                            const std::vector<std::vector<std::pair<int, std::string>>>& names);

}  // namespace medmesh::subdivide
