// SPDX-License-Identifier: Apache-2.0
// Planar quad receivers origin + u * edge_u + v * edge_v and their res x res cell grid.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "common/geometry/vec.h"

namespace caustics::geometry {

// Cell (i, j) of a res x res grid covers u in [i/res, (i+1)/res), v in [j/res, (j+1)/res)
// (CONTRACT.md).
struct CellIndex {
    int i = 0;
    int j = 0;
    friend bool operator==(const CellIndex &, const CellIndex &) = default;
};

// Returns floor(t * res) clamped to [0, res - 1]; NaN maps to 0. Requires res >= 1.
inline int cell_coordinate(Real t, int res) {
    const Real x = std::floor(t * static_cast<Real>(res));
    if (!(x >= 0.0))
        return 0;
    if (x >= static_cast<Real>(res - 1))
        return res - 1;
    return static_cast<int>(x);
}

// Returns the cell containing (u, v), clamped to the grid. Requires res >= 1.
inline CellIndex cell_of(const Vec2& uv, int res) {
    return CellIndex{cell_coordinate(uv.x, res), cell_coordinate(uv.y, res)};
}

struct Receiver {
    Vec3 origin{0.0};
    Vec3 edge_u{1.0, 0.0, 0.0};
    Vec3 edge_v{0.0, 1.0, 0.0};

    // Returns edge_u x edge_v (length = area).
    Vec3 scaled_normal() const { return glm::cross(edge_u, edge_v); }
    Real area() const { return glm::length(scaled_normal()); }
    // True when the quad has zero or near-zero area relative to its edge lengths.
    bool is_degenerate() const {
        const Real a = area();
        const Real scale = glm::dot(edge_u, edge_u) + glm::dot(edge_v, edge_v);
        return !std::isfinite(a) || !(a > 1e-10 * scale);
    }
    // Returns normalize(edge_u x edge_v); (0, 0, 0) when degenerate.
    Vec3 normal() const {
        if (is_degenerate())
            return Vec3(0.0);
        return glm::normalize(scaled_normal());
    }

    Vec3 point(Real u, Real v) const { return origin + u * edge_u + v * edge_v; }
    Vec3 point(const Vec2& uv) const { return point(uv.x, uv.y); }

    // Returns the (u, v) whose point() is closest to p (least squares, exact for points
    // in the plane): solves the 2x2 normal equations by Cramer's rule. (0, 0) if
    // degenerate.
    Vec2 uv_of(const Vec3& p) const {
        const Vec3 d = p - origin;
        const Real uu = glm::dot(edge_u, edge_u), uv = glm::dot(edge_u, edge_v);
        const Real vv = glm::dot(edge_v, edge_v);
        const Real du = glm::dot(d, edge_u), dv = glm::dot(d, edge_v);
        const Real det = uu * vv - uv * uv;
        if (!(det > 0.0))
            return Vec2(0.0);
        return Vec2((du * vv - dv * uv) / det, (uu * dv - uv * du) / det);
    }

    // Returns the cell of the point p (projected onto the plane), clamped to the grid.
    CellIndex cell_of_point(const Vec3& p, int res) const {
        return cell_of(uv_of(p), res);
    }

    // Returns the (u, v) range of cell (i, j): [lo, hi) per coordinate.
    static Vec2 cell_lower(const CellIndex& c, int res) {
        return Vec2(static_cast<Real>(c.i) / res, static_cast<Real>(c.j) / res);
    }
    static Vec2 cell_upper(const CellIndex& c, int res) {
        return Vec2(static_cast<Real>(c.i + 1) / res, static_cast<Real>(c.j + 1) / res);
    }
};

}  // namespace caustics::geometry
