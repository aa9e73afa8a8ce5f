// Target edge lengths of a boundary triangulation on curved faces: enough elements around each
// circle to show it, and chords short enough that the faceted boundary keeps the part's volume.
// A chord of length h on a curve of radius R departs from it by the sagitta s = h^2 / (8 R). Flat
// triangles of edge h depart from the surface by s on average on a sphere (equilateral: (rho^2 -
// mean d^2) / 2R with rho^2 = h^2 / 3, mean d^2 = h^2 / 12) and by 2/3 s on a cylinder (a parabola's
// mean height under its chord), so a face of area A moves the volume by at most about A s.
#pragma once
#include <cmath>
#include <vector>

namespace medmesh {

/// One curved face of a part, for the volume budget below.
struct CurvedFace {
  double radius;  ///< smallest radius of curvature (> 0; infinite for a plane)
  double area;    ///< face area (>= 0)
};

/// Chord lengths per face that keep the total volume change within `volume_tolerance` (relative)
/// of `volume` with the fewest triangles: the count on a face goes as A / h^2 and its volume change
/// as A h^2 / (8 R), so a Lagrange multiplier gives h = sqrt(8 tol V sqrt(R) / K), K = sum of
/// A / sqrt(R) over the curved faces (each face's change is then its share A / sqrt(R) / K of the
/// budget). Infinite for planes (no chord error) and for every face when none is curved.
/// \pre volume > 0, volume_tolerance > 0.
/// \throw InvalidArgument otherwise.
std::vector<double> volume_chord_lengths(const std::vector<CurvedFace>& faces, double volume, double volume_tolerance);

/// The same for several volumes (a part's solids, a model's kernels): every volume keeps its own
/// volume within the tolerance, each face taking the shortest chord that the volumes it bounds ask
/// for. `volume_faces[v]` lists the indices into `faces` of volume v's faces, `volumes[v]` its volume
/// (volumes that are not positive are skipped).
/// \pre volume_faces.size() == volumes.size(), indices within faces, volume_tolerance > 0.
/// \throw InvalidArgument otherwise.
std::vector<double> volume_chord_lengths(const std::vector<CurvedFace>& faces, const std::vector<std::vector<int>>& volume_faces,
                                         const std::vector<double>& volumes, double volume_tolerance);

/// The edge length on a face of smallest radius of curvature `radius`: 2 pi R / per_circle; or,
/// with a `chord` (volume_chord_lengths; finite and > 0), that chord but no finer than
/// per_circle and no coarser than min_per_circle elements per circle (a curve stays a curve, and
/// the chord bound, which adds every face's deviation at its smallest radius, does not outdo a
/// count known to be enough). Then clamped to [size_max / 50, size_max]. A plane (infinite radius)
/// gets size_max.
/// \pre size_max > 0, 3 <= min_per_circle <= per_circle.
/// \throw InvalidArgument otherwise.
double curved_face_size(double radius, double size_max, double per_circle, double chord = INFINITY,
                        double min_per_circle = 3);

}  // namespace medmesh
