// Reading solids: STEP, BREP and IGES through the Gmsh SDK's OpenCASCADE kernel (in the CAD
// module, io/cad_face_gmsh.cpp), and STL (binary and ASCII) split into object faces by a feature
// angle. Issue 4, items 1-2.
#pragma once
#include <string>
#include <vector>

#include "geometry/solid.hpp"

namespace medmesh {

struct SolidReadOptions {
  /// STL only: two triangles sharing an edge belong to the same object face when their normals
  /// differ by less than this angle, in degrees. Default 30.
  double feature_angle = 30;
  /// Target edge length of the boundary triangulation (CAD files), relative to the bounding-box
  /// diagonal. Default 0.02; Gmsh also refines it by curvature.
  double mesh_size = 0.02;
  /// CAD files: when positive, the triangulation's target edge length in model units instead of
  /// mesh_size (kept within 0.001 and 0.1 of the diagonal). Default 0: mesh_size.
  double absolute_mesh_size = 0;
  /// CAD files: elements per full circle on curved faces (the boundary triangulation's size there is
  /// 2 pi R / this, R the face's smallest radius of curvature, but at least mesh_size / 50). Default
  /// 20. Tet meshes take the triangles as they are: their chords on a hole of radius R cut the
  /// hole's cross-section by about (2 pi^2 / 3) / n^2, so meshing asks for more.
  double elements_per_circle = 20;
  /// CAD files: when positive, the chords on curved faces come from a volume budget instead:
  /// short enough that the faceted boundary keeps the solids' volume within this share of it
  /// (0.0025: 0.25%), spent where it costs the fewest triangles (geometry/curvature_size.hpp), but
  /// with at most elements_per_circle and at least min_elements_per_circle per circle. Small holes
  /// and fillets, which hardly move the volume, then get few elements. Default 0: off.
  double volume_tolerance = 0;
  /// CAD files, with volume_tolerance: the fewest elements per full circle (no more than
  /// elements_per_circle: the smaller of the two is taken). Default 8.
  double min_elements_per_circle = 8;
  /// CAD files: free-form faces (B-splines, surfaces of revolution, ...) answer closest points
  /// from a sampled bicubic Hermite surface checked against Gmsh within 1e-6 of the diagonal
  /// (thread-parallel, ~20 us a query). false: ask Gmsh (OpenCASCADE's projection) under a lock
  /// instead, for comparisons (serialised, slower). Default true.
  bool sample_free_form = true;
  /// CAD files: forked processes that triangulate the faces. 1 = one, all faces at once (Gmsh's
  /// generate(2)); n > 1 = n at once, taking the faces one at a time, each meshed on its own: the
  /// same triangles for every n > 1 (other ones than with 1: Gmsh's all-at-once meshing of a face
  /// depends on the faces meshed before it), up to n times faster on n cores. 0 = one per core
  /// (2 to 4: the same triangles on every machine). Default 0.
  int mesher_processes = 0;
  /// When both are positive, a file whose solids' volume over element_size^3 passes max_elements
  /// is refused (ElementBudgetError); a CAD file before its boundary is triangulated (from
  /// OpenCASCADE's volume), which at a tiny size takes minutes. Default 0: no check.
  double element_size = 0;
  double max_elements = 0;
};

/// True for the extensions read_solids reads (.step .stp .brep .brp .igs .iges .stl, any case).
bool is_solid_file(const std::string& path);

/// Every solid of the file, one by one, in volume-tag order. A file read again with the same
/// options and unchanged bytes gives copies of the solids of that earlier read (the last few reads
/// are kept: no second triangulation); a rewritten file is read again.
/// \throw InputError (one line naming the file and the problem) for a missing, empty, unreadable
///        or garbage file, a file with surfaces but no solid, an open or non-manifold STL, or a
///        solid whose volume is not positive.
/// \throw ElementBudgetError (an InputError) as options.max_elements says.
std::vector<Solid> read_solids(const std::string& path, const SolidReadOptions& options = {});

/// The element budget of read_solids: throws ElementBudgetError naming `path` if
/// options.element_size and options.max_elements are positive and `volume` / element_size^3 passes
/// max_elements.
void check_element_budget(const std::string& path, double volume, const SolidReadOptions& options);

}  // namespace medmesh
