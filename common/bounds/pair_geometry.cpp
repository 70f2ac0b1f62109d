// SPDX-License-Identifier: Apache-2.0
// Exclusion tests of the pair pruning (pair_geometry.h).
//
// Cones (as common/solve/cone_exclusion.cpp): with unit w within angle a of axis A,
// |w - A| = 2 sin(angle / 2) <= 2 sin(a / 2) (chord). So h = cp w_p + cn w_n lies within
// delta = cp 2 sin(a_p / 2) + cn 2 sin(a_n / 2) of H = cp A_p + cn A_n, and for delta <
// |H| its direction is within asin(delta / |H|) of H's. A root needs h || s n, i.e.
// angle(H, s A_n) <= asin(delta / |H|) + nu (nu: normal cone half-angle).
// Sides: angle(n, w) lies in angle(A_n, A_w) -+ (nu + a_w); n . w > 0 needs it below
// pi/2, n . w < 0 above.
// Rounding: angles are atan2 of O(1) unit vectors (error ~1e-15 rad); cone vectors are
// differences of points, each at least 1e-6 of the coordinate scale (direction error
// <= ~4e-16 scale / |v| < 1e-9 rad); every test keeps k_margin = 1e-9 rad.
#include "common/bounds/pair_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>

namespace caustics::bounds::pair_detail {
namespace {

using math::Interval;

constexpr double k_margin = 1e-9;
constexpr double k_half_pi = 0.5 * std::numbers::pi;
constexpr double k_inf = std::numeric_limits<double>::infinity();

double angle(const Vec3& x, const Vec3& y) {
    return std::atan2(glm::length(glm::cross(x, y)), glm::dot(x, y));
}

double max_abs(const Vec3& v) {
    return std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)});
}

// True when n . w has the sign `sign` nowhere (both cones valid).
bool side_impossible(int sign, const Cone& n, const Cone& w) {
    if (!n.valid || !w.valid)
        return false;
    const double theta = angle(n.axis, w.axis), spread = n.half + w.half + k_margin;
    return sign > 0 ? theta - spread >= k_half_pi : theta + spread <= k_half_pi;
}

// True when h = cp w_p + cn w_n can never be parallel to s n (all cones valid).
bool half_vector_impossible(const Cone& p, double cp, const Cone& w, double cn, const Cone& n,
                            double s) {
    if (!p.valid || !w.valid || !n.valid)
        return false;
    const Vec3 h = cp * p.axis + cn * w.axis;
    const double delta = cp * 2.0 * std::sin(0.5 * p.half) + cn * 2.0 * std::sin(0.5 * w.half);
    const double h_len = glm::length(h);
    if (!(delta < h_len * (1.0 - 1e-9)))
        return false;  // h may vanish
    const double spread = std::asin(delta / h_len);
    return angle(h, s * n.axis) > spread + n.half + k_margin;
}

Interval clamp_unit(const Interval& a) { return math::intersect(a, Interval(-1.0, 1.0)); }
Interval square(const Interval& a) { return math::intersect(a * a, Interval(0.0, k_inf)); }

using IV3 = std::array<Interval, 3>;

Interval dot(const IV3& a, const IV3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// a / |a| per component (clamped to [-1, 1]); nullopt-like `ok` false if |a| may be 0.
bool normalize(IV3& a) {
    const Interval len = math::sqrt(square(a[0]) + square(a[1]) + square(a[2]));
    if (len.is_empty() || !(len.lower() > 0.0))
        return false;
    for (Interval& c : a)
        c = clamp_unit(c / len);
    return true;
}

// One refraction branch: t = eta d + (eta c - sqrt(k)) m, c = -m . d in [0, 1].
bool refract_branch(const IV3& d, const IV3& m, double eta, IV3& out) {
    const Interval c = math::intersect(-dot(m, d), Interval(0.0, 1.0));
    if (c.is_empty())
        return false;
    const Interval k =
        math::intersect(1.0 - eta * eta * (1.0 - square(c)), Interval(0.0, k_inf));
    if (k.is_empty())
        return false;  // total internal reflection everywhere on the piece
    const Interval f = eta * c - math::sqrt(k);
    for (int i = 0; i < 3; ++i)
        out[i] = clamp_unit(eta * d[i] + f * m[i]);
    return true;
}

}  // namespace

Corners corners_of(const SpecularTriangle& t) {
    const std::array<Vec3, 3> p{t.p0, t.p0 + t.e1, t.p0 + t.e2};
    const std::array<Vec3, 3> n{t.n0, t.n0 + t.dn1, t.n0 + t.dn2};
    const Vec3 cp = (p[0] + p[1] + p[2]) / 3.0, cn = (n[0] + n[1] + n[2]) / 3.0;
    Corners c;
    for (std::size_t k = 0; k < 3; ++k) {
        c.p[k] = cp + (1.0 + k_enlarge) * (p[k] - cp);
        c.n[k] = cn + (1.0 + k_enlarge) * (n[k] - cn);
    }
    // The box also covers the rounding of the corners (~1 ulp of the coordinates).
    const Vec3 lo = glm::min(glm::min(c.p[0], c.p[1]), c.p[2]);
    const Vec3 hi = glm::max(glm::max(c.p[0], c.p[1]), c.p[2]);
    const double pad = 1e-12 * std::max(max_abs(lo), max_abs(hi));
    c.lo = lo - Vec3(pad);
    c.hi = hi + Vec3(pad);
    return c;
}

std::array<Corners, 4> split(const Corners& c) {
    auto mid = [](const Vec3& a, const Vec3& b) { return 0.5 * (a + b); };
    const Vec3 pab = mid(c.p[0], c.p[1]), pbc = mid(c.p[1], c.p[2]), pca = mid(c.p[2], c.p[0]);
    const Vec3 nab = mid(c.n[0], c.n[1]), nbc = mid(c.n[1], c.n[2]), nca = mid(c.n[2], c.n[0]);
    auto make = [](const Vec3& a, const Vec3& b, const Vec3& d, const Vec3& na, const Vec3& nb,
                   const Vec3& nd) {
        Corners s;
        s.p = {a, b, d};
        s.n = {na, nb, nd};
        // Midpoints carry a rounding error of ~1 ulp: widen the box by a relative 1e-12.
        const Vec3 lo = glm::min(glm::min(a, b), d), hi = glm::max(glm::max(a, b), d);
        const double pad = 1e-12 * std::max(max_abs(lo), max_abs(hi));
        s.lo = lo - Vec3(pad);
        s.hi = hi + Vec3(pad);
        return s;
    };
    return {make(c.p[0], pab, pca, c.n[0], nab, nca), make(pab, c.p[1], pbc, nab, c.n[1], nbc),
            make(pca, pbc, c.p[2], nca, nbc, c.n[2]), make(pab, pbc, pca, nab, nbc, nca)};
}

std::array<Vec3, 4> receiver_piece(const Vec3& origin, const Vec3& edge_u, const Vec3& edge_v,
                                   double u0, double v0, double du, double dv) {
    const Vec3 o = origin + u0 * edge_u + v0 * edge_v;
    return {o, o + du * edge_u, o + du * edge_u + dv * edge_v, o + dv * edge_v};
}

Range facing_range(const Corners& t, std::span<const Vec3> points) {
    Range r{k_inf, -k_inf};
    double n_max = 0.0, size = 0.0;
    for (const Vec3& n : t.n)
        n_max = std::max(n_max, max_abs(n));
    for (const Vec3& q : points) {
        double b[6];
        for (int i = 0; i < 3; ++i) {
            b[i] = glm::dot(t.n[i], q - t.p[i]);
            size = std::max({size, max_abs(q), max_abs(t.p[i])});
        }
        b[3] = 0.5 * (glm::dot(t.n[0], q - t.p[1]) + glm::dot(t.n[1], q - t.p[0]));
        b[4] = 0.5 * (glm::dot(t.n[1], q - t.p[2]) + glm::dot(t.n[2], q - t.p[1]));
        b[5] = 0.5 * (glm::dot(t.n[2], q - t.p[0]) + glm::dot(t.n[0], q - t.p[2]));
        for (double v : b) {
            r.lo = std::min(r.lo, v);
            r.hi = std::max(r.hi, v);
        }
    }
    // Each coefficient: a difference (error <= ulp(size)) and a 3-term dot product of
    // magnitude <= 3 n_max 2 size: 1e-12 relative is far above the few ulps involved.
    const double eps = 1e-12 * n_max * size + std::numeric_limits<double>::denorm_min();
    r.lo -= eps;
    r.hi += eps;
    if (!std::isfinite(r.lo) || !std::isfinite(r.hi))
        return Range{-k_inf, k_inf};
    return r;
}

bool sides_excluded(const VertexRule& rule, const Range& prev, const Range& next) {
    if (rule.reflect)
        return !(prev.hi > 0.0) || !(next.hi > 0.0);
    const bool entering = prev.hi > 0.0 && next.lo < 0.0;
    const bool leaving = prev.lo < 0.0 && next.hi > 0.0;
    return !entering && !leaving;
}

Cone cone_of(std::span<const Vec3> vectors, double scale) {
    Cone cone;
    Vec3 sum(0.0);
    const double min_len = 1e-6 * scale;
    for (const Vec3& v : vectors) {
        const double len = glm::length(v);
        if (!(len > min_len) || !std::isfinite(len))
            return cone;
        sum += v / len;
    }
    const double len = glm::length(sum);
    if (!(len > 1e-6))
        return cone;
    cone.axis = sum / len;
    // The widest vector by tan(angle) = |A x v| / (A . v) (monotone below pi/2, accurate
    // for small angles, unlike a cosine), then one atan2 for its angle.
    double best_s = 0.0, best_c = 1.0;
    for (const Vec3& v : vectors) {
        const double c = glm::dot(cone.axis, v);
        if (!(c > 0.0))
            return cone;  // pi/2 or more from the axis
        const double sn = glm::length(glm::cross(cone.axis, v));
        if (sn * best_c > best_s * c) {
            best_s = sn;
            best_c = c;
        }
    }
    cone.half = std::atan2(best_s, best_c);
    cone.valid = cone.half < k_half_pi - 1e-6;
    return cone;
}

bool vertex_excluded(const VertexRule& rule, const Cone& prev, const Cone& next,
                     const Cone& normal) {
    if (rule.reflect)
        return side_impossible(+1, normal, prev) || side_impossible(+1, normal, next) ||
               half_vector_impossible(prev, 1.0, next, 1.0, normal, +1.0);
    const double s = rule.ior > 1.0 ? -1.0 : 1.0;
    const bool no_half_vector = rule.ior == 1.0;  // straight through: h = 0, no test
    const bool entering =
        !side_impossible(+1, normal, prev) && !side_impossible(-1, normal, next) &&
        (no_half_vector || !half_vector_impossible(prev, 1.0, next, rule.ior, normal, s));
    const bool leaving =
        !side_impossible(-1, normal, prev) && !side_impossible(+1, normal, next) &&
        (no_half_vector || !half_vector_impossible(prev, rule.ior, next, 1.0, normal, s));
    return !entering && !leaving;
}

DirectionBox outgoing_box(const Corners& piece, const Vec3& light, const VertexRule& rule) {
    DirectionBox box;
    for (Interval& c : box.c)
        c = Interval(-1.0, 1.0);
    IV3 d, n;
    for (int i = 0; i < 3; ++i) {
        d[i] = Interval(piece.lo[i], piece.hi[i]) - light[i];
        n[i] = Interval(std::min({piece.n[0][i], piece.n[1][i], piece.n[2][i]}),
                        std::max({piece.n[0][i], piece.n[1][i], piece.n[2][i]}));
    }
    if (!normalize(d) || !normalize(n))
        return box;  // direction undefined somewhere: no information
    const Interval cn = clamp_unit(dot(n, d));
    if (rule.reflect) {
        const Interval c = math::intersect(cn, Interval(-1.0, 0.0));  // light in front
        if (c.is_empty()) {
            box.empty = true;
            return box;
        }
        for (int i = 0; i < 3; ++i)
            box.c[i] = clamp_unit(d[i] - 2.0 * c * n[i]);
        return box;
    }
    IV3 in, out;
    const IV3 m_out{-n[0], -n[1], -n[2]};
    const bool entering = refract_branch(d, n, 1.0 / rule.ior, in);
    const bool leaving = refract_branch(d, m_out, rule.ior, out);
    if (!entering && !leaving) {
        box.empty = true;
        return box;
    }
    for (int i = 0; i < 3; ++i)
        box.c[i] =
            entering && leaving ? math::hull(in[i], out[i]) : (entering ? in[i] : out[i]);
    return box;
}

bool ray_may_meet(const Vec3& x_lo, const Vec3& x_hi, const DirectionBox& d, const Vec3& b_lo,
                  const Vec3& b_hi) {
    if (d.empty)
        return false;
    IV3 w;
    for (int i = 0; i < 3; ++i)
        w[i] = Interval(b_lo[i], b_hi[i]) - Interval(x_lo[i], x_hi[i]);
    // w = tau d (tau > 0) needs w x d = 0 and w . d = tau |d|^2 > 0.
    const Interval cx = w[1] * d.c[2] - w[2] * d.c[1];
    const Interval cy = w[2] * d.c[0] - w[0] * d.c[2];
    const Interval cz = w[0] * d.c[1] - w[1] * d.c[0];
    if (!cx.contains(0.0) || !cy.contains(0.0) || !cz.contains(0.0))
        return false;
    return dot(w, IV3{d.c[0], d.c[1], d.c[2]}).upper() > 0.0;
}

}  // namespace caustics::bounds::pair_detail
