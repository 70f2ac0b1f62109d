// SPDX-License-Identifier: Apache-2.0
// Direction-cone exclusion of a whole triangle (cone_exclusion.h).
//
// Cones. For corner vectors c_k (k = 0, 1, 2) let A = normalize(sum c_k^) and
// half = max_k angle(A, c_k). If half < pi/2 the set {w : angle(w, A) <= half} is a convex
// cone holding every c_k, hence every non-negative combination of them: the directions
// of n(u, v), pL - x1(u, v) and x2 - x1(u, v) over the triangle (all affine in (u, v),
// so convex combinations of the corner values).
// Half-vector. With a^, b^ within angles alpha, beta of the axes A_a, A_b:
//   |a^ - A_a| <= 2 sin(alpha / 2)  (chord),  so  |h - H| <= delta,
//   H = ci A_a + co A_b,  delta = ci 2 sin(alpha / 2) + co 2 sin(beta / 2),
// and for delta < |H| the direction of h is within eta = asin(delta / |H|) of H. A root
// needs h parallel to +-n (r0 = r1 = 0 and forward-trace acceptance are the reflection /
// refraction law, solve_math.h), i.e. a line angle 0 between h and n; it is at least
// min(theta, pi - theta) - eta - nu, theta = angle(H, A_n), nu the normal cone's half.
// Sides. angle(n, a) lies within angle(A_n, A_a) -+ (nu + alpha); n . a > 0 needs it
// below pi/2, n . a < 0 above (same for b with beta).
// Rounding: every angle is atan2(|x cross y|, x . y) of O(1) unit vectors (absolute
// error ~1e-15); each test keeps a margin of k_margin = 1e-9 rad.
#include "common/solve/cone_exclusion.h"

#include <array>
#include <cmath>
#include <numbers>
#include <optional>

#include <glm/geometric.hpp>

namespace caustics::solve::detail {
namespace {

constexpr double k_margin = 1e-9;   // radians, absorbs rounding of the angles
constexpr double k_enlarge = 1e-6;  // relative enlargement of the triangle
constexpr double k_half_pi = 0.5 * std::numbers::pi;

struct Cone {
    Vec3 axis{0.0};
    double half = 0.0;  // half-angle, < pi/2
};

double angle(const Vec3& x, const Vec3& y) {
    return std::atan2(glm::length(glm::cross(x, y)), glm::dot(x, y));
}

// The cone around three vectors; nullopt for a zero vector or a half-angle near pi/2.
std::optional<Cone> cone_of(const std::array<Vec3, 3>& c) {
    Vec3 sum(0.0);
    for (const Vec3& v : c) {
        const double len = glm::length(v);
        if (!(len > 0.0) || !std::isfinite(len))
            return std::nullopt;
        sum += v / len;
    }
    const double len = glm::length(sum);
    if (!(len > 0.0))
        return std::nullopt;
    Cone cone{sum / len, 0.0};
    for (const Vec3& v : c)
        cone.half = std::max(cone.half, angle(cone.axis, v));
    if (!(cone.half < k_half_pi - 1e-6))
        return std::nullopt;
    return cone;
}

// True when n . w has the sign `sign` (+1 / -1) nowhere: the angle between the cones'
// directions stays on the wrong side of pi/2.
bool side_impossible(int sign, const Cone& n, const Cone& w) {
    if (sign == 0)
        return false;
    const double theta = angle(n.axis, w.axis), spread = n.half + w.half + k_margin;
    return sign > 0 ? theta - spread >= k_half_pi : theta + spread <= k_half_pi;
}

}  // namespace

bool cone_excludes(const Problem& p, const SideRule& rule) {
    const bounds::SpecularTriangle& t = p.tri;
    const std::array<Vec3, 3> corner{t.p0, t.p0 + t.e1, t.p0 + t.e2};
    const std::array<Vec3, 3> normal{t.n0, t.n0 + t.dn1, t.n0 + t.dn2};
    const Vec3 centre = (corner[0] + corner[1] + corner[2]) / 3.0;
    const Vec3 centre_n = (normal[0] + normal[1] + normal[2]) / 3.0;
    std::array<Vec3, 3> n{}, a{}, b{};
    for (std::size_t k = 0; k < 3; ++k) {
        // Corners of the enlarged triangle; n is affine, so its values extrapolate alike.
        const Vec3 x = centre + (1.0 + k_enlarge) * (corner[k] - centre);
        n[k] = centre_n + (1.0 + k_enlarge) * (normal[k] - centre_n);
        a[k] = p.light - x;
        b[k] = p.x2 - x;
    }
    const auto cn = cone_of(n), ca = cone_of(a), cb = cone_of(b);
    if (!cn || !ca || !cb)
        return false;
    if (side_impossible(rule.light_side, *cn, *ca) || side_impossible(rule.out_side, *cn, *cb))
        return true;
    const Vec3 h = p.ci * ca->axis + p.co * cb->axis;
    const double delta =
        p.ci * 2.0 * std::sin(0.5 * ca->half) + p.co * 2.0 * std::sin(0.5 * cb->half);
    const double h_len = glm::length(h);
    if (!(delta < h_len * (1.0 - 1e-9)))
        return false;  // h may vanish
    const double eta = std::asin(delta / h_len);
    const double theta = angle(h, cn->axis);
    return std::min(theta, std::numbers::pi - theta) > eta + cn->half + k_margin;
}

}  // namespace caustics::solve::detail
