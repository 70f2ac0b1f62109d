// SPDX-License-Identifier: Apache-2.0
#include "common/bounds/box_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/math/bernstein.h"
#include "common/math/poly2.h"
#include "common/math/rational_bound.h"

namespace caustics::bounds {
namespace {

using math::Interval;
using math::Polynomial;

Interval range_of(const Polynomial& p) { return math::to_bernstein(p).coefficient_range(); }

double round_up(double v) { return math::next_up(math::next_up(v)); }

// Position bound of u2 = num / den when den may vanish (§5.5): if num is one-signed,
// 1/u2 = den / num; a one-signed reciprocal inverts to a finite range. Returns
// {resolved, off_receiver, range}. off_receiver: 1/u2 < 1 on the box, so u2 < 0 or
// u2 > 1 wherever the ray meets the receiver plane.
struct ReciprocalResult {
    bool resolved = false;
    bool off_receiver = false;
    Interval value = Interval::entire();
};

ReciprocalResult reciprocal_position(const Polynomial& num, const Polynomial& den) {
    ReciprocalResult out;
    if (!math::one_signed(range_of(num)))
        return out;
    const math::RationalBound r = math::rational_bound(den, num);
    if (!r.denominator_sign_definite)
        return out;
    if (math::one_signed(r.value)) {
        out.resolved = true;
        out.value = Interval(1.0) / r.value;
    } else if (r.value.upper() < 1.0) {
        out.off_receiver = true;
    }
    return out;
}

double clipped_length(const Interval& r) {
    return std::max(0.0, std::min(1.0, r.upper()) - std::max(0.0, r.lower()));
}

// First derivatives of u2 = p / q, v2 = w / q in local coordinates, and
// D3 = q (p_s w_t - p_t w_s) + w (p_t q_s - p_s q_t) + p (q_t w_s - q_s w_t), so that
// det J = D3 / q^3 (the reference's extra k2 factor removed, §11.8).
struct JacobianPieces {
    explicit JacobianPieces(const BoxPolynomials& bp)
        : p(bp.irr_u_num), w(bp.irr_v_num), q(bp.irr_denom),
          p_s(p.derivative(bp.s_var)), p_t(p.derivative(bp.t_var)),
          w_s(w.derivative(bp.s_var)), w_t(w.derivative(bp.t_var)),
          q_s(q.derivative(bp.s_var)), q_t(q.derivative(bp.t_var)),
          d3(q * (p_s * w_t - p_t * w_s) + w * (p_t * q_s - p_s * q_t) +
             p * (q_t * w_s - q_s * w_t)),
          num_vars(bp.num_vars) {}
    const Polynomial& p, &w, &q;
    Polynomial p_s, p_t, w_s, w_t, q_s, q_t, d3;
    int num_vars;
};

// The same pieces for a two-variable box (the reflection chain) on the stack: the same
// operations in the same order as JacobianPieces (math::detail::P2 is bit-identical).
using math::detail::P2;

struct JacobianPieces2 {
    explicit JacobianPieces2(const BoxPolynomials& bp, bool with_d3 = true)
        : p(math::detail::p2_from(bp.irr_u_num)), w(math::detail::p2_from(bp.irr_v_num)),
          q(math::detail::p2_from(bp.irr_denom)) {
        using math::detail::p2_derivative;
        p_s = p2_derivative(p, 0);
        p_t = p2_derivative(p, 1);
        w_s = p2_derivative(w, 0);
        w_t = p2_derivative(w, 1);
        q_s = p2_derivative(q, 0);
        q_t = p2_derivative(q, 1);
        if (with_d3)
            compute_d3();
    }
    void compute_d3() {
        d3 = q * (p_s * w_t - p_t * w_s) + w * (p_t * q_s - p_s * q_t) +
             p * (q_t * w_s - q_s * w_t);
    }
    P2 p, w, q;
    P2 p_s, p_t, w_s, w_t, q_s, q_t, d3;
};

Interval range_of(const P2& p) { return math::detail::p2_to_bernstein(p).coefficient_range(); }

// The Gale-Nikaido test of certify_injective (see box_analysis.h), for either polynomial
// type (the generic Polynomial or the fixed-size two-variable kernel P2).
template <typename Poly>
bool certify_injective_impl(const Poly n[2][2], const double centre[2][2], int det_sign) {
    // Columns of J0 (scaled by q^2 > 0): c0 = N e0, c1 = N e1 at the centre.
    const double c0x = centre[0][0], c0y = centre[1][0];
    const double c1x = centre[0][1], c1y = centre[1][1];
    // det M = c0x c1y - c0y c1x with a rigorous sign (error of the two products and the
    // difference, all < 4 eps of the summed magnitudes).
    const double det_m = c0x * c1y - c0y * c1x;
    const double det_err = 4.0 * std::numeric_limits<double>::epsilon() *
                           (std::fabs(c0x * c1y) + std::fabs(c0y * c1x));
    if (!std::isfinite(det_m) || !(std::fabs(det_m) > det_err) ||
        (det_m > 0.0) != (det_sign > 0))
        return false;
    // (M J)00 = c0 . J e0 > 0 and (M J)11 = c1 . J e1 > 0 on the box (times q^2 > 0).
    const double scale0 = std::max(std::fabs(c0x), std::fabs(c0y));
    const double scale1 = std::max(std::fabs(c1x), std::fabs(c1y));
    if (!(scale0 > 0.0) || !(scale1 > 0.0))
        return false;
    const Poly k00 = n[0][0] * (c0x / scale0) + n[1][0] * (c0y / scale0);
    if (!(range_of(k00).lower() > 0.0))
        return false;
    const Poly k11 = n[0][1] * (c1x / scale1) + n[1][1] * (c1y / scale1);
    return range_of(k11).lower() > 0.0;
}

bool certify_with_sign(const JacobianPieces2& j, int det_sign) {
    if (det_sign == 0)
        return false;
    const P2 n[2][2] = {{j.p_s * j.q - j.q_s * j.p, j.p_t * j.q - j.q_t * j.p},
                        {j.w_s * j.q - j.q_s * j.w, j.w_t * j.q - j.q_t * j.w}};
    double centre[2][2];
    for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c)
            centre[r][c] = math::detail::p2_evaluate(n[r][c], 0.5, 0.5);
    return certify_injective_impl(n, centre, det_sign);
}

// certify_box for a two-variable box; D3 is formed only once q is known to be
// one-signed (otherwise the answer is false either way).
bool certify_box2(const BoxPolynomials& bp) {
    JacobianPieces2 j(bp, false);
    const Interval q = range_of(j.q);
    if (!math::one_signed(q))
        return false;
    j.compute_d3();
    const Interval d3 = range_of(j.d3);
    if (!math::one_signed(d3))
        return false;
    return certify_with_sign(j, (d3.lower() > 0.0) == (q.lower() > 0.0) ? 1 : -1);
}

// Certifies injectivity given the sign of det J (+1/-1, 0 = unknown).
bool certify_with_sign(const JacobianPieces& j, int det_sign) {
    if (det_sign == 0)
        return false;
    // J = N / q^2 with N = [[A, B], [Cc, D]], A = p_s q - q_s p, etc.
    const Polynomial n[2][2] = {{j.p_s * j.q - j.q_s * j.p, j.p_t * j.q - j.q_t * j.p},
                                {j.w_s * j.q - j.q_s * j.w, j.w_t * j.q - j.q_t * j.w}};
    std::array<double, math::k_max_vars> mid{};
    mid.fill(0.5);
    const std::span<const double> at(mid.data(), static_cast<std::size_t>(j.num_vars));
    double centre[2][2];
    for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c)
            centre[r][c] = n[r][c].evaluate(at);  // q^2 > 0 scales J0 only
    return certify_injective(n, centre, det_sign);
}

// Certifies a box from the signs of D3 and q (det J = D3 / q^3), without the ratio.
bool certify_box(const JacobianPieces& j) {
    const Interval d3 = range_of(j.d3), q = range_of(j.q);
    if (!math::one_signed(d3) || !math::one_signed(q))
        return false;
    return certify_with_sign(j, (d3.lower() > 0.0) == (q.lower() > 0.0) ? 1 : -1);
}

// The irradiance bound E = h x_u du dv |q^3 / (D3 C)| / r with C = r^2, r >= r_min.
struct IrradianceResult {
    bool bounded = false;
    double value = k_unbounded;
    double value_min = 0.0;
    bool certified = false;
};

math::RationalBound irradiance_ratio(const JacobianPieces& j, const BoxPolynomials& bp) {
    return math::rational_bound(j.q * j.q * j.q, j.d3 * bp.light_distance2);
}

math::RationalBound irradiance_ratio(const JacobianPieces2& j, const BoxPolynomials& bp) {
    const P2 den = j.d3 * math::detail::p2_from(bp.light_distance2);
    // The common degree of rational_bound (q^3 has degrees 3 deg q: degrees add).
    const int ds = std::max(3 * j.q.ds, den.ds), dt = std::max(3 * j.q.dt, den.dt);
    const math::BernsteinPoly den_b = math::detail::p2_to_bernstein(den, ds, dt);
    // rational_bound's sign test on the denominator first: when it fails the result is
    // indefinite whatever the numerator, so q^3 is not formed.
    const double eq = den_b.error_bound();
    const auto qc = den_b.coefficients();
    const bool positive = qc[0] > 0.0;
    bool definite = std::isfinite(eq);
    for (double v : qc)
        definite = definite && std::isfinite(v) && (positive ? v > eq : v < -eq);
    if (!definite)
        return {};
    const P2 num = j.q * j.q * j.q;
    return math::rational_bound(math::detail::p2_to_bernstein(num, ds, dt), den_b);
}

template <typename Pieces>
IrradianceResult irradiance_bound_with(const BoxPolynomials& bp, const Box& box,
                                       const TriangleConstants& tc, bool try_certify) {
    IrradianceResult out;
    const Pieces j(bp);
    const math::RationalBound f = irradiance_ratio(j, bp);
    if (!f.denominator_sign_definite)
        return out;
    const double lo = std::fabs(f.value.lower()), hi = std::fabs(f.value.upper());
    const double f_max = std::max(lo, hi);
    const double f_min = f.value.lower() * f.value.upper() <= 0.0 ? 0.0 : std::min(lo, hi);
    // r_min: C >= h^2 everywhere, and C's Bernstein range bounds it on the box.
    const Interval c_range = range_of(bp.light_distance2);
    const double h = tc.plane_distance;
    const double r_min = std::sqrt(std::max(c_range.lower(), h * h)) * (1.0 - 1e-15);
    const double r_max = round_up(std::sqrt(std::max(c_range.upper(), 0.0)));
    const double k = round_up(round_up(h * tc.area_ratio) * round_up(box.du * box.dv));
    out.value = r_min > 0.0 ? round_up(round_up(f_max * k) / r_min) : k_unbounded;
    if (!(out.value < k_unbounded))
        out.value = k_unbounded;
    out.value_min = r_max > 0.0 ? f_min * k / r_max * (1.0 - 1e-12) : 0.0;
    out.bounded = out.value < k_unbounded;
    if (!try_certify || !out.bounded)
        return out;
    // det J = D3 / q^3 has the sign of F = q^3 / (D3 C) (C > 0).
    const int det_sign = f.value.lower() > 0.0 ? 1 : (f.value.upper() < 0.0 ? -1 : 0);
    out.certified = certify_with_sign(j, det_sign);
    return out;
}

IrradianceResult irradiance_bound(const BoxPolynomials& bp, const Box& box,
                                  const TriangleConstants& tc, bool try_certify) {
    if (!bp.irradiance_available)
        return {};
    if (bp.num_vars == 2 && bp.s_var == 0 && bp.t_var == 1)
        return irradiance_bound_with<JacobianPieces2>(bp, box, tc, try_certify);
    return irradiance_bound_with<JacobianPieces>(bp, box, tc, try_certify);
}

}  // namespace

bool certify_injective(const Polynomial jacobian_numerator[2][2], const double centre[2][2],
                       int det_sign) {
    return certify_injective_impl(jacobian_numerator, centre, det_sign);
}

BoxVerdict analyze_box(const BoxPolynomials& bp, const Box& box, const TriangleConstants& tc,
                       const BoundParams& params, bool try_certify) {
    BoxVerdict v;
    if (bp.inadmissible || box.u0 + box.v0 > 1.0)
        return v;  // discard: no admissible point, or the box lies beyond u + v = 1
    const bool can_split = box.du > params.min_box;
    // ---- validity signs: discard if some sign is <= 0 on the whole box ----
    for (int k = 0; k < bp.validity_count; ++k) {
        const Interval r = range_of(bp.validity[k]);
        if (!(r.upper() > 0.0))
            return v;
        if (!(r.lower() > 0.0))
            v.flags.sign_ambiguous = true;
    }
    if (box.du * box.dv < params.sign_split_min_area)
        v.flags.sign_ambiguous = false;  // kept whole: conservative
    // ---- position bound ----
    bool resolved = false;
    // One conversion per polynomial at the common degree (ranges at a higher degree are
    // still enclosures, and no tighter one is lost: elevation only narrows them).
    math::Degrees common{};
    for (int k = 0; k < bp.num_vars; ++k)
        common[k] = std::max({bp.u_num.degree(k), bp.v_num.degree(k), bp.denom.degree(k)});
    const math::BernsteinPoly denom_b = math::to_bernstein(bp.denom, common);
    if (math::one_signed(denom_b.coefficient_range())) {
        const math::RationalBound u =
            math::rational_bound(math::to_bernstein(bp.u_num, common), denom_b);
        const math::RationalBound w =
            math::rational_bound(math::to_bernstein(bp.v_num, common), denom_b);
        resolved = u.denominator_sign_definite && w.denominator_sign_definite;
        v.u2 = u.value;
        v.v2 = w.value;
    } else {
        const ReciprocalResult u = reciprocal_position(bp.u_num, bp.denom);
        const ReciprocalResult w = reciprocal_position(bp.v_num, bp.denom);
        if (u.off_receiver || w.off_receiver)
            return v;
        resolved = u.resolved && w.resolved;
        v.u2 = u.value;
        v.v2 = w.value;
    }
    if (resolved && (v.u2.upper() < 0.0 || v.u2.lower() > 1.0 || v.v2.upper() < 0.0 ||
                     v.v2.lower() > 1.0))
        return v;  // off the receiver (symmetric in u2 and v2, fixing §11.7)
    v.flags.position_unresolved = !resolved;
    const double tau = params.tolerance;
    const bool overshoot_receiver =
        resolved && (v.u2.lower() < -tau || v.u2.upper() > 1.0 + tau ||
                     v.v2.lower() < -tau || v.v2.upper() > 1.0 + tau);
    const bool overshoot_triangle = box.u0 + box.du + box.v0 + box.dv > 1.0 + tau;
    if (v.flags.sign_ambiguous || overshoot_receiver || overshoot_triangle || !resolved) {
        if (can_split) {
            v.action = BoxAction::split;
            // Certify the box before splitting it, so that its leaves share one
            // sub-domain: fewer, larger sub-domains give tighter sums.
            if (try_certify && resolved && bp.irradiance_available)
                v.flags.certified = bp.num_vars == 2 && bp.s_var == 0 && bp.t_var == 1
                                        ? certify_box2(bp)
                                        : certify_box(JacobianPieces(bp));
            return v;
        }
        if (!resolved)
            v.u2 = v.v2 = Interval(0.0, 1.0);  // whole receiver
    }
    // ---- irradiance bound ----
    const IrradianceResult e = irradiance_bound(bp, box, tc, try_certify && resolved);
    v.value = e.value;
    v.value_min = e.value_min;
    v.flags.irradiance_unbounded = !e.bounded;
    v.flags.certified = e.certified;
    const double area = clipped_length(v.u2) * clipped_length(v.v2);
    const double ratio = v.value / std::max(v.value_min, params.min_irradiance_floor);
    v.action = (ratio > params.alpha && area > params.sigma && can_split) ? BoxAction::split
                                                                          : BoxAction::leaf;
    return v;
}

}  // namespace caustics::bounds
