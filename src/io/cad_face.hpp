// Planar faces of CAD files (STEP, BREP, IGES) through the Gmsh SDK and OpenCASCADE.
// The Gmsh backend lives in cad_face_gmsh.cpp only (the module medmesh_cad, loaded on first use).
#pragma once
#include <string>
#include <vector>

#include "geometry/face.hpp"

namespace medmesh {

struct CadFaceOptions {
  /// Largest distance between consecutive points when a curve that is neither a line nor a circle
  /// (B-spline, ellipse...) is turned into a polyline, relative to the face diagonal. Default 1e-3.
  double polyline_step = 1e-3;
  /// Largest deviation from the best-fit plane, relative to the face diagonal. Default 1e-7.
  double planarity_tolerance = 1e-7;
};

/// True for the extensions read by read_cad_face (.step .stp .brep .brp .igs .iges, any case).
bool is_cad_file(const std::string& path);

/// Reads surface `face_tag` of a CAD file as a planar Face, in the plane's own 2D frame
/// (origin and axes reported in `frame` if not null: origin, u axis, v axis, 3 x 3 values).
/// Object ids are the Gmsh tags after occ.importShapes + synchronize: edges are curve tags,
/// vertices point tags. Lines and circles stay exact; other curves become polylines.
/// Gmsh is initialised if needed (silently: General.Terminal = 0) and its current model is
/// replaced by the file's, which stays loaded afterwards (callers may query it with Gmsh).
/// \throw InputError if the file is missing/unreadable/not CAD, the tag does not exist,
///        or the face is not planar; and every failure of validate_face.
Face read_cad_face(const std::string& path, int face_tag, const CadFaceOptions& options = {},
                   std::vector<double>* frame = nullptr);

/// Tags of the planar surfaces of a CAD file (for messages and `medmesh inspect`).
std::vector<int> planar_face_tags(const std::string& path);

}  // namespace medmesh
