// Faces for tests and benchmarks: exact cases and random generators (deterministic by seed).
#pragma once
#include <cstdint>
#include <vector>

#include "geometry/face.hpp"
#include "geometry/face_builder.hpp"

namespace medmesh::testing {

Face rectangle(double w, double h);
/// L-shape: outer square a x a with a b x b square cut from the top right (one reflex corner).
Face l_shape(double a, double b);
/// Slot / stadium: two semicircles of radius r whose centres are `length` apart.
Face slot(double length, double r);
/// Disc of radius r made of `arcs` equal arcs (>= 2).
Face disc(double r, int arcs);
/// Annulus between circles of radii r_in < r_out, each made of `arcs` arcs.
Face annulus(double r_in, double r_out, int arcs);
/// Rectangle w x h with `holes` square holes of side s in a row (valid if they fit).
Face rectangle_with_holes(double w, double h, int holes, double s);
/// Star-shaped polygon of n vertices with radii varying in [0.5, 1] (seeded).
Face star_polygon(int n, std::uint32_t seed);
/// Random simple polygon (star-shaped, 8..40 vertices) with up to `max_holes` random small polygonal
/// holes that do not touch each other or the outer loop; if `arcs`, some pieces become arcs.
Face random_face(std::uint32_t seed, int max_holes, bool arcs);

}  // namespace medmesh::testing
