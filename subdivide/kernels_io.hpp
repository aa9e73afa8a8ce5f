// Output of a face subdivision: the kernels as JSON (for users who mesh with other tools, and
// for tests) and as an SVG picture (face, cuts, kernels coloured by scheme, logical corners).
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "subdivide/kernels_2d.hpp"

namespace medmesh::subdivide {

/// {"format": "medmesh-kernels", "version": 1, "dimension": 2, "area", "curves": [...],
///  "kernels": [{"id", "scheme", "area", "sides": [{"kind": "boundary"|"cut"|"mixed", "curves": [...],
///  "pieces": [{"curve", "kind": "boundary", "edge": cad id} | {"curve", "kind": "cut", "neighbour"}],
///  "edges": [cad ids], "neighbour" (all-cut sides), "polyline": [[x, y], ...]}], "polygon": [...]}]}
nlohmann::json kernels_to_json(const Subdivision2D& sd);

/// An SVG picture of the subdivision. `pixels` is the width of the picture.
std::string kernels_to_svg(const Subdivision2D& sd, int pixels = 900);

}  // namespace medmesh::subdivide
