// The plain call between meshing/tet_mesher.cpp and the TetGen module (meshing/tetgen_module.cpp,
// libmedmesh_tetgen.so). No TetGen type here.
//
// Why a module: Gmsh's shared library carries its own, different build of TetGen's classes under
// the same symbol names (tetgenmesh::...). In a program that also links or loads Gmsh, libtet's
// internal calls would bind to Gmsh's copies and corrupt the heap. The module is opened with
// RTLD_LOCAL | RTLD_DEEPBIND, so libtet resolves its own symbols first and stays out of the global
// scope (Gmsh keeps its own copies too).
#pragma once
#include <atomic>
#include <string>
#include <vector>

namespace medmesh::meshing::detail {

struct TetgenInput {
  std::vector<double> points;  ///< x y z per point
  std::vector<int> triangles;  ///< 3 point indices (from 0) per boundary triangle
  std::vector<double> holes;   ///< x y z of a point inside every cavity
  double radius_edge_ratio = 1.5;
  double min_dihedral = 10;    ///< degrees
  double max_volume = -1;      ///< <= 0: none
  int steiner_left = -1;       ///< < 0: no bound
  /// If set: polled while TetGen runs; once true, TetGen is stopped and the code is -3.
  const std::atomic<bool>* cancel = nullptr;
};

struct TetgenOutput {
  int code = 0;                ///< 0 ok; TetGen's terminatetetgen code; -1 out of memory; -2 other; -3 cancelled
  std::string message;         ///< for code -2
  std::vector<double> points;  ///< input points first
  std::vector<int> tets;       ///< 4 point indices per tet
};

/// Symbol of the module's entry point, a `void (*)(const TetgenInput&, TetgenOutput&)` that never throws.
inline constexpr const char* kTetgenEntrySymbol = "medmesh_tetgen_run";
using TetgenEntry = void (*)(const TetgenInput&, TetgenOutput&);

}  // namespace medmesh::meshing::detail
