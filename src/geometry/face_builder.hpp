// Building a Face from loops of points with optional DXF bulges (the JSON face format's model).
#pragma once
#include <string>
#include <vector>

#include "geometry/face.hpp"

namespace medmesh {

/// One boundary loop as given: points, and per point the DXF bulge of the piece to the next point
/// (empty = all straight).
struct LoopInput {
  std::vector<Vec2> points;
  std::vector<double> bulges;
};

/// Builds a face: drops consecutive duplicate points (reported in `warnings`), turns each piece
/// into a line or an arc, numbers vertices and edges over all loops in input order from 0,
/// normalises orientation. Does not validate (see validate_face).
/// \throw InputError for a loop with fewer than 3 distinct points (2 if it has an arc), a bulges
///        list of the wrong length, or a non-finite value.
Face build_face(const std::vector<LoopInput>& loops, const std::string& source,
                std::vector<std::string>* warnings = nullptr);

}  // namespace medmesh
