// SPDX-License-Identifier: Apache-2.0
// Ratio bound min/max p_I/q_I with rounding-aware sign test (§5.3, §9.8).
#include "common/math/rational_bound.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "common/util/check.h"

namespace caustics::math {

RangeSign sign_of_range(const Interval& r) {
    if (r.is_empty()) return RangeSign::k_empty;
    if (r.lower() > 0.0) return RangeSign::k_positive;
    if (r.upper() < 0.0) return RangeSign::k_negative;
    if (r.lower() < 0.0 && r.upper() > 0.0) return RangeSign::k_straddles;
    return RangeSign::k_touches_zero;
}

bool one_signed(const Interval& r) {
    const RangeSign s = sign_of_range(r);
    return s == RangeSign::k_positive || s == RangeSign::k_negative;
}

RationalBound rational_bound(const Polynomial& p, const Polynomial& q) {
    CAUSTICS_CHECK(p.num_vars() == q.num_vars());
    Degrees d{};
    for (int v = 0; v < p.num_vars(); ++v) d[v] = std::max(p.degree(v), q.degree(v));
    return rational_bound(to_bernstein(p, d), to_bernstein(q, d));
}

namespace {

// Interval(c) + Interval(-e, e) for finite c and e >= 0 (see interval.cpp).
Interval point_plus_error(double c, double e) { return {next_down(c - e), next_up(c + e)}; }

// a / b exactly as Interval's operator/ for non-empty a and b, inlined for the loop.
Interval divide(const Interval& a, const Interval& b) {
    if (b.lower() <= 0.0 && 0.0 <= b.upper()) return Interval::entire();
    const double q0 = a.lower() / b.lower(), q1 = a.lower() / b.upper(),
                 q2 = a.upper() / b.lower(), q3 = a.upper() / b.upper();
    if (std::isnan(q0) || std::isnan(q1) || std::isnan(q2) || std::isnan(q3))
        return Interval::entire();
    return {next_down(std::min(std::min(q0, q1), std::min(q2, q3))),
            next_up(std::max(std::max(q0, q1), std::max(q2, q3)))};
}

}  // namespace

RationalBound rational_bound(const BernsteinPoly& p_in, const BernsteinPoly& q_in) {
    CAUSTICS_CHECK(p_in.num_vars() == q_in.num_vars());
    Degrees d{};
    for (int v = 0; v < p_in.num_vars(); ++v)
        d[v] = std::max(p_in.degree(v), q_in.degree(v));
    // Elevate only where needed (no copy when the degrees already agree).
    std::optional<BernsteinPoly> p_up, q_up;
    if (p_in.degrees() != d) p_up.emplace(p_in.elevate(d));
    if (q_in.degrees() != d) q_up.emplace(q_in.elevate(d));
    const BernsteinPoly& p = p_up ? *p_up : p_in;
    const BernsteinPoly& q = q_up ? *q_up : q_in;
    const double ep = p.error_bound(), eq = q.error_bound();
    const RationalBound indefinite{Interval::entire(), false};
    if (!std::isfinite(ep) || !std::isfinite(eq)) return indefinite;

    // Sign test with the rounding bound: |q_I| > e_q for all I, all of one sign. A zero
    // coefficient (or one within e_q of 0) fails, since q* may vanish there (§9.8).
    const auto pc = p.coefficients();
    const auto qc = q.coefficients();
    const bool positive = qc[0] > 0.0;
    for (double v : qc) {
        if (!std::isfinite(v)) return indefinite;
        if (positive ? !(v > eq) : !(v < -eq)) return indefinite;
    }
    Interval value = Interval::empty_set();
    for (std::size_t i = 0; i < pc.size(); ++i) {
        if (!std::isfinite(pc[i])) return indefinite;
        const Interval num = point_plus_error(pc[i], ep);
        const Interval den = point_plus_error(qc[i], eq);
        // den cannot contain 0: |q_I| > e_q, and the widening is by one ulp only if
        // the endpoints sit exactly next to 0; interval division returns entire() then.
        value = hull(value, divide(num, den));
    }
    if (value.is_empty() || std::isnan(value.lower()) || std::isnan(value.upper()))
        return indefinite;
    // An entire() quotient (see above) means the sign could not be certified either.
    if (!std::isfinite(value.lower()) && !std::isfinite(value.upper())) return indefinite;
    return {value, true};
}

}  // namespace caustics::math
