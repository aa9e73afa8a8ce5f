// References to entities of the object (the CAD face or solid) and of its medial object.
#pragma once
#include <compare>
#include <cstddef>
#include <functional>
#include <string_view>

namespace medmesh {

enum class EntityKind { Vertex = 0, Edge = 1, Face = 2 };

inline constexpr std::string_view to_string(EntityKind k) {
  switch (k) {
    case EntityKind::Vertex: return "vertex";
    case EntityKind::Edge: return "edge";
    case EntityKind::Face: return "face";
  }
  return "?";
}

/// An object (boundary) entity: a vertex, edge or face of the input, named by its id
/// (the JSON index or the Gmsh tag).
struct ObjectRef {
  EntityKind kind = EntityKind::Vertex;
  int id = -1;
  auto operator<=>(const ObjectRef&) const = default;
};

/// A medial entity: kind plus its index in MedialObject::vertices/edges/faces.
struct MedialRef {
  EntityKind kind = EntityKind::Vertex;
  int id = -1;
  auto operator<=>(const MedialRef&) const = default;
};

}  // namespace medmesh

template <>
struct std::hash<medmesh::ObjectRef> {
  std::size_t operator()(const medmesh::ObjectRef& r) const noexcept {
    return std::hash<long long>()((static_cast<long long>(r.kind) << 40) ^ r.id);
  }
};
