// SPDX-License-Identifier: Apache-2.0
// Bernstein ratio bound for p/q on the unit box ("fbound", ALGORITHM-precompute §5.3).
#pragma once

#include "common/math/bernstein.h"
#include "common/math/interval.h"
#include "common/math/polynomial.h"

namespace caustics::math {

// Result of bounding p/q on [0,1]^n. If denominator_sign_definite is false the
// denominator could not be shown to keep one sign (it may vanish), and value is entire().
struct RationalBound {
    Interval value = Interval::entire();
    bool denominator_sign_definite = false;
};

// Sign class of an enclosure. A range touching 0 (e.g. [0, 5], from a zero Bernstein
// coefficient) is NOT one-signed (§9.8): the function may vanish on the box.
enum class RangeSign {
    k_positive,      // lower > 0
    k_negative,      // upper < 0
    k_straddles,     // lower < 0 < upper
    k_touches_zero,  // 0 is an endpoint (including [0, 0])
    k_empty,         // no value (empty or NaN interval)
};

// Classifies r; see RangeSign.
RangeSign sign_of_range(const Interval& r);
// True iff r lies strictly on one side of 0.
bool one_signed(const Interval& r);

// Bounds p/q on the unit box. Both are converted to Bernstein form at the common degree
// (per-variable max, §5.3). If every q_I satisfies |q_I| > e_q (the rounding bound of
// q's coefficients) with one sign, the exact q* is one-signed on the box and
//   p/q = sum_I w_I p_I/q_I,  w_I = q_I B_I / sum_J q_J B_J  (convex weights),
// so p*/q* lies in hull_I ([p_I - e_p, p_I + e_p] / [q_I - e_q, q_I + e_q]) (interval
// division, rounded outward). Otherwise, or if any coefficient is not finite, the result
// is {entire(), false}: never a wrong finite range, never NaN.
RationalBound rational_bound(const Polynomial& p, const Polynomial& q);
// The same for Bernstein forms (elevated to the common degree first).
RationalBound rational_bound(const BernsteinPoly& p, const BernsteinPoly& q);

}  // namespace caustics::math
