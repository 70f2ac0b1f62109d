// SPDX-License-Identifier: Apache-2.0
// Triangle meshes: indexed positions, per-corner unit normals, per-triangle degenerate
// flags.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/geometry/transform.h"
#include "common/geometry/triangle.h"
#include "common/geometry/vec.h"

namespace caustics::geometry {

// Counts of what was repaired or flagged while building a mesh (for warnings).
struct MeshStats {
    std::size_t degenerate_triangles = 0;   // flagged in Mesh::degenerate
    std::size_t faces_without_normals = 0;  // source faces with a corner lacking a normal
    std::size_t zero_length_normals = 0;  // corner normals of (near) zero length replaced
};

struct Aabb {
    Vec3 lower{0.0};
    Vec3 upper{0.0};
    bool empty = true;
};

// Triangle ids are indices into `triangles` (0-based face order after fan triangulation,
// CONTRACT.md). Degenerate triangles stay in the arrays so ids are stable; they are
// flagged in `degenerate` and consumers skip them.
struct Mesh {
    std::string name;             // display name (file) for messages
    std::vector<Vec3> positions;  // indexed vertex positions
    std::vector<std::array<std::uint32_t, 3>> triangles;  // position indices per triangle
    std::vector<std::array<Vec3, 3>> corner_normals;  // unit shading normal per corner
    std::vector<std::uint8_t> degenerate;             // 1 = degenerate, skip
    MeshStats stats;

    std::size_t triangle_count() const { return triangles.size(); }
    Vec3 position(std::size_t tri, int corner) const {
        return positions[triangles[tri][static_cast<std::size_t>(corner)]];
    }
    Vec3 normal(std::size_t tri, int corner) const {
        return corner_normals[tri][static_cast<std::size_t>(corner)];
    }
    // Returns triangle `tri` in edge form.
    Triangle triangle(std::size_t tri) const {
        return Triangle::from_points(position(tri, 0), position(tri, 1),
                                     position(tri, 2));
    }
    bool is_degenerate(std::size_t tri) const { return degenerate[tri] != 0; }
    std::size_t usable_triangle_count() const {
        return triangles.size() - stats.degenerate_triangles;
    }
};

// Recomputes the degenerate flags and stats.degenerate_triangles from the positions.
void update_degenerate_flags(Mesh& mesh);

// Normalizes the corner normals. A corner whose normal is missing (flagged in
// `missing_normal`, same shape as corner_normals, may be empty = none missing), zero or
// non-finite gets the triangle's geometric unit normal (zero for a degenerate triangle);
// zero/non-finite ones are counted in stats.zero_length_normals.
void finalize_normals(Mesh& mesh, const std::vector<std::array<bool, 3>>& missing_normal);

// Applies `transform` in place: positions as points, normals by the inverse transpose
// (then normalized), and recomputes the degenerate flags.
void apply_transform(Mesh& mesh, const Transform& transform);

// Returns the bounding box of all positions referenced by non-degenerate triangles.
Aabb bounds(const Mesh& mesh);

}  // namespace caustics::geometry
