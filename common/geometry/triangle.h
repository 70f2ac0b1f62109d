// SPDX-License-Identifier: Apache-2.0
// Triangles in edge form (p0, e1 = p1 - p0, e2 = p2 - p0): normals, area, degeneracy.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "common/geometry/vec.h"

namespace caustics::geometry {

// A triangle is degenerate when |e1 x e2| <= k_degenerate_ratio * (longest edge)^2, i.e.
// its height is below 1e-10 of its longest edge (scale invariant), or it is not finite.
inline constexpr Real k_degenerate_ratio = 1e-10;

struct Triangle {
    Vec3 p0{0.0};
    Vec3 e1{0.0};  // p1 - p0
    Vec3 e2{0.0};  // p2 - p0

    // Returns the triangle (a, b, c) in edge form.
    static Triangle from_points(const Vec3& a, const Vec3& b, const Vec3& c) {
        return Triangle{a, b - a, c - a};
    }

    Vec3 p1() const { return p0 + e1; }
    Vec3 p2() const { return p0 + e2; }
    // Returns the corner k (0, 1 or 2).
    Vec3 corner(int k) const { return k == 0 ? p0 : (k == 1 ? p1() : p2()); }

    // Returns e1 x e2 (length = twice the area; zero for a degenerate triangle).
    Vec3 geometric_normal() const { return glm::cross(e1, e2); }

    // Returns normalize(e1 x e2), or (0, 0, 0) when the triangle is degenerate.
    Vec3 unit_normal() const {
        if (is_degenerate())
            return Vec3(0.0);
        return glm::normalize(geometric_normal());
    }

    Real area() const { return 0.5 * glm::length(geometric_normal()); }

    // Returns the squared length of the longest of the three edges.
    Real longest_edge_squared() const {
        const Vec3 e3 = e2 - e1;
        return std::max({glm::dot(e1, e1), glm::dot(e2, e2), glm::dot(e3, e3)});
    }

    // True for zero or near-zero area relative to the edge lengths (k_degenerate_ratio),
    // and for non-finite coordinates.
    bool is_degenerate() const {
        const Real twice_area = glm::length(geometric_normal());
        const Real longest = longest_edge_squared();
        if (!std::isfinite(twice_area) || !std::isfinite(longest))
            return true;
        return !(twice_area > k_degenerate_ratio * longest);
    }

    // Returns p0 + b1 * e1 + b2 * e2 (barycentric coordinates of p1 and p2).
    Vec3 point(Real b1, Real b2) const { return p0 + b1 * e1 + b2 * e2; }
};

}  // namespace caustics::geometry
