// The medial object data structure: the object-to-medial index and the topology check.
#include "medial/medial_object.hpp"

#include <cstdint>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/errors.hpp"

namespace medmesh {
namespace {

// Least significant digit radix sort of 64-bit keys, 16-bit digits; a digit that is the same in
// every key (the kinds, the high bits of small ids) costs no pass. Linear, where std::sort's
// n log n comparisons dominated build_index on large medial axes.
void radix_sort(std::vector<std::uint64_t>& keys) {
  const std::size_t n = keys.size();
  if (n < 256) {
    std::sort(keys.begin(), keys.end());
    return;
  }
  constexpr int kDigits = 4, kBuckets = 1 << 16;
  std::vector<std::size_t> count(static_cast<std::size_t>(kDigits) * kBuckets, 0);
  for (std::uint64_t k : keys)
    for (int d = 0; d < kDigits; ++d) ++count[static_cast<std::size_t>(d) * kBuckets + ((k >> (16 * d)) & 0xFFFF)];
  std::vector<std::uint64_t> tmp(n);
  for (int d = 0; d < kDigits; ++d) {
    std::size_t* c = &count[static_cast<std::size_t>(d) * kBuckets];
    if (c[(keys[0] >> (16 * d)) & 0xFFFF] == n) continue;  // one value: already in order
    std::size_t sum = 0;
    for (int b = 0; b < kBuckets; ++b) {
      std::size_t m = c[b];
      c[b] = sum;
      sum += m;
    }
    for (std::uint64_t k : keys) tmp[c[(k >> (16 * d)) & 0xFFFF]++] = k;
    keys.swap(tmp);
  }
}

}  // namespace

std::string_view to_string(BisectorKind k) {
  switch (k) {
    case BisectorKind::Line: return "line";
    case BisectorKind::Parabola: return "parabola";
    case BisectorKind::Conic: return "conic";
    case BisectorKind::Sampled: return "sampled";
  }
  return "?";
}

void MedialObject::build_index() {
  // Pack (object, medial) into one 64-bit key and sort integers: this runs on medial axes of
  // millions of edges. Layout: object kind (2 bits), object id + 2^31 (32), medial kind (2),
  // medial index (28).
  auto pack = [](ObjectRef o, MedialRef m) {
    return (static_cast<std::uint64_t>(o.kind) << 62) |
           (static_cast<std::uint64_t>(static_cast<std::int64_t>(o.id) + (1LL << 31)) << 30) |
           (static_cast<std::uint64_t>(m.kind) << 28) | static_cast<std::uint64_t>(m.id);
  };
  std::size_t n = 0;
  for (const auto& v : vertices) n += v.defining.size();
  for (const auto& e : edges) n += e.defining.size();
  for (const auto& f : faces) n += f.defining.size();
  if (vertices.size() >= (1u << 28) || edges.size() >= (1u << 28) || faces.size() >= (1u << 28))
    throw InternalError("medial object too large to index");
  std::vector<std::uint64_t> keys;
  keys.reserve(n);
  for (std::size_t i = 0; i < vertices.size(); ++i)
    for (const ObjectRef& o : vertices[i].defining) keys.push_back(pack(o, {EntityKind::Vertex, static_cast<int>(i)}));
  for (std::size_t i = 0; i < edges.size(); ++i)
    for (const ObjectRef& o : edges[i].defining) keys.push_back(pack(o, {EntityKind::Edge, static_cast<int>(i)}));
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (const ObjectRef& o : faces[i].defining) keys.push_back(pack(o, {EntityKind::Face, static_cast<int>(i)}));
  radix_sort(keys);
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  index_keys_.clear();
  index_offsets_.clear();
  index_refs_.clear();
  index_refs_.reserve(keys.size());
  for (std::uint64_t k : keys) {
    ObjectRef o{static_cast<EntityKind>(k >> 62), static_cast<int>(static_cast<std::int64_t>((k >> 30) & 0xFFFFFFFFull) - (1LL << 31))};
    MedialRef m{static_cast<EntityKind>((k >> 28) & 3), static_cast<int>(k & ((1u << 28) - 1))};
    if (index_keys_.empty() || index_keys_.back() != o) {
      index_keys_.push_back(o);
      index_offsets_.push_back(index_refs_.size());
    }
    index_refs_.push_back(m);
  }
  index_offsets_.push_back(index_refs_.size());
}

std::span<const MedialRef> MedialObject::medial_of(ObjectRef object) const {
  auto it = std::lower_bound(index_keys_.begin(), index_keys_.end(), object);
  if (it == index_keys_.end() || *it != object) return {};
  std::size_t k = static_cast<std::size_t>(it - index_keys_.begin());
  return {index_refs_.data() + index_offsets_[k], index_offsets_[k + 1] - index_offsets_[k]};
}

namespace {

[[noreturn]] void fail(const std::string& what) { throw InternalError("medial object: " + what); }

std::string name(const char* kind, std::size_t i) { return std::string("medial ") + kind + " " + std::to_string(i); }

bool in_range(int id, std::size_t n) { return id >= 0 && static_cast<std::size_t>(id) < n; }

}  // namespace

void MedialObject::validate() const {
  const std::size_t nv = vertices.size(), ne = edges.size(), nf = faces.size();

  // Absolute tolerance for "same point": the stored tolerance, or 1e-9 of the model size.
  double tol = tolerance;
  if (!(tol > 0)) {
    double scale = face ? face->diagonal() : 0.0;
    Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (const MedialVertex& v : vertices) {
      lo = {std::fmin(lo.x, v.point.x), std::fmin(lo.y, v.point.y), std::fmin(lo.z, v.point.z)};
      hi = {std::fmax(hi.x, v.point.x), std::fmax(hi.y, v.point.y), std::fmax(hi.z, v.point.z)};
    }
    if (nv > 0) scale = std::max(scale, dist(lo, hi));
    tol = 1e-9 * scale;
  }

  for (std::size_t i = 0; i < nv; ++i) {
    const MedialVertex& v = vertices[i];
    for (int e : v.edges) {
      if (!in_range(e, ne)) fail(name("vertex", i) + " lists medial edge " + std::to_string(e) + ", out of range (" +
                                 std::to_string(ne) + " edges)");
      const MedialEdge& me = edges[e];
      if (me.v0 != static_cast<int>(i) && me.v1 != static_cast<int>(i))
        fail(name("vertex", i) + " lists medial edge " + std::to_string(e) + ", which does not end at it (ends " +
             std::to_string(me.v0) + ", " + std::to_string(me.v1) + ")");
    }
  }

  for (std::size_t i = 0; i < ne; ++i) {
    const MedialEdge& e = edges[i];
    if (!in_range(e.v0, nv) || !in_range(e.v1, nv))
      fail(name("edge", i) + " has end vertex ids " + std::to_string(e.v0) + ", " + std::to_string(e.v1) +
           " out of range (" + std::to_string(nv) + " vertices)");
    for (int end : {e.v0, e.v1}) {
      const auto& list = vertices[end].edges;
      if (std::find(list.begin(), list.end(), static_cast<int>(i)) == list.end())
        fail(name("edge", i) + " ends at medial vertex " + std::to_string(end) + ", which does not list it");
    }
    for (int f : e.faces)
      if (!in_range(f, nf)) fail(name("edge", i) + " lists medial face " + std::to_string(f) + ", out of range (" +
                                 std::to_string(nf) + " faces)");
    if (e.geometry.empty()) fail(name("edge", i) + " has no geometry");
    double d0 = dist(e.geometry.front().p, vertices[e.v0].point);
    double d1 = dist(e.geometry.back().p, vertices[e.v1].point);
    if (!(d0 <= tol)) {
      std::ostringstream m;
      m << name("edge", i) << " geometry starts " << d0 << " away from its vertex " << e.v0 << " (tolerance " << tol
        << ")";
      fail(m.str());
    }
    if (!(d1 <= tol)) {
      std::ostringstream m;
      m << name("edge", i) << " geometry ends " << d1 << " away from its vertex " << e.v1 << " (tolerance " << tol
        << ")";
      fail(m.str());
    }
  }

  for (std::size_t i = 0; i < nf; ++i) {
    const MedialFace& f = faces[i];
    for (int e : f.edges)
      if (!in_range(e, ne)) fail(name("face", i) + " lists medial edge " + std::to_string(e) + ", out of range (" +
                                 std::to_string(ne) + " edges)");
    for (std::size_t t = 0; t < f.triangles.size(); ++t)
      for (int k : f.triangles[t])
        if (!in_range(k, f.points.size()))
          fail(name("face", i) + " triangle " + std::to_string(t) + " uses point " + std::to_string(k) +
               ", out of range (" + std::to_string(f.points.size()) + " points)");
  }
}

}  // namespace medmesh
