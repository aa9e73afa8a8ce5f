// A flat byte encoding for results sent from a forked child to its parent through a pipe
// (core/child_process.hpp): 8-byte integers and doubles in the machine's order, vectors as a count
// then their items. Both ends are the same program, so no portability is needed.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace medmesh {

struct ByteWriter {
  std::string b;
  void u64(std::uint64_t x) { b.append(reinterpret_cast<const char*>(&x), 8); }
  void f64(double x) { b.append(reinterpret_cast<const char*>(&x), 8); }
  template <class T> void ints(const std::vector<T>& v) {
    u64(v.size());
    for (T x : v) u64(static_cast<std::uint64_t>(x));
  }
};

/// Reads what ByteWriter wrote; every call returns false past the end (or for a count larger
/// than the bytes), leaving the rest unread.
struct ByteReader {
  const std::string& b;
  std::size_t at = 0;
  bool u64(std::uint64_t& x) {
    if (at + 8 > b.size()) return false;
    std::memcpy(&x, b.data() + at, 8);
    at += 8;
    return true;
  }
  bool f64(double& x) {
    if (at + 8 > b.size()) return false;
    std::memcpy(&x, b.data() + at, 8);
    at += 8;
    return true;
  }
  template <class T> bool ints(std::vector<T>& v) {
    std::uint64_t n = 0;
    if (!u64(n) || n > b.size()) return false;
    v.resize(n);
    for (auto& x : v) {
      std::uint64_t y;
      if (!u64(y)) return false;
      x = static_cast<T>(y);
    }
    return true;
  }
  bool done() const { return at == b.size(); }
};

}  // namespace medmesh
