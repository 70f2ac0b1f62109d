// SPDX-License-Identifier: Apache-2.0
// Affine 4x4 transforms: points, vectors, and normals (inverse transpose of the 3x3
// part).
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

#include "common/geometry/vec.h"

namespace caustics::geometry {

// An affine transform x -> A x + t. The normal matrix (A^-1)^T is kept alongside.
// Construct through the factories; a singular linear part gives is_invertible() == false
// and a zero normal matrix (callers reject such transforms before use).
class Transform {
public:
    Transform() = default;

    // Returns the transform of a 4x4 matrix given in row-major order
    // (rows[r][c] = element of row r, column c). The last row is ignored: callers check
    // that it is (0, 0, 0, 1) before calling.
    static Transform from_rows(const Real rows[4][4]) {
        glm::dmat4 m(1.0);
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                m[c][r] = rows[r][c];  // glm is column-major: m[column][row]
        m[0][3] = m[1][3] = m[2][3] = 0.0;
        m[3][3] = 1.0;
        return Transform(m);
    }
    static Transform from_matrix(const glm::dmat4& m) { return Transform(m); }

    static Transform translate(const Vec3& t) {
        glm::dmat4 m(1.0);
        m[3] = glm::dvec4(t, 1.0);
        return Transform(m);
    }
    static Transform scale(const Vec3& s) {
        glm::dmat4 m(1.0);
        m[0][0] = s.x;
        m[1][1] = s.y;
        m[2][2] = s.z;
        return Transform(m);
    }
    // Returns the right-handed rotation by angle_deg degrees about axis (need not be
    // unit length; a zero axis gives the identity).
    static Transform rotate_deg(const Vec3& axis, Real angle_deg) {
        const Real len = glm::length(axis);
        if (!(len > 0.0))
            return Transform();
        const Vec3 a = axis / len;
        const Real theta = angle_deg * (3.14159265358979323846 / 180.0);
        const Real c = std::cos(theta), s = std::sin(theta), t = 1.0 - c;
        // Rodrigues' formula R = c I + s [a]x + t a a^T, written by rows.
        const Real rows[4][4] = {
            {t * a.x * a.x + c, t * a.x * a.y - s * a.z, t * a.x * a.z + s * a.y, 0.0},
            {t * a.x * a.y + s * a.z, t * a.y * a.y + c, t * a.y * a.z - s * a.x, 0.0},
            {t * a.x * a.z - s * a.y, t * a.y * a.z + s * a.x, t * a.z * a.z + c, 0.0},
            {0.0, 0.0, 0.0, 1.0}};
        return from_rows(rows);
    }

    // Returns the composition: (a * b)(x) = a(b(x)).
    friend Transform operator*(const Transform& a, const Transform& b) {
        return Transform(a.m_matrix * b.m_matrix);
    }

    Vec3 apply_point(const Vec3& p) const { return Vec3(m_matrix * glm::dvec4(p, 1.0)); }
    Vec3 apply_vector(const Vec3& v) const { return Vec3(m_matrix * glm::dvec4(v, 0.0)); }
    // Returns (A^-1)^T n, not normalized (callers normalize).
    Vec3 apply_normal(const Vec3& n) const { return m_normal_matrix * n; }

    const glm::dmat4& matrix() const { return m_matrix; }
    const glm::dmat3& normal_matrix() const { return m_normal_matrix; }
    Real determinant() const { return glm::determinant(glm::dmat3(m_matrix)); }
    bool is_identity() const { return m_matrix == glm::dmat4(1.0); }

    // True when the linear part is invertible: |det A| > 1e-12 * (max |a_ij|)^3 and
    // every element is finite.
    bool is_invertible() const {
        const glm::dmat3 a(m_matrix);
        Real largest = 0.0;
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r) {
                if (!std::isfinite(a[c][r]))
                    return false;
                largest = std::max(largest, std::abs(a[c][r]));
            }
        for (int r = 0; r < 3; ++r)
            if (!std::isfinite(m_matrix[3][r]))
                return false;
        const Real det = glm::determinant(a);
        return std::abs(det) > 1e-12 * largest * largest * largest;
    }

private:
    explicit Transform(const glm::dmat4& m) : m_matrix(m) {
        const glm::dmat3 a(m);
        const Real det = glm::determinant(a);
        m_normal_matrix = det != 0.0 ? glm::transpose(glm::inverse(a)) : glm::dmat3(0.0);
    }

    glm::dmat4 m_matrix{1.0};
    glm::dmat3 m_normal_matrix{1.0};
};

}  // namespace caustics::geometry
