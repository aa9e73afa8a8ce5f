// The exact medial surface of a box, built by hand on test::make_box_solid (faces 1..6: x-, x+,
// y-, y+, z-, z+; vertex 1 + i + 2 j + 4 k at corner (i, j, k)), for tests of the 3D toolkit and
// of the medial writers whose every figure is known in closed form.
//
// For the box [0, L] x [0, W] x [0, H] with H < W and H < L, the set of points with two nearest
// faces is: the primary sheet z = H/2 over [H/2, L - H/2] x [H/2, W - H/2] (defined by faces 5, 6,
// radius H/2), and 12 flaps on the 45-degree bisector planes of the convex edges (radius falling
// linearly to 0 at the edge): trapezoids to the 8 edges along x and y, triangles to the 4 edges
// along z. Medial edges (three nearest faces): the 4 sides of the primary sheet (radius H/2) and 8
// corner edges on the diagonals from the box corners (radius 0 at the corner) to the 4 medial
// vertices (a, b, H/2), a in {H/2, L - H/2}, b in {H/2, W - H/2}, each with four nearest faces.
#pragma once
#include "medial/medial_object.hpp"

namespace medmesh::test {

struct BoxMedial {
  MedialObject mo;
  double L = 0, W = 0, H = 0;
  int primary_face = 0;     ///< index of the sheet between faces 5 and 6
  int y_edge_flap = -1;     ///< the flap to the box edge x = 0, z = 0 (faces 1 and 5)
  int x_edge_flap = -1;     ///< the flap to the box edge y = 0, z = 0 (faces 3 and 5)
  int z_edge_flap = -1;     ///< the flap to the box edge x = 0, y = 0 (faces 1 and 3)
  int side_edge_y = -1;     ///< the primary sheet's side x = H/2 (faces 1, 5, 6), along y
  int side_edge_x = -1;     ///< the primary sheet's side y = H/2 (faces 3, 5, 6), along x
  int corner_edge = -1;     ///< from corner (0, 0, 0) to (H/2, H/2, H/2) (faces 1, 3, 5)
  int inner_vertex = -1;    ///< (H/2, H/2, H/2) (faces 1, 3, 5, 6)
};

/// \pre 0 < H < W, H < L. `n` subdivisions per side of each sheet's triangulation, `m` segments
/// per medial edge polyline. The result has its index built and its solid attached.
BoxMedial make_box_medial(double L, double W, double H, int n = 4, int m = 4);

}  // namespace medmesh::test
