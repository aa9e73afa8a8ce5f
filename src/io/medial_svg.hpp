// SVG picture of a face and its medial axis: boundary in black, medial edges coloured by
// radius (blue small to red large, flaps thinner), maximal discs at medial vertices.
#pragma once
#include <string>

#include "medial/medial_object.hpp"

namespace medmesh {

std::string medial_to_svg(const MedialObject& mo, double sample_step = 0);

}  // namespace medmesh
