#include "geometry/curve_order.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <utility>

namespace medmesh {

CurveOrder order_along_curve(const std::vector<Vec3>& points, double diag) {
  CurveOrder out;
  Vec3 mean{};
  for (const Vec3& p : points) mean = mean + p;
  mean = mean / static_cast<double>(points.size());
  double extent = 0;
  for (const Vec3& p : points) extent = std::max(extent, dist(p, mean));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3& p : points) {
    const Vec3 d = p - mean;
    const Eigen::Vector3d v(d.x, d.y, d.z);
    cov += v * v.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d e2 = es.eigenvectors().col(2), e1 = es.eigenvectors().col(1);
  const Vec3 ax{e2(0), e2(1), e2(2)}, ay{e1(0), e1(1), e1(2)};
  double off_line = 0;
  for (const Vec3& p : points) {
    const Vec3 d = p - mean;
    off_line = std::max(off_line, norm(d - ax * dot(d, ax)));
  }
  out.axis = ax;
  out.straight = off_line < std::max(1e-4 * diag, 0.05 * extent);
  std::vector<std::pair<double, int>> keyed;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 d = points[i] - mean;
    keyed.push_back({out.straight ? dot(d, ax) : std::atan2(dot(d, ay), dot(d, ax)), static_cast<int>(i)});
  }
  std::sort(keyed.begin(), keyed.end());
  for (const auto& k : keyed) out.order.push_back(k.second);
  const std::size_t n = out.order.size();
  out.widest_gap = -1;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = dist(points[out.order[i]], points[out.order[(i + 1) % n]]);
    if (d > out.widest_gap) out.widest_gap = d, out.gap_after = i;
  }
  return out;
}

}  // namespace medmesh
