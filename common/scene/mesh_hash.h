// SPDX-License-Identifier: Apache-2.0
// Content hash of a world-space mesh (XXH3-128 over canonical bytes), for cache keys.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/geometry/mesh.h"

namespace caustics::scene {

// Canonical byte stream hashed into a MeshHash (all integers and doubles little-endian):
//
//   mesh_hash_input := tag count triangle*
//   tag             := "caustics-mesh/1" 0x00                 (k_mesh_hash_tag + NUL)
//   count           := u64                                    (number of triangles)
//   triangle        := position position position normal normal normal
//   position        := f64 f64 f64     (world space, after the transform)
//   normal          := f64 f64 f64     (unit corner normal, after repair)
//
// Triangles in id order (face order after fan triangulation); -0.0 is written as +0.0.
// Shared vs duplicated vertices, index style and number formatting do not change it;
// any coordinate, normal or face order change does. Degenerate triangles are included.
inline constexpr std::string_view k_mesh_hash_tag = "caustics-mesh/1";

struct MeshHash {
    std::array<std::uint8_t, 16> bytes{};  // XXH128 canonical (big-endian) form

    // Returns 32 lowercase hex digits.
    std::string to_hex() const;
    // Returns the hash of 32 hex digits (either case), or nullopt if malformed.
    static std::optional<MeshHash> from_hex(std::string_view hex);

    friend bool operator==(const MeshHash &, const MeshHash &) = default;
    friend auto operator<=>(const MeshHash &, const MeshHash &) = default;
};

// Returns the canonical bytes described above.
std::vector<std::uint8_t> canonical_mesh_bytes(const geometry::Mesh& mesh);

// Returns XXH3-128 of canonical_mesh_bytes(mesh).
MeshHash hash_mesh(const geometry::Mesh& mesh);

// Returns a text dump of what is hashed (tag, count, then the first max_triangles
// triangles with positions and normals printed with 17 significant digits), for
// --debug-key style output.
std::string describe_hash_input(const geometry::Mesh& mesh,
                                std::size_t max_triangles = 8);

}  // namespace caustics::scene
