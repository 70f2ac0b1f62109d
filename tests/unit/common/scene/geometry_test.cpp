// SPDX-License-Identifier: Apache-2.0
// Tests for geometry helpers: triangles, receivers (uv and cells), transforms and
// normals.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "common/geometry/mesh.h"
#include "common/geometry/receiver.h"
#include "common/geometry/transform.h"
#include "common/geometry/triangle.h"

namespace caustics::geometry {
namespace {

void expect_near(const Vec3& a, const Vec3& b, Real tol = 1e-12) {
    EXPECT_NEAR(glm::length(a - b), 0.0, tol)
        << "(" << a.x << " " << a.y << " " << a.z << ") vs (" << b.x << " " << b.y << " "
        << b.z << ")";
}

TEST(Triangle, EdgeFormNormalArea) {
    const Triangle t = Triangle::from_points(Vec3(1, 1, 1), Vec3(3, 1, 1), Vec3(1, 2, 1));
    EXPECT_EQ(t.e1, Vec3(2, 0, 0));
    EXPECT_EQ(t.e2, Vec3(0, 1, 0));
    EXPECT_EQ(t.p2(), Vec3(1, 2, 1));
    EXPECT_EQ(t.geometric_normal(), Vec3(0, 0, 2));
    EXPECT_EQ(t.unit_normal(), Vec3(0, 0, 1));
    EXPECT_DOUBLE_EQ(t.area(), 1.0);
    EXPECT_FALSE(t.is_degenerate());
    EXPECT_EQ(t.point(0.5, 0.5), Vec3(2, 1.5, 1));
}

TEST(Triangle, DegeneracyIsScaleInvariant) {
    EXPECT_TRUE(
        Triangle::from_points(Vec3(0), Vec3(1, 0, 0), Vec3(2, 0, 0)).is_degenerate());
    EXPECT_TRUE(Triangle::from_points(Vec3(0), Vec3(0), Vec3(0)).is_degenerate());
    EXPECT_TRUE(Triangle::from_points(Vec3(0), Vec3(1, 0, 0), Vec3(0.5, 1e-13, 0))
                    .is_degenerate());
    // A tiny but well-shaped triangle is fine.
    EXPECT_FALSE(Triangle::from_points(Vec3(0), Vec3(1e-9, 0, 0), Vec3(0, 1e-9, 0))
                     .is_degenerate());
    EXPECT_EQ(Triangle::from_points(Vec3(0), Vec3(1, 0, 0), Vec3(2, 0, 0)).unit_normal(),
              Vec3(0));
}

TEST(Receiver, NormalPointAndUv) {
    const Receiver r{Vec3(-3, 0, -3), Vec3(6, 0, 0), Vec3(0, 0, 6)};
    EXPECT_EQ(r.normal(), Vec3(0, -1, 0));
    EXPECT_DOUBLE_EQ(r.area(), 36.0);
    EXPECT_EQ(r.point(0.5, 0.25), Vec3(0, 0, -1.5));
    const Vec2 uv = r.uv_of(Vec3(0, 0, -1.5));
    EXPECT_DOUBLE_EQ(uv.x, 0.5);
    EXPECT_DOUBLE_EQ(uv.y, 0.25);
    // Off-plane points project (least squares).
    const Vec2 off = r.uv_of(Vec3(0, 7, -1.5));
    EXPECT_DOUBLE_EQ(off.x, 0.5);
    EXPECT_DOUBLE_EQ(off.y, 0.25);
    // Skewed edges.
    const Receiver s{Vec3(1, 2, 3), Vec3(1, 1, 0), Vec3(0, 1, 1)};
    const Vec2 q = s.uv_of(s.point(0.3, 0.9));
    EXPECT_NEAR(q.x, 0.3, 1e-14);
    EXPECT_NEAR(q.y, 0.9, 1e-14);
    EXPECT_TRUE((Receiver{Vec3(0), Vec3(1, 0, 0), Vec3(2, 0, 0)}).is_degenerate());
}

TEST(Receiver, CellIndexHalfOpenAndClamped) {
    EXPECT_EQ(cell_of(Vec2(0.0, 0.0), 4), (CellIndex{0, 0}));
    EXPECT_EQ(cell_of(Vec2(0.25, 0.2499), 4), (CellIndex{1, 0}));  // [1/4, 2/4)
    EXPECT_EQ(cell_of(Vec2(0.999, 0.5), 4), (CellIndex{3, 2}));
    EXPECT_EQ(cell_of(Vec2(1.0, 1.0), 4), (CellIndex{3, 3}));  // clamped
    EXPECT_EQ(cell_of(Vec2(-0.1, 7.0), 4), (CellIndex{0, 3}));
    EXPECT_EQ(cell_of(Vec2(std::nan(""), 0.5), 4), (CellIndex{0, 2}));
    EXPECT_EQ(cell_of(Vec2(0.7, 0.1), 1), (CellIndex{0, 0}));
    const Receiver r{Vec3(0), Vec3(2, 0, 0), Vec3(0, 2, 0)};
    EXPECT_EQ(r.cell_of_point(Vec3(1.5, 0.1, 0), 2), (CellIndex{1, 0}));
}

TEST(Transform, ComposesScaleRotateTranslate) {
    const Transform t = Transform::translate(Vec3(1, 2, 3)) *
                        Transform::rotate_deg(Vec3(0, 0, 2), 90) *
                        Transform::scale(Vec3(2, 3, 4));
    expect_near(t.apply_point(Vec3(1, 1, 1)), Vec3(1 - 3, 2 + 2, 3 + 4));
    expect_near(t.apply_vector(Vec3(1, 0, 0)), Vec3(0, 2, 0));
    EXPECT_TRUE(t.is_invertible());
    EXPECT_NEAR(t.determinant(), 24.0, 1e-12);
    EXPECT_FALSE(Transform::scale(Vec3(1, 0, 1)).is_invertible());
    EXPECT_TRUE(Transform().is_identity());
}

TEST(Transform, MatrixRowsAreRowMajor) {
    const Real rows[4][4] = {{1, 0, 0, 5}, {0, 2, 0, 6}, {0, 0, 3, 7}, {0, 0, 0, 1}};
    const Transform t = Transform::from_rows(rows);
    EXPECT_EQ(t.apply_point(Vec3(1, 1, 1)), Vec3(6, 8, 10));
    EXPECT_EQ(t.apply_vector(Vec3(1, 1, 1)), Vec3(1, 2, 3));
}

TEST(Transform, NormalsUseInverseTransposeUnderNonUniformScale) {
    // A 45-degree plane x + y = 1 with normal (1, 1, 0)/sqrt2; scale x by 2.
    const Transform t = Transform::scale(Vec3(2, 1, 1));
    const Vec3 n = glm::normalize(t.apply_normal(glm::normalize(Vec3(1, 1, 0))));
    expect_near(n, glm::normalize(Vec3(0.5, 1, 0)));
    // The transformed normal stays perpendicular to transformed tangents.
    const Vec3 tangent = t.apply_vector(Vec3(1, -1, 0));
    EXPECT_NEAR(glm::dot(n, tangent), 0.0, 1e-15);
    // Naively transforming the normal as a vector would not be perpendicular.
    EXPECT_GT(std::abs(glm::dot(glm::normalize(t.apply_vector(Vec3(1, 1, 0))), tangent)),
              0.1);
}

TEST(Transform, MeshTransformKeepsNormalsPerpendicular) {
    Mesh m;
    m.positions = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
    m.triangles = {{0, 1, 2}};
    const Vec3 n = glm::normalize(Vec3(1, 1, 1));
    m.corner_normals = {{n, n, n}};
    update_degenerate_flags(m);
    apply_transform(m, Transform::translate(Vec3(0, 0, 5)) *
                           Transform::scale(Vec3(3, 1, 0.5)));
    const Triangle t = m.triangle(0);
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(glm::length(m.normal(0, k)), 1.0, 1e-15);
        EXPECT_NEAR(glm::dot(m.normal(0, k), t.e1), 0.0, 1e-14);
        EXPECT_NEAR(glm::dot(m.normal(0, k), t.e2), 0.0, 1e-14);
        EXPECT_GT(glm::dot(m.normal(0, k), t.unit_normal()), 0.0);
    }
    expect_near(m.positions[0], Vec3(3, 0, 5));
    const Aabb box = bounds(m);
    expect_near(box.lower, Vec3(0, 0, 5));
    expect_near(box.upper, Vec3(3, 1, 5.5));
}

}  // namespace
}  // namespace caustics::geometry
