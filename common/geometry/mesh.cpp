// SPDX-License-Identifier: Apache-2.0
// Mesh repair helpers: degenerate flags, normal fallback, transforms, bounds.
#include "common/geometry/mesh.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

namespace caustics::geometry {

void update_degenerate_flags(Mesh& mesh) {
    mesh.degenerate.assign(mesh.triangles.size(), 0);
    std::size_t count = 0;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        if (mesh.triangle(t).is_degenerate()) {
            mesh.degenerate[t] = 1;
            ++count;
        }
    }
    mesh.stats.degenerate_triangles = count;
}

namespace {

// A normal shorter than this (relative to 1) counts as zero length.
constexpr Real k_min_normal_length = 1e-12;

bool usable_normal(const Vec3& n) {
    const Real len = glm::length(n);
    return std::isfinite(len) && len > k_min_normal_length;
}

}  // namespace

void finalize_normals(Mesh& mesh,
                      const std::vector<std::array<bool, 3>>& missing_normal) {
    mesh.corner_normals.resize(mesh.triangles.size(), {Vec3(0.0), Vec3(0.0), Vec3(0.0)});
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const Vec3 geometric = mesh.triangle(t).unit_normal();
        for (int k = 0; k < 3; ++k) {
            Vec3& n = mesh.corner_normals[t][static_cast<std::size_t>(k)];
            const bool missing =
                !missing_normal.empty() && missing_normal[t][static_cast<std::size_t>(k)];
            if (missing) {
                n = geometric;
            } else if (!usable_normal(n)) {
                ++mesh.stats.zero_length_normals;
                n = geometric;
            } else {
                n = glm::normalize(n);
            }
        }
    }
}

void apply_transform(Mesh& mesh, const Transform& transform) {
    if (transform.is_identity())
        return;
    for (Vec3& p : mesh.positions)
        p = transform.apply_point(p);
    for (auto& corners : mesh.corner_normals)
        for (Vec3& n : corners) {
            const Vec3 m = transform.apply_normal(n);
            n = usable_normal(m) ? glm::normalize(m) : Vec3(0.0);
        }
    update_degenerate_flags(mesh);
    // A triangle that only became non-degenerate through the transform gets flat normals.
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        if (mesh.degenerate[t])
            continue;
        for (Vec3& n : mesh.corner_normals[t])
            if (!usable_normal(n))
                n = mesh.triangle(t).unit_normal();
    }
}

Aabb bounds(const Mesh& mesh) {
    Aabb box;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        if (!mesh.degenerate.empty() && mesh.degenerate[t])
            continue;
        for (int k = 0; k < 3; ++k) {
            const Vec3 p = mesh.position(t, k);
            if (box.empty) {
                box.lower = box.upper = p;
                box.empty = false;
            } else {
                box.lower = glm::min(box.lower, p);
                box.upper = glm::max(box.upper, p);
            }
        }
    }
    return box;
}

}  // namespace caustics::geometry
