// Validity checks of a face before its medial axis is computed.
#pragma once
#include <string>
#include <vector>

#include "geometry/face.hpp"

namespace medmesh {

struct FaceValidationOptions {
  /// Two boundary pieces closer than this (relative to the face diagonal) without sharing a
  /// vertex count as touching. Default 1e-9.
  double touch_tolerance = 1e-9;
};

/// Checks that the face is a valid region: every loop has >= 3 points or is closed by arcs,
/// finite coordinates, non-zero area, no loop self-intersects, every hole lies inside the outer
/// loop, holes neither overlap nor touch each other, arcs have finite non-zero radius.
/// Expects a normalised face (Face::normalise). Runs in O(n log n) (sweep over bounding boxes).
/// \throw InputError with a one-line message naming the problem and where
///        (for example "loop 1 self-intersects near (2.5, 3)").
void validate_face(const Face& face, const FaceValidationOptions& options = {});

}  // namespace medmesh
