// Loads the Gmsh module medmesh_occ (occ_cuts_gmsh.cpp) on the first call, as io/cad_face.cpp
// loads the CAD reader: next to the running executable, then where the build put it
// (MEDMESH_OCC_MODULE). Names the solids of the STEP text (OCC's writer in Gmsh 4.8 writes no
// entity names: the product names are set here).
#include "subdivide/occ_cuts.hpp"

#include "core/module_loader.hpp"


#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <system_error>
#include <unistd.h>

#include "core/errors.hpp"
#include "core/temp_files.hpp"
#include "subdivide/occ_backend.hpp"

#ifndef MEDMESH_OCC_MODULE
#define MEDMESH_OCC_MODULE "libmedmesh_occ.so"
#endif

namespace medmesh::subdivide {
namespace {

struct Loaded {
  const detail::OccBackend* backend = nullptr;
  std::string error;
};

Loaded load() {
  using Entry = const detail::OccBackend* (*)();
  const ModuleSymbol m = load_module_symbol(MEDMESH_OCC_MODULE, detail::kOccBackendSymbol);
  Loaded out;
  if (m.symbol) out.backend = reinterpret_cast<Entry>(m.symbol)();
  else out.error = m.error;
  return out;
}

const detail::OccBackend& backend() {
  static const Loaded loaded = load();
  if (!loaded.backend) throw InternalError("cannot load the OCC cutting module (Gmsh): " + loaded.error);
  return *loaded.backend;
}

// STEP strings: a quote is doubled; only printable ASCII is safe everywhere.
std::string step_string(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\'') out += "''";
    else if (c >= 32 && c < 127) out += c;
  }
  return out;
}

}  // namespace

FragmentResult fragment_solid(const std::string& cad_path, int volume, const std::vector<CutSheet>& cuts,
                              const std::string& brep_out, double time_limit_seconds, bool trim_cuts) {
  if (!(time_limit_seconds > 0)) throw InvalidArgument("fragment_solid: the time limit must be positive");
  for (const CutSheet& c : cuts) {
    if (c.cap_curves.empty() && !(c.section && c.directrix.size() >= 3) && (c.directrix.size() < 2 || !(norm(c.extrusion) > 0)))
      throw InvalidArgument("fragment_solid: a cut needs two directrix points and a non-zero extrusion, cap curves or a section polygon");
    for (const auto& hole : c.holes)
      if (!c.section || hole.size() < 3) throw InvalidArgument("fragment_solid: a hole needs a section and at least 3 points");
  }
  return backend().fragment_solid(cad_path, volume, cuts, brep_out, time_limit_seconds, trim_cuts);
}

std::string named_step_text(const std::string& brep_path, const std::vector<std::pair<int, std::string>>& names) {
  return named_step_text(std::vector<std::string>{brep_path}, {names});
}

std::string named_step_text(const std::vector<std::string>& brep_paths,
                            const std::vector<std::vector<std::pair<int, std::string>>>& names) {
  if (brep_paths.empty() || names.size() != brep_paths.size())
    throw InvalidArgument("named_step_text: one list of names per BREP file, and at least one file");
  namespace fs = std::filesystem;
  const fs::path tmp = temp_file_path("medmesh-kernels-" + std::to_string(::getpid()) + "-" +
                                      std::to_string(reinterpret_cast<std::uintptr_t>(&names)) + ".step");
  const std::vector<std::pair<int, int>> order = backend().write_step(brep_paths, tmp.string());
  std::string text;
  {
    std::ifstream in(tmp, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    text = s.str();
  }
  std::error_code ec;
  fs::remove(tmp, ec);
  if (text.empty()) throw InternalError("OpenCASCADE wrote an empty STEP file");
  std::map<std::pair<int, int>, std::string> by_tag;  // (file, volume tag) -> name
  for (std::size_t f = 0; f < names.size(); ++f)
    for (const auto& [tag, name] : names[f]) by_tag[{static_cast<int>(f), tag}] = name;
  // PRODUCT('<translator> 1.k','<translator> 1.k',...): the k-th solid. The root product
  // ('<translator> 1') is the assembly.
  static const std::regex product(R"(PRODUCT\('([^']*) 1\.([0-9]+)',\s*'[^']*')");
  std::string out;
  std::size_t last = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), product); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    const std::size_t k = std::stoul(m[2].str());
    out.append(text, last, static_cast<std::size_t>(m.position(0)) - last);
    std::string name;
    if (k >= 1 && k <= order.size() && by_tag.count(order[k - 1])) name = step_string(by_tag[order[k - 1]]);
    if (name.empty()) out += m.str(0);
    else out += "PRODUCT('" + name + "','" + name + "'";
    last = static_cast<std::size_t>(m.position(0) + m.length(0));
  }
  out.append(text, last, std::string::npos);
  // The assembly: the file's own name for the set of kernels.
  static const std::regex root(R"(PRODUCT\('([^']*) 1',\s*'[^']*')");
  return std::regex_replace(out, root, "PRODUCT('medmesh kernels','medmesh kernels'", std::regex_constants::format_first_only);
}

}  // namespace medmesh::subdivide
