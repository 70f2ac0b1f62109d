// SPDX-License-Identifier: Apache-2.0
// The enclosures behind the pair pruning (common/bounds/pair_geometry.h) against plain
// sampling: seeded random triangles (shading normals within 60 degrees of the face
// normal, either orientation), lights and points; every sampled value must lie inside
// the enclosure, every sampled configuration must be "possible".
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "common/bounds/pair_geometry.h"

namespace caustics::bounds::pair_detail {
namespace {

struct Rng {
    std::mt19937_64 gen;
    double uniform(double a, double b) {
        return std::uniform_real_distribution<double>(a, b)(gen);
    }
    Vec3 point(double r) { return Vec3(uniform(-r, r), uniform(-r, r), uniform(-r, r)); }
    // A unit vector within `max_deg` degrees of `axis`.
    Vec3 near(const Vec3& axis, double max_deg) {
        for (;;) {
            const Vec3 v = glm::normalize(axis) + std::tan(max_deg * M_PI / 180.0) * point(1.0);
            if (glm::length(v) > 0.1 &&
                std::acos(glm::dot(glm::normalize(v), glm::normalize(axis))) <
                    max_deg * M_PI / 180.0)
                return glm::normalize(v);
        }
    }
};

SpecularTriangle random_triangle(Rng& rng) {
    const Vec3 p0 = rng.point(1.0), p1 = p0 + rng.point(0.5), p2 = p0 + rng.point(0.5);
    Vec3 g = glm::normalize(glm::cross(p1 - p0, p2 - p0));
    if (rng.uniform(0, 1) < 0.3)
        g = -g;
    const Vec3 n0 = rng.near(g, 60), n1 = rng.near(g, 60), n2 = rng.near(g, 60);
    return SpecularTriangle{p0, p1 - p0, p2 - p0, n0, n1 - n0, n2 - n0};
}

// Uniform barycentrics on the triangle.
std::array<double, 2> random_uv(Rng& rng) {
    double u = rng.uniform(0, 1), v = rng.uniform(0, 1);
    if (u + v > 1.0) {
        u = 1.0 - u;
        v = 1.0 - v;
    }
    return {u, v};
}

TEST(PairGeometry, FacingRangeEnclosesSamples) {
    Rng rng{std::mt19937_64(101)};
    int checked = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        const SpecularTriangle t = random_triangle(rng);
        const Corners c = corners_of(t);
        const std::array<Vec3, 3> q{rng.point(2.0), rng.point(2.0), rng.point(2.0)};
        const Range r = facing_range(c, q);
        for (int s = 0; s < 50; ++s) {
            // Interior points, and edges and corners (where the bound is nearly tight).
            auto [u, v] = random_uv(rng);
            double a = s % 3 == 0 ? 0.0 : rng.uniform(0, 1),
                   b = s % 3 == 0 ? 0.0 : rng.uniform(0, 1);
            if (a + b > 1.0) {
                a = 1.0 - a;
                b = 1.0 - b;
            }
            if (s % 5 == 1)
                v = 0.0;
            else if (s % 5 == 2)
                u = 0.0;
            else if (s % 5 == 3)
                v = 1.0 - u;
            else if (s % 5 == 4)
                u = v = 0.0;
            const Vec3 x = t.p0 + u * t.e1 + v * t.e2, n = t.n0 + u * t.dn1 + v * t.dn2;
            const Vec3 point = q[0] + a * (q[1] - q[0]) + b * (q[2] - q[0]);
            const double value = glm::dot(n, point - x);
            ASSERT_GE(value, r.lo) << trial;
            ASSERT_LE(value, r.hi) << trial;
            ++checked;
        }
    }
    EXPECT_EQ(checked, 100000);
}

// The plain outgoing direction at (u, v), or false (no ray: back-lit R or TIR).
bool outgoing(const SpecularTriangle& t, const Vec3& light, const VertexRule& rule, double u,
              double v, Vec3& x, Vec3& d1) {
    x = t.p0 + u * t.e1 + v * t.e2;
    const Vec3 n = glm::normalize(t.n0 + u * t.dn1 + v * t.dn2);
    const Vec3 d = glm::normalize(x - light);
    const double cn = glm::dot(n, d);
    if (rule.reflect) {
        d1 = d - 2.0 * cn * n;
        return cn < 0.0;
    }
    const bool entering = cn < 0.0;
    const Vec3 m = entering ? n : -n;
    const double c = entering ? -cn : cn, eta = entering ? 1.0 / rule.ior : rule.ior;
    const double k = 1.0 - eta * eta * (1.0 - c * c);
    if (k < 0.0)
        return false;
    d1 = eta * d + (eta * c - std::sqrt(k)) * m;
    return true;
}

TEST(PairGeometry, OutgoingBoxAndRayTestHoldSampledRays) {
    Rng rng{std::mt19937_64(202)};
    int checked = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        const SpecularTriangle t = random_triangle(rng);
        const Vec3 light = rng.point(4.0);
        const VertexRule rule{trial % 3 == 0, trial % 3 == 1 ? 1.5 : 0.7 + 0.02 * (trial % 50)};
        const Corners whole = corners_of(t);
        const DirectionBox box = outgoing_box(whole, light, rule);
        const auto pieces = split(whole);
        for (int s = 0; s < 30; ++s) {
            const auto [u, v] = random_uv(rng);
            Vec3 x, d1;
            if (!outgoing(t, light, rule, u, v, x, d1))
                continue;
            ASSERT_FALSE(box.empty) << trial;
            for (int i = 0; i < 3; ++i)
                ASSERT_TRUE(box.c[i].contains(d1[i])) << trial << " component " << i;
            // A box around a point further along the ray meets it.
            const Vec3 x2 = x + rng.uniform(0.01, 3.0) * d1;
            ASSERT_TRUE(
                ray_may_meet(whole.lo, whole.hi, box, x2 - Vec3(1e-3), x2 + Vec3(1e-3)));
            // The piece holding (u, v) also holds the direction (corner 0 piece: u, v
            // barycentric halves; tested through any piece whose box holds x).
            bool in_some_piece = false;
            for (const Corners& p : pieces) {
                const DirectionBox pb = outgoing_box(p, light, rule);
                bool inside = glm::all(glm::greaterThanEqual(x, p.lo)) &&
                              glm::all(glm::lessThanEqual(x, p.hi));
                for (int i = 0; i < 3 && inside; ++i)
                    inside = !pb.empty && pb.c[i].contains(d1[i]);
                in_some_piece = in_some_piece || inside;
            }
            ASSERT_TRUE(in_some_piece) << trial;
            ++checked;
        }
    }
    EXPECT_GE(checked, 50000);
}

// A sampled admissible configuration at one vertex is never excluded by the cones built
// from the sets it comes from (x on the triangle, the neighbours in point sets).
TEST(PairGeometry, VertexCones) {
    Rng rng{std::mt19937_64(303)};
    int checked = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        const SpecularTriangle t = random_triangle(rng);
        const Vec3 light = rng.point(4.0);
        const VertexRule rule{trial % 2 == 0, 1.5};
        const auto [u, v] = random_uv(rng);
        Vec3 x, d1;
        if (!outgoing(t, light, rule, u, v, x, d1))
            continue;
        const Vec3 next = x + rng.uniform(0.5, 3.0) * d1;
        const Corners c = corners_of(t);
        std::array<Vec3, 3> to_prev, to_next;
        for (std::size_t k = 0; k < 3; ++k) {
            to_prev[k] = light - c.p[k];
            to_next[k] = next - c.p[k];
        }
        const Cone prev = cone_of(to_prev, 5.0), nxt = cone_of(to_next, 5.0);
        const Cone normal = cone_of(c.n, 1.0);
        ASSERT_FALSE(vertex_excluded(rule, prev, nxt, normal)) << trial;
        const std::array<Vec3, 1> p{light}, q{next};
        ASSERT_FALSE(sides_excluded(rule, facing_range(c, p), facing_range(c, q))) << trial;
        ++checked;
    }
    EXPECT_GE(checked, 1500);
}

}  // namespace
}  // namespace caustics::bounds::pair_detail
