#include "geometry/curvature_size.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace medmesh {

std::vector<double> volume_chord_lengths(const std::vector<CurvedFace>& faces, double volume, double volume_tolerance) {
  if (!(volume > 0) || !std::isfinite(volume)) throw InvalidArgument("volume_chord_lengths: volume must be positive");
  if (!(volume_tolerance > 0) || !std::isfinite(volume_tolerance))
    throw InvalidArgument("volume_chord_lengths: volume_tolerance must be positive");
  auto curved = [](const CurvedFace& f) { return std::isfinite(f.radius) && f.radius > 0 && f.area > 0; };
  double K = 0;
  for (const CurvedFace& f : faces)
    if (curved(f)) K += f.area / std::sqrt(f.radius);
  std::vector<double> h(faces.size(), INFINITY);
  if (!(K > 0)) return h;
  for (std::size_t i = 0; i < faces.size(); ++i)
    if (curved(faces[i])) h[i] = std::sqrt(8 * volume_tolerance * volume * std::sqrt(faces[i].radius) / K);
  return h;
}

std::vector<double> volume_chord_lengths(const std::vector<CurvedFace>& faces, const std::vector<std::vector<int>>& volume_faces,
                                         const std::vector<double>& volumes, double volume_tolerance) {
  if (volume_faces.size() != volumes.size())
    throw InvalidArgument("volume_chord_lengths: one face list per volume is needed");
  std::vector<double> h(faces.size(), INFINITY);
  for (std::size_t v = 0; v < volumes.size(); ++v) {
    if (!(volumes[v] > 0) || !std::isfinite(volumes[v])) continue;
    std::vector<CurvedFace> own;
    for (int f : volume_faces[v]) {
      if (f < 0 || static_cast<std::size_t>(f) >= faces.size())
        throw InvalidArgument("volume_chord_lengths: face index " + std::to_string(f) + " out of range");
      own.push_back(faces[f]);
    }
    const std::vector<double> c = volume_chord_lengths(own, volumes[v], volume_tolerance);
    for (std::size_t k = 0; k < c.size(); ++k) h[volume_faces[v][k]] = std::min(h[volume_faces[v][k]], c[k]);
  }
  return h;
}

double curved_face_size(double radius, double size_max, double per_circle, double chord, double min_per_circle) {
  if (!(size_max > 0) || !std::isfinite(size_max)) throw InvalidArgument("curved_face_size: size_max must be positive");
  if (!(min_per_circle >= 3) || !(per_circle >= min_per_circle) || !std::isfinite(per_circle))
    throw InvalidArgument("curved_face_size: need 3 <= min_per_circle <= per_circle");
  if (!(radius > 0) || !std::isfinite(radius)) return size_max;
  const double circle = 2 * 3.14159265358979323846 * radius;
  double h = circle / per_circle;
  if (chord > 0 && std::isfinite(chord)) h = std::clamp(chord, h, circle / min_per_circle);
  return std::clamp(h, size_max / 50, size_max);
}

}  // namespace medmesh
