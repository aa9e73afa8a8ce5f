// The Gmsh module medmesh_occ: cut faces built with Gmsh's OpenCASCADE API and applied with
// occ::fragment (see occ_cuts.hpp), and the STEP export of the kernels. Loaded by occ_cuts.cpp.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gmsh.h>

#include "core/byte_codec.hpp"
#include "core/child_process.hpp"
#include "core/errors.hpp"
#include "io/gmsh_session.hpp"
#include "io/input_file.hpp"
#include "subdivide/occ_backend.hpp"

namespace medmesh::subdivide {
namespace {

using namespace medmesh::gmsh_io;

int g_models = 0;

// A named model of its own for each step, removed afterwards, so that the models of the solid
// reader (made current again on demand) are left alone.
class ScratchModel {
 public:
  ScratchModel() {
    ensure_gmsh();
    gmsh::model::add("medmesh-occ-" + std::to_string(++g_models));
  }
  ~ScratchModel() {
    try {
      gmsh::model::remove();
    } catch (...) {
    }
  }
  ScratchModel(const ScratchModel&) = delete;
  ScratchModel& operator=(const ScratchModel&) = delete;
};

void import_quietly(const std::string& path) {
  gmsh::vectorpair out;
  QuietTerminal quiet;
  gmsh::model::occ::importShapes(path, out, false);
  gmsh::model::occ::synchronize();
}

std::vector<int> upward(int dim, int tag) {
  std::vector<int> up, down;
  gmsh::model::getAdjacencies(dim, tag, up, down);
  return up;
}

// Removes the faces, curves and points that bound nothing of higher dimension (the pieces of the
// cut faces outside the solid). Faces embedded in a volume are kept by OCC; the caller checks.
void remove_free_entities() {
  for (int dim = 2; dim >= 0; --dim) {
    gmsh::vectorpair ents, free;
    gmsh::model::getEntities(ents, dim);
    for (const auto& e : ents)
      if (upward(dim, e.second).empty()) free.push_back(e);
    if (!free.empty()) {
      gmsh::model::occ::remove(free, false);
      gmsh::model::occ::synchronize();
    }
  }
}

int add_point(const Vec3& p) { return gmsh::model::occ::addPoint(p.x, p.y, p.z); }

// The cut face of one sheet: its directrix as a line or spline, extruded; or a planar cap on
// curves of the loaded solid.
gmsh::vectorpair build_cut(const CutSheet& c, int volume) {
  if (c.cap_curves.empty() && c.section) {
    // The polygon, intersected with a copy of the solid: the section's pieces inside it.
    auto loop_of = [](const std::vector<Vec3>& polygon) {
      std::vector<int> pts, lines;
      for (const Vec3& p : polygon) pts.push_back(add_point(p));
      for (std::size_t i = 0; i < pts.size(); ++i) lines.push_back(gmsh::model::occ::addLine(pts[i], pts[(i + 1) % pts.size()]));
      return gmsh::model::occ::addCurveLoop(lines);
    };
    // Each hole's loop runs the same way round as the outer one (OpenCASCADE then takes it out of
    // the face; run the other way it adds its area instead): their Newell normals agree.
    auto newell = [](const std::vector<Vec3>& polygon) {
      Vec3 n{};
      for (std::size_t i = 0; i < polygon.size(); ++i) n = n + cross(polygon[i], polygon[(i + 1) % polygon.size()]);
      return n;
    };
    const Vec3 outer_normal = newell(c.directrix);
    std::vector<int> loops{loop_of(c.directrix)};
    for (std::vector<Vec3> hole : c.holes) {
      if (dot(newell(hole), outer_normal) < 0) std::reverse(hole.begin(), hole.end());
      loops.push_back(loop_of(hole));
    }
    const int face = gmsh::model::occ::addPlaneSurface(loops);
    gmsh::vectorpair copy, out;
    gmsh::model::occ::copy({{3, volume}}, copy);
    std::vector<gmsh::vectorpair> map;
    gmsh::model::occ::intersect({{2, face}}, copy, out, map, -1, true, true);
    gmsh::vectorpair faces;
    for (const auto& e : out)
      if (e.first == 2) faces.push_back(e);
    if (faces.empty()) throw InternalError("section: the polygon does not meet the solid");
    return faces;
  }
  if (!c.cap_curves.empty()) {
    gmsh::vectorpair edges;
    gmsh::model::getEntities(edges, 1);
    std::vector<int> loop;
    for (const Vec3& p : c.cap_curves) {
      int best = -1;
      double bd = INFINITY;
      for (const auto& e : edges) {
        std::vector<double> closest, param;
        gmsh::model::getClosestPoint(1, e.second, {p.x, p.y, p.z}, closest, param);
        if (closest.size() < 3) continue;
        const double d = dist(p, Vec3{closest[0], closest[1], closest[2]});
        if (d < bd) bd = d, best = e.second;
      }
      if (best < 0) throw InternalError("cap: no curve near a loop point");
      if (std::find(loop.begin(), loop.end(), best) == loop.end()) loop.push_back(best);
    }
    const int wire = gmsh::model::occ::addCurveLoop(loop);
    return {{2, gmsh::model::occ::addPlaneSurface({wire})}};
  }
  int curve = -1;
  gmsh::vectorpair curves;
  if (c.circular && c.directrix.size() >= 2) {
    // A circle about z at the origin, turned so that z becomes the extrusion's direction, then
    // moved to the centre; angles measured in the turned frame (x' = R x, y' = R y).
    const Vec3 n = normalized(c.extrusion), z{0, 0, 1};
    Vec3 axis = cross(z, n);
    double angle = std::atan2(norm(axis), dot(z, n));
    if (norm(axis) < 1e-12) axis = Vec3{1, 0, 0};
    axis = normalized(axis);
    auto turn = [&](Vec3 v) {  // Rodrigues
      return v * std::cos(angle) + cross(axis, v) * std::sin(angle) + axis * (dot(axis, v) * (1 - std::cos(angle)));
    };
    const Vec3 xa = turn({1, 0, 0}), ya = turn({0, 1, 0});
    const double r = dist(c.directrix.front(), c.centre);
    auto ang = [&](const Vec3& p) { return std::atan2(dot(p - c.centre, ya), dot(p - c.centre, xa)); };
    double a0 = 0, a1 = 2 * M_PI;
    if (!c.closed) {
      // From the first point to the last, the way the middle point lies.
      a0 = ang(c.directrix.front());
      a1 = ang(c.directrix.back());
      const double am = ang(c.directrix[c.directrix.size() / 2]);
      auto wrap = [](double a, double from) {
        while (a < from) a += 2 * M_PI;
        while (a >= from + 2 * M_PI) a -= 2 * M_PI;
        return a;
      };
      a1 = wrap(a1, a0);
      if (wrap(am, a0) > a1) {  // the other way round: swap the ends
        std::swap(a0, a1);
        a1 = wrap(a1, a0);
      }
    }
    curve = gmsh::model::occ::addCircle(0, 0, 0, r, -1, a0, a1);
    if (angle > 1e-12) gmsh::model::occ::rotate({{1, curve}}, 0, 0, 0, axis.x, axis.y, axis.z, angle);
    gmsh::model::occ::translate({{1, curve}}, c.centre.x, c.centre.y, c.centre.z);
  } else if (c.polyline && !c.straight) {
    std::vector<int> pts;
    for (const Vec3& p : c.directrix) pts.push_back(add_point(p));
    const std::size_t n = pts.size();
    for (std::size_t i = 0; i + 1 < n + (c.closed ? 1 : 0); ++i)
      curves.push_back({1, gmsh::model::occ::addLine(pts[i], pts[(i + 1) % n])});
  } else if (c.straight || c.directrix.size() == 2) {
    curve = gmsh::model::occ::addLine(add_point(c.directrix.front()), add_point(c.directrix.back()));
  } else {
    std::vector<int> pts;
    for (const Vec3& p : c.directrix) pts.push_back(add_point(p));
    if (c.closed) pts.push_back(pts.front());  // same first and last tag: a periodic spline
    curve = gmsh::model::occ::addSpline(pts);
  }
  gmsh::vectorpair out, faces;
  if (curves.empty()) curves.push_back({1, curve});
  gmsh::model::occ::extrude(curves, c.extrusion.x, c.extrusion.y, c.extrusion.z, out);
  for (const auto& e : out)
    if (e.first == 2) faces.push_back(e);
  return faces;
}

// The solid of the last prepare_volume, written alone as a BREP (OpenCASCADE's own format, read 10x
// faster than STEP: i02o_m2 0.004 s against 0.05 s). Every try of a decomposition cuts the solid
// loaded from it, the first one too (so that they all cut the same shape). Keyed on the file's
// bytes, as the reader's import is. Written by this process, never by a fragment's child (whose
// files would outlive it).
struct LoadedVolume {
  std::string path, bytes, brep;
  int volume = 0;
  ~LoadedVolume() { forget(); }
  void forget() {
    if (!brep.empty()) std::remove(brep.c_str());
    path.clear(), bytes.clear(), brep.clear();
  }
};
LoadedVolume& last_volume() {
  static LoadedVolume v;
  return v;
}

// Removes every volume of the current model but `volume` (read from `path`), and what bounds none.
// \throw InputError if there is no such volume.
void keep_only_volume(const std::string& path, int volume) {
  gmsh::vectorpair vols, others;
  gmsh::model::getEntities(vols, 3);
  bool found = false;
  for (const auto& v : vols) (v.second == volume ? found = true : (others.push_back(v), false));
  if (!found) throw InputError(path + ": no volume " + std::to_string(volume));
  if (!others.empty()) {
    gmsh::model::occ::remove(others, true);
    gmsh::model::occ::synchronize();
  }
  remove_free_entities();
}

// Writes the BREP of volume `volume` of `path` for load_volume into `folder`, unless the last one
// is that. (The folder of the kernels' BREP: the caller's temporary folder, which its signal
// handler clears; this module has its own copy of the core library, and of its globals.)
// \throw InputError if the file has no such volume or cannot be read.
void prepare_volume(const std::string& path, int volume, const std::string& folder) {
  LoadedVolume& last = last_volume();
  std::string bytes = read_input_file(path);
  std::error_code ec;
  if (last.path == path && last.volume == volume && last.bytes == bytes && std::filesystem::exists(last.brep, ec)) return;
  last.forget();
  ScratchModel scratch;
  try {
    import_quietly(path);
  } catch (...) {
    rethrow_as_input_error(path, "cannot read the solid");
  }
  keep_only_volume(path, volume);
  static int written = 0;
  const std::string brep = (std::filesystem::path(folder) /
                            ("medmesh-occ-" + std::to_string(::getpid()) + "-" + std::to_string(++written) + ".brep"))
                               .string();
  try {
    QuietTerminal quiet;
    gmsh::write(brep);
  } catch (...) {
    std::remove(brep.c_str());
    return;  // no BREP: load_volume reads the input file
  }
  last.path = path, last.bytes = std::move(bytes), last.brep = brep, last.volume = volume;
}

// Loads volume `volume` of `path` into the current model, alone, from prepare_volume's BREP (or the
// file itself, if there is none); returns its tag there.
int load_volume(const std::string& path, int volume) {
  const LoadedVolume& last = last_volume();
  if (last.path == path && last.volume == volume && !last.brep.empty()) {
    import_quietly(last.brep);
    gmsh::vectorpair vols;
    gmsh::model::getEntities(vols, 3);
    if (vols.size() != 1) throw InternalError("OpenCASCADE: the solid written to " + last.brep + " reads back as " +
                                              std::to_string(vols.size()) + " volumes");
    return vols.front().second;
  }
  import_quietly(path);
  keep_only_volume(path, volume);
  return volume;
}

// The fragment's rounds (in the child of fragment_solid_impl).
FragmentResult fragment_rounds(const std::string& cad_path, int volume, const std::vector<CutSheet>& cuts,
                               const std::string& brep_out, bool trim_cuts) {
  std::vector<int> active(cuts.size());
  for (std::size_t i = 0; i < cuts.size(); ++i) active[i] = static_cast<int>(i);
  FragmentResult result;
  std::string failure;
  // Each round drops the cuts that left a face inside a kernel; a cut that fails to build drops too.
  for (int round = 0; round < 12; ++round) {
    ScratchModel scratch;
    int vol = volume;  // its tag in the scratch model
    try {
      vol = load_volume(cad_path, volume);
    } catch (...) {
      rethrow_as_input_error(cad_path, "cannot read the solid");
    }
    std::vector<int> dropped;
    try {
      gmsh::vectorpair tools;
      std::vector<int> tool_cut;  // cut index of each tool face
      for (int i : active) {
        gmsh::vectorpair f;
        try {
          f = build_cut(cuts[i], vol);
        } catch (...) {
          dropped.push_back(i);
          continue;
        }
        for (const auto& e : f) {
          tools.push_back(e);
          tool_cut.push_back(i);
        }
      }
      if (!dropped.empty()) {
        for (int i : dropped) result.dropped_cuts.push_back(i);
        std::erase_if(active, [&](int i) { return std::count(dropped.begin(), dropped.end(), i) > 0; });
        continue;
      }
      std::set<int> applied;
      std::vector<int> kept_trimmed;  // applied cuts cut again by their splitting pieces alone
      // Fragments `vol` with `tools` (tool_cut[k]: the cut of tools[k]) and sorts each cut's pieces:
      // `inside` gets the cuts with a piece that splits nothing (embedded in a volume, or a slit with
      // one volume on both sides), `splitting` every piece between two volumes by cut.
      auto fragment_with = [&](int v, const gmsh::vectorpair& with, const std::vector<int>& with_cut, std::set<int>& inside_cuts,
                               std::map<int, std::vector<int>>& splitting) {
        gmsh::vectorpair out;
        std::vector<gmsh::vectorpair> map;
        // The solid's own faces go in as objects too: their images tell a piece of a cap or a
        // section that lies on the solid's boundary (the disc of a tube's outer circle over the
        // plate's face inside the tube; an open box's section at its floor, over the floor), which
        // has one volume on one side as a slit has, from a slit.
        gmsh::vectorpair own_faces;
        gmsh::model::getBoundary({{3, v}}, own_faces, false, false, false);
        const std::size_t nbound = own_faces.size();
        gmsh::vectorpair objects{{3, v}};
        objects.insert(objects.end(), own_faces.begin(), own_faces.end());
        gmsh::model::occ::fragment(objects, with, out, map);
        gmsh::model::occ::synchronize();
        std::set<int> on_boundary;  // images of the solid's faces
        for (std::size_t j = 1; j <= nbound && j < map.size(); ++j)
          for (const auto& e : map[j])
            if (e.first == 2) on_boundary.insert(e.second);
        std::map<int, std::vector<int>> pieces;  // cut index -> face tags made from it
        for (std::size_t j = 0; j < with.size() && j + 1 + nbound < map.size(); ++j)
          for (const auto& e : map[j + 1 + nbound])
            if (e.first == 2 && !on_boundary.count(e.second))
              pieces[with_cut[j]].push_back(e.second);
        remove_free_entities();
        gmsh::vectorpair faces;
        gmsh::model::getEntities(faces, 2);
        std::set<int> alive;
        for (const auto& f : faces) alive.insert(f.second);
        for (const auto& [cut, tags] : pieces)
          for (int t : tags) {
            if (!alive.count(t)) continue;
            const std::size_t n = upward(2, t).size();
            if (n == 0 || n == 1) inside_cuts.insert(cut);  // embedded in a volume, or a slit on one side
            if (n == 2) splitting[cut].push_back(t);
          }
      };
      if (!tools.empty()) {
        std::set<int> inside;
        std::map<int, std::vector<int>> splitting;
        fragment_with(vol, tools, tool_cut, inside, splitting);
        std::vector<int> trimmed;  // cuts with pieces that split and pieces that do not
        for (int c : inside) (splitting.count(c) ? trimmed.push_back(c) : dropped.push_back(c));
        for (const auto& [c, tags] : splitting)
          if (!inside.count(c)) applied.insert(c);
        const bool can_trim = trim_cuts && !last_volume().brep.empty();
        if (can_trim && !dropped.empty()) {
          // Cuts that split nothing go first; the trimmable ones stay for the next round.
        } else if (can_trim && !trimmed.empty()) {
          // Only the pieces that split: a cut along a medial edge that runs on past its region
          // (into a flange, where the material is wider than the cut) leaves a slit there, and
          // the rest of it still bounds the region. The solid is cut again by those pieces alone.
          // Any failure of this optional step drops the trimmed cuts, as without trim_cuts (the
          // next round starts from a fresh model).
          bool kept = false;
          try {
            gmsh::vectorpair keep;
            std::vector<int> keep_cut;
            std::set<int> copied;  // a face made from two coincident cuts is copied once
            for (const auto& [c, tags] : splitting)
              for (int t : tags) {
                if (!copied.insert(t).second) continue;
                gmsh::vectorpair copy;
                gmsh::model::occ::copy({{2, t}}, copy);
                for (const auto& e : copy) keep.push_back(e), keep_cut.push_back(c);
              }
            gmsh::vectorpair vols;
            gmsh::model::getEntities(vols, 3);
            gmsh::model::occ::remove(vols, true);
            gmsh::model::occ::synchronize();
            const int v2 = load_volume(cad_path, volume);
            std::set<int> inside2;
            std::map<int, std::vector<int>> splitting2;
            fragment_with(v2, keep, keep_cut, inside2, splitting2);
            // A piece far from its region may split a sliver off the solid: the volumes next to
            // the trimmed cuts' pieces must each hold 1e-3 of the solid (other small kernels, as a
            // capped boss, do not count).
            double total = 0;
            gmsh::vectorpair all_vols;
            gmsh::model::getEntities(all_vols, 3);
            std::map<int, double> mass;
            for (const auto& e : all_vols) {
              double m = 0;
              gmsh::model::occ::getMass(3, e.second, m);
              mass[e.second] = m;
              total += m;
            }
            double least = INFINITY;
            bool all_split = true;  // every trimmed cut still has a piece between two volumes
            for (int c : trimmed) {
              const auto it = splitting2.find(c);
              all_split = all_split && it != splitting2.end();
              if (it != splitting2.end())
                for (int t : it->second)
                  for (int v : upward(2, t)) least = std::min(least, mass[v]);
            }
            kept = inside2.empty() && all_split && least > 1e-3 * total;
          } catch (...) {
            kept = false;
          }
          if (kept) {
            for (int c : trimmed) applied.insert(c), kept_trimmed.push_back(c);
          } else {
            dropped = trimmed;
            result.trimmable_cuts.insert(result.trimmable_cuts.end(), trimmed.begin(), trimmed.end());
          }
        } else {
          for (int c : trimmed) dropped.push_back(c);
          result.trimmable_cuts.insert(result.trimmable_cuts.end(), trimmed.begin(), trimmed.end());
        }
        std::sort(dropped.begin(), dropped.end());
        dropped.erase(std::unique(dropped.begin(), dropped.end()), dropped.end());
      }
      if (!dropped.empty()) {
        for (int i : dropped) result.dropped_cuts.push_back(i);
        std::erase_if(active, [&](int i) { return std::count(dropped.begin(), dropped.end(), i) > 0; });
        continue;
      }
      gmsh::vectorpair vols;
      gmsh::model::getEntities(vols, 3);
      result.volumes = static_cast<int>(vols.size());
      result.applied_cuts.assign(applied.begin(), applied.end());
      result.trimmed_cuts = kept_trimmed;
      std::sort(result.trimmed_cuts.begin(), result.trimmed_cuts.end());
      std::sort(result.trimmable_cuts.begin(), result.trimmable_cuts.end());
      result.trimmable_cuts.erase(std::unique(result.trimmable_cuts.begin(), result.trimmable_cuts.end()), result.trimmable_cuts.end());
      {
        QuietTerminal quiet;
        gmsh::write(brep_out);
      }
      std::sort(result.dropped_cuts.begin(), result.dropped_cuts.end());
      return result;
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      failure = one_line(e.what());
    } catch (const std::string& e) {
      failure = one_line(e);
    } catch (...) {
      failure = "unknown error";
    }
    throw InternalError("OpenCASCADE could not fragment the solid with the cuts (" + failure + ")");
  }
  throw InternalError("OpenCASCADE: the cuts kept leaving faces inside the kernels");
}

// FragmentResult and errors, child -> parent: a kind byte ('r' result, 'i' InputError, 'e' any
// other error), then the result (core/byte_codec.hpp) or the message.
std::string encode_result(const FragmentResult& r) {
  ByteWriter w;
  w.b = "r";
  w.u64(static_cast<std::uint64_t>(r.volumes));
  w.ints(r.dropped_cuts);
  w.ints(r.applied_cuts);
  w.ints(r.trimmed_cuts);
  w.ints(r.trimmable_cuts);
  return w.b;
}
bool decode_result(const std::string& b, FragmentResult& r) {
  ByteReader in{b, 1};
  std::uint64_t volumes = 0;
  if (!in.u64(volumes) || !in.ints(r.dropped_cuts) || !in.ints(r.applied_cuts) || !in.ints(r.trimmed_cuts) || !in.ints(r.trimmable_cuts)) return false;
  r.volumes = static_cast<int>(volumes);
  return in.done();
}

// In a forked child with a time limit: OpenCASCADE's Boolean fragment of a solid with many cuts
// can run for many minutes (a waffle plate of 10 crossing ribs: past 300 s in PaveFiller). The
// solid's BREP is written here first, so that it outlives the child. Without cuts (the solid
// written alone) in this process.
FragmentResult fragment_solid_impl(const std::string& cad_path, int volume, const std::vector<CutSheet>& cuts,
                                   const std::string& brep_out, double time_limit_seconds, bool trim_cuts) {
  std::lock_guard<std::recursive_mutex> lock(gmsh_mutex());
  check_file(cad_path);
  std::string folder = std::filesystem::path(brep_out).parent_path().string();
  prepare_volume(cad_path, volume, folder.empty() ? "." : folder);
  if (cuts.empty()) return fragment_rounds(cad_path, volume, cuts, brep_out, trim_cuts);  // no Boolean: the solid written alone
  const ChildResult c = run_in_child([&] {
    try {
      return encode_result(fragment_rounds(cad_path, volume, cuts, brep_out, trim_cuts));
    } catch (const InputError& e) {
      return "i" + std::string(e.what());
    } catch (const std::exception& e) {
      return "e" + std::string(e.what());
    }
  }, time_limit_seconds);
  if (c.timed_out) {
    std::error_code ec;
    std::filesystem::remove(brep_out, ec);
    std::ostringstream m;
    m << "OpenCASCADE's fragment of the solid with " << cuts.size() << " cut" << (cuts.size() == 1 ? "" : "s")
      << " did not finish in " << time_limit_seconds << " s";
    throw TimeLimitError(m.str());
  }
  if (!c.ok || c.bytes.empty()) throw InternalError("OpenCASCADE's fragment " + (c.ok ? std::string("sent nothing") : c.why));
  if (c.bytes[0] == 'i') throw InputError(c.bytes.substr(1));
  if (c.bytes[0] == 'e') throw InternalError(c.bytes.substr(1));
  FragmentResult r;
  if (c.bytes[0] != 'r' || !decode_result(c.bytes, r)) throw InternalError("OpenCASCADE's fragment: its result was incomplete");
  return r;
}

std::vector<std::pair<int, int>> write_step_impl(const std::vector<std::string>& brep_paths, const std::string& step_out) {
  std::lock_guard<std::recursive_mutex> lock(gmsh_mutex());
  struct Centre {  // concentric kernels (a plate round a boss's plug) share a centre: the mass tells them apart
    int file, tag;
    Vec3 c;
    double mass;
  };
  std::vector<Centre> centres;
  try {
    // Each file's volumes with the tags it has read alone (the tags its kernels are named by).
    for (std::size_t f = 0; f < brep_paths.size(); ++f) {
      ScratchModel scratch;
      import_quietly(brep_paths[f]);
      gmsh::vectorpair vols;
      gmsh::model::getEntities(vols, 3);
      for (const auto& v : vols) {
        double x, y, z;
        gmsh::model::occ::getCenterOfMass(3, v.second, x, y, z);
        double m = 0;
        gmsh::model::occ::getMass(3, v.second, m);
        centres.push_back({static_cast<int>(f), v.second, {x, y, z}, m});
      }
    }
    {
      ScratchModel scratch;
      for (const std::string& path : brep_paths) import_quietly(path);
      QuietTerminal quiet;
      gmsh::write(step_out);
    }
    ScratchModel scratch;
    import_quietly(step_out);
    gmsh::vectorpair vols;
    gmsh::model::getEntities(vols, 3);
    std::vector<std::pair<int, int>> order(vols.size(), {-1, -1});
    double scale = 0;
    for (const Centre& c : centres) scale = std::max(scale, std::cbrt(std::abs(c.mass)));
    for (std::size_t k = 0; k < vols.size(); ++k) {
      // OCC names the k-th product "... 1.k"; take k from the name when it is there.
      std::string name;
      gmsh::model::getEntityName(3, vols[k].second, name);
      std::size_t slot = k;
      const std::size_t dot = name.rfind('.');
      if (dot != std::string::npos) {
        try {
          slot = std::stoul(name.substr(dot + 1)) - 1;
        } catch (...) {
        }
      }
      if (slot >= order.size()) slot = k;
      double x, y, z, m = 0;
      gmsh::model::occ::getCenterOfMass(3, vols[k].second, x, y, z);
      gmsh::model::occ::getMass(3, vols[k].second, m);
      double best = INFINITY;
      for (const Centre& c : centres) {
        const double d = dist(c.c, Vec3{x, y, z}) / std::max(scale, 1e-300) +
                         std::abs(c.mass - m) / std::max({std::abs(c.mass), std::abs(m), 1e-300});
        if (d < best) best = d, order[slot] = {c.file, c.tag};
      }
    }
    return order;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InternalError("OpenCASCADE could not write the STEP file (" + one_line(e.what()) + ")");
  } catch (...) {
    throw InternalError("OpenCASCADE could not write the STEP file");
  }
}

const detail::OccBackend kBackend{&fragment_solid_impl, &write_step_impl};

}  // namespace
}  // namespace medmesh::subdivide

extern "C" __attribute__((visibility("default"))) const medmesh::subdivide::detail::OccBackend* medmesh_occ_backend() {
  return &medmesh::subdivide::kBackend;
}
