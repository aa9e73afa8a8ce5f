// Opening medmesh's backend modules (the Gmsh readers, the OCC cuts, the Gmsh surface mesher, TetGen)
// with dlopen: each backend is a shared module loaded on first use, so that programs that do not
// need it do not load Gmsh's ~90 libraries, and TetGen can be bound apart from Gmsh's own copy.
#pragma once
#include <string>

namespace medmesh {

/// A symbol of a loaded module, or why it could not be had.
struct ModuleSymbol {
  void* symbol = nullptr;
  std::string error;  ///< one line when symbol is null
};

/// Opens the module whose build path is `built_path`, first looking for a file of the same name next
/// to the running executable (an installed layout), then at `built_path`, and returns `symbol` from
/// the first that opens and has it. `deep_bind`: RTLD_DEEPBIND, the module's own symbols first (for
/// TetGen, whose class names Gmsh's library also carries).
ModuleSymbol load_module_symbol(const std::string& built_path, const char* symbol, bool deep_bind = false);

}  // namespace medmesh
