// SPDX-License-Identifier: Apache-2.0
// Ratio bound min/max p_I/q_I with rounding-aware sign test (§5.3, §9.8).
#include "common/math/rational_bound.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
    // hull_I divide(num_I, den_I), computed without forming the intervals: next_down /
    // next_up are monotone, so the hull of the rounded quotients is the rounded min / max
    // of the raw quotients (bit-identical to rounding each one; neither can return -0
    // resp. +0 from a lower resp. upper end, see interval.h). A den_I containing 0 or a
    // NaN quotient makes divide() return entire(), which the hull keeps, and the result
    // is indefinite; so is a non-finite numerator coefficient.
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < pc.size(); ++i) {
        if (!std::isfinite(pc[i])) return indefinite;
        const double nl = next_down(pc[i] - ep), nu = next_up(pc[i] + ep);
        const double dl = next_down(qc[i] - eq), du = next_up(qc[i] + eq);
        if (dl <= 0.0 && 0.0 <= du) return indefinite;
        if (std::isfinite(nl) && std::isfinite(nu) && std::isfinite(dl) && std::isfinite(du)) {
            // All four ends finite and 0 outside [dl, du]: no quotient is NaN, and as a
            // correctly rounded quotient is monotone in each operand, the least and
            // greatest of the four are the rounded exact extremes, whose operands follow
            // from the signs (the same values the four divisions would give).
            // The sign of the denominator is the same for every I (tested above), so
            // only the operand selections depend on the data (selects, not branches).
            // Positive den: min = nl / (nl >= 0 ? du : dl), max = nu / (nu >= 0 ? dl : du);
            // negative den: min = nu / (nu >= 0 ? du : dl), max = nl / (nl >= 0 ? dl : du)
            // (at a zero numerator both choices give the same +-0).
            double qmin, qmax;
            if (positive) {
                qmin = nl / (nl >= 0.0 ? du : dl);
                qmax = nu / (nu >= 0.0 ? dl : du);
            } else {
                qmin = nu / (nu >= 0.0 ? du : dl);
                qmax = nl / (nl >= 0.0 ? dl : du);
            }
            lo = std::min(lo, qmin);
            hi = std::max(hi, qmax);
            continue;
        }
        const double q0 = nl / dl, q1 = nl / du, q2 = nu / dl, q3 = nu / du;
        if (std::isnan(q0) || std::isnan(q1) || std::isnan(q2) || std::isnan(q3))
            return indefinite;
        lo = std::min(lo, std::min(std::min(q0, q1), std::min(q2, q3)));
        hi = std::max(hi, std::max(std::max(q0, q1), std::max(q2, q3)));
    }
    Interval value = pc.empty() ? Interval::empty_set() : Interval(next_down(lo), next_up(hi));
    if (value.is_empty() || std::isnan(value.lower()) || std::isnan(value.upper()))
        return indefinite;
    // An entire() quotient (see above) means the sign could not be certified either.
    if (!std::isfinite(value.lower()) && !std::isfinite(value.upper())) return indefinite;
    return {value, true};
}

}  // namespace caustics::math
