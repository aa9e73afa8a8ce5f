// Reading and writing planar faces in medmesh's JSON face format:
//   {"loops": [{"points": [[x, y], ...], "bulges": [b0, b1, ...]}, ...]}
// The first loop is the outer boundary, the others are holes; orientation is free. bulges[i]
// (optional, default 0) is the DXF bulge of the piece from point i to point i+1 (wrapping):
// tan(included angle / 4), positive counter-clockwise, 0 for a straight piece.
// Object ids: vertices are numbered over all loops in file order from 0, and so are edges
// (edge i of a loop runs from its point i to point i+1).
#pragma once
#include <string>
#include <vector>

#include "geometry/face.hpp"

namespace medmesh {

/// Parses a face from JSON text. Consecutive duplicate points (and a last point equal to the
/// first) are dropped; each drop is reported in `warnings`. The face is normalised and validated.
/// \param source used in messages ("face.json").
/// \throw InputError for malformed JSON, missing/non-numeric/non-finite coordinates, a loop with
///        fewer than 3 distinct points, bulges of the wrong length, and every failure of validate_face.
Face parse_face_json(const std::string& text, const std::string& source,
                     std::vector<std::string>* warnings = nullptr);

/// Reads a face file. \throw InputError also for a missing or unreadable file.
Face read_face_json(const std::string& path, std::vector<std::string>* warnings = nullptr);

/// Serialises a face back to the JSON face format (lines and arcs only; polylines as points).
std::string face_to_json(const Face& face);

}  // namespace medmesh
