// SPDX-License-Identifier: Apache-2.0
// Ratio bound min/max p_I/q_I with rounding-aware sign test (§5.3, §9.8).
#include "common/math/rational_bound.h"

#include <algorithm>
#include <cmath>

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

RationalBound rational_bound(const BernsteinPoly& p_in, const BernsteinPoly& q_in) {
    CAUSTICS_CHECK(p_in.num_vars() == q_in.num_vars());
    Degrees d{};
    for (int v = 0; v < p_in.num_vars(); ++v)
        d[v] = std::max(p_in.degree(v), q_in.degree(v));
    const BernsteinPoly p = p_in.degrees() == d ? p_in : p_in.elevate(d);
    const BernsteinPoly q = q_in.degrees() == d ? q_in : q_in.elevate(d);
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
        const Interval num = Interval(pc[i]) + Interval(-ep, ep);
        const Interval den = Interval(qc[i]) + Interval(-eq, eq);
        // den cannot contain 0: |q_I| > e_q, and the widening is by one ulp only if
        // the endpoints sit exactly next to 0; interval division returns entire() then.
        value = hull(value, num / den);
    }
    if (value.is_empty() || std::isnan(value.lower()) || std::isnan(value.upper()))
        return indefinite;
    // An entire() quotient (see above) means the sign could not be certified either.
    if (!std::isfinite(value.lower()) && !std::isfinite(value.upper())) return indefinite;
    return {value, true};
}

}  // namespace caustics::math
