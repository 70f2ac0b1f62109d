// SPDX-License-Identifier: Apache-2.0
// Procedural meshes: shapes, orientation, normals, degeneracy flags and scaling.
#include "tests/support/procedural_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace caustics::testing {
namespace {

Real total_area(const geometry::Mesh& mesh) {
    Real a = 0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        a += mesh.triangle(t).area();
    return a;
}

TEST(ProceduralMeshes, SquareMirrorIsTwoFlatTrianglesFacingItsNormal) {
    const geometry::Mesh m = square_mirror(Vec3(1, 2, 3), 0.5, 30.0);
    ASSERT_EQ(m.triangle_count(), 2u);
    EXPECT_NEAR(total_area(m), 1.0, 1e-14);
    const Vec3 expected(0.0, std::cos(std::numbers::pi / 6),
                        std::sin(std::numbers::pi / 6));
    for (std::size_t t = 0; t < 2; ++t) {
        EXPECT_FALSE(m.is_degenerate(t));
        EXPECT_NEAR(glm::length(m.triangle(t).unit_normal() - expected), 0.0, 1e-14);
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(glm::length(m.normal(t, k) - expected), 0.0, 1e-14);
            EXPECT_NEAR(glm::dot(m.position(t, k) - Vec3(1, 2, 3), expected), 0.0, 1e-14);
        }
    }
}

TEST(ProceduralMeshes, WavySheetHasSmoothUnitNormalsFacingUp) {
    const int res = 8;
    const Real amp = 0.1;
    const geometry::Mesh m = wavy_sheet(res, amp, 1.0, Vec3(0, 0.5, 0), 1.0);
    ASSERT_EQ(m.triangle_count(), static_cast<std::size_t>(2 * res * res));
    EXPECT_GT(total_area(m), 4.0);
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        EXPECT_GT(glm::dot(m.triangle(t).geometric_normal(), Vec3(0, 1, 0)), 0.0);
        for (int k = 0; k < 3; ++k) {
            const Vec3 p = m.position(t, k), n = m.normal(t, k);
            EXPECT_NEAR(glm::length(n), 1.0, 1e-14);
            EXPECT_NEAR(p.y - 0.5,
                        amp * std::sin(std::numbers::pi * p.x) *
                            std::sin(std::numbers::pi * p.z),
                        1e-14);
            const Vec3 analytic = glm::normalize(
                Vec3(-amp * std::numbers::pi * std::cos(std::numbers::pi * p.x) *
                         std::sin(std::numbers::pi * p.z),
                     1.0,
                     -amp * std::numbers::pi * std::sin(std::numbers::pi * p.x) *
                         std::cos(std::numbers::pi * p.z)));
            EXPECT_NEAR(glm::length(n - analytic), 0.0, 1e-14);
        }
    }
}

TEST(ProceduralMeshes, SliverAndZeroAreaTriangles) {
    const geometry::Mesh sliver = sliver_triangle(Vec3(-1, 0, 0), Vec3(1, 0, 0), 1e-6);
    ASSERT_EQ(sliver.triangle_count(), 1u);
    EXPECT_FALSE(sliver.is_degenerate(0));
    EXPECT_NEAR(sliver.triangle(0).area(), 1e-6, 1e-18);
    EXPECT_GT(sliver.triangle(0).geometric_normal().y, 0.0);
    const geometry::Mesh flat = zero_area_triangle();
    ASSERT_EQ(flat.triangle_count(), 1u);
    EXPECT_TRUE(flat.is_degenerate(0));
    EXPECT_EQ(flat.stats.degenerate_triangles, 1u);
}

TEST(ProceduralMeshes, FlipWindingAndScale) {
    const geometry::Mesh m = wavy_sheet(3, 0.05);
    geometry::Mesh f = m;
    flip_normals(f);
    geometry::Mesh w = m;
    reverse_winding(w);
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        EXPECT_EQ(f.normal(t, 1), -m.normal(t, 1));
        EXPECT_EQ(w.normal(t, 1), m.normal(t, 2));
        EXPECT_NEAR(glm::length(w.triangle(t).geometric_normal() +
                                m.triangle(t).geometric_normal()),
                    0.0, 1e-14);
    }
    const geometry::Mesh s = scaled(m, 3.0);
    EXPECT_NEAR(total_area(s), 9.0 * total_area(m), 1e-12);
    const geometry::Receiver r =
        scaled(geometry::Receiver{Vec3(1), Vec3(1, 0, 0), Vec3(0, 1, 0)}, 2.0);
    EXPECT_EQ(r.origin, Vec3(2));
    EXPECT_NEAR(r.area(), 4.0, 1e-15);
}

TEST(ProceduralMeshes, FoldingMirrorFacesUpWithATiltedCorner) {
    const geometry::Mesh m = folding_mirror(2.0);
    ASSERT_EQ(m.triangle_count(), 1u);
    EXPECT_NEAR(m.triangle(0).unit_normal().y, 1.0, 1e-15);
    EXPECT_NEAR(glm::length(m.normal(0, 2) - glm::normalize(Vec3(-2, 1, 0))), 0.0, 1e-15);
}

}  // namespace
}  // namespace caustics::testing
