// A hash grid of points in cells of size h, each point with an item (an index of the caller's):
// the neighbours of a point within h are among the items of the 27 cells around it.
#pragma once
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/vec.hpp"

namespace medmesh {

class PointGrid {
 public:
  /// \pre h > 0.
  explicit PointGrid(double h) : h_(h) {}
  void add(const Vec3& p, int item) { cells_[key(cell(p.x), cell(p.y), cell(p.z))].push_back(item); }
  /// Calls visit(item) for the items in the 27 cells around p (a superset of those within h).
  template <class F>
  void near(const Vec3& p, F&& visit) const {
    const long long i = cell(p.x), j = cell(p.y), k = cell(p.z);
    for (long long di = -1; di <= 1; ++di)
      for (long long dj = -1; dj <= 1; ++dj)
        for (long long dk = -1; dk <= 1; ++dk) {
          auto it = cells_.find(key(i + di, j + dj, k + dk));
          if (it != cells_.end())
            for (int item : it->second) visit(item);
        }
  }

 private:
  long long cell(double v) const { return static_cast<long long>(std::floor(v / h_)); }
  // 21 bits a coordinate: cells 2^21 apart share a key (harmless: the caller checks distances).
  static std::uint64_t key(long long i, long long j, long long k) {
    return (static_cast<std::uint64_t>(i & 0x1FFFFF) << 42) | (static_cast<std::uint64_t>(j & 0x1FFFFF) << 21) |
           static_cast<std::uint64_t>(k & 0x1FFFFF);
  }
  double h_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
};

}  // namespace medmesh
