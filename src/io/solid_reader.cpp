// read_solids: CAD files go to the Gmsh module (io/cad_solid_gmsh.cpp, loaded on the first CAD
// file), STL files to the reader in io/stl_solid.cpp.
#include "io/solid_reader.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/errors.hpp"
#include "io/cad_backend.hpp"
#include "io/cad_face.hpp"
#include "io/input_file.hpp"
#include "io/stl_solid.hpp"

namespace medmesh {

namespace {
std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}
}  // namespace

bool is_solid_file(const std::string& path) { return is_cad_file(path) || lower_extension(path) == ".stl"; }

std::vector<Solid> read_solids(const std::string& path, const SolidReadOptions& options) {
  if (!(options.feature_angle >= 0 && options.feature_angle <= 180))
    throw InvalidArgument("read_solids: feature_angle must be in [0, 180] degrees");
  if (!(options.mesh_size > 0 && options.mesh_size < 1e300))
    throw InvalidArgument("read_solids: mesh_size must be positive");
  if (!is_solid_file(path)) {
    std::string ext = lower_extension(path);
    throw InputError(path + ": unknown solid file extension " + (ext.empty() ? std::string("(none)") : "\"" + ext + "\"") +
                     " (expected .step, .stp, .brep, .brp, .igs, .iges or .stl)");
  }
  { open_input_file(path); }  // missing, a directory, unreadable: before loading Gmsh
  if (lower_extension(path) == ".stl") {
    std::vector<Solid> out;
    out.push_back(read_stl_solid(path, options));
    return out;
  }
  return detail::cad_backend().read_cad_solids(path, options);
}

}  // namespace medmesh
