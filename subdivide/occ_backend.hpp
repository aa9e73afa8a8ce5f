// The interface between subdivide/occ_cuts.cpp and the Gmsh module medmesh_occ
// (subdivide/occ_cuts_gmsh.cpp), which exports `extern "C" const OccBackend* medmesh_occ_backend()`.
// Internal to those two files.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "subdivide/occ_cuts.hpp"

namespace medmesh::subdivide::detail {

struct OccBackend {
  FragmentResult (*fragment_solid)(const std::string& cad_path, int volume, const std::vector<CutSheet>& cuts,
                                   const std::string& brep_out, double time_limit_seconds, bool trim_cuts);
  /// Writes the volumes of the BREP files brep_paths to one file step_out (OCC's STEP writer) and
  /// returns, for the k-th solid of the written file (k from 1, the order of its products), the
  /// file (index into brep_paths) and the volume tag (as that file reads alone) it came from.
  std::vector<std::pair<int, int>> (*write_step)(const std::vector<std::string>& brep_paths, const std::string& step_out);
};

inline constexpr const char* kOccBackendSymbol = "medmesh_occ_backend";

}  // namespace medmesh::subdivide::detail
