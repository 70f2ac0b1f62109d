// SPDX-License-Identifier: Apache-2.0
// Square-root envelopes with remainder variables (ALGORITHM-precompute §3.1, §3.2).
#pragma once

#include <optional>

#include "common/math/interval.h"
#include "common/math/polynomial.h"

namespace caustics::math {

// Envelope A (§3.1), for position bounds. On [l, r], l = max(beta.lower, 0),
// r = max(beta.upper, 0):
//   slope * x + intercept - half_gap <= sqrt(x) <= slope * x + intercept + half_gap
// holds in exact arithmetic for the stored doubles and every x in [l, r].
struct SqrtLineEnvelope {
    double slope = 0.0;      // a = 1/(sqrt l + sqrt r)
    double intercept = 0.0;  // b = sqrt(l) sqrt(r)/(sqrt l + sqrt r) + delta
    double half_gap = 0.0;   // delta = (sqrt r - sqrt l)^2 / (8 (sqrt l + sqrt r))
    Interval domain;         // [l, r]
};

// Builds envelope A for beta (finite upper end, CHECK). r == 0 gives a = b = delta = 0
// (exact: sqrt 0 = 0). The analytic delta is then raised, if needed, to a rigorous
// upper bound (outward-rounded interval arithmetic) of
//   max(1/(4a) - b,  b + a l - sqrt l,  b + a r - sqrt r),
// which covers the rounding of a and b: g(x) = sqrt x - a x - b is concave, so
// g <= max_x>=0 g = 1/(4a) - b and g >= min(g(l), g(r)) on [l, r]. The extra width is a
// few ulps of sqrt(r); there is no clamp of l or r (the reference's 0.99e-9, §9.9).
SqrtLineEnvelope make_sqrt_line_envelope(Interval beta);

// Envelope B (§3.2), for irradiance bounds (value AND first derivatives):
//   sqrt(beta) = sqrt_anchor + lambda (beta - anchor) + zeta,
//   lambda = slope_centre + slope_half_range (2y - 1),  zeta = zeta_max x,  x, y in
//   [0,1].
// For each beta in [l, r] the choice lambda = 1/(2 sqrt beta),
// zeta = sqrt(beta) - sqrt_anchor - lambda (beta - anchor) reproduces the value (and
// d/du: lambda d beta/du) exactly, with lambda and zeta inside their ranges.
struct SqrtMeanValueEnvelope {
    double anchor = 0.0;            // l
    double sqrt_anchor = 0.0;       // sqrt(l) rounded DOWN (so zeta >= 0 stays true)
    double slope_centre = 0.0;      // a = (1/sqrt l + 1/sqrt r)/4
    double slope_half_range = 0.0;  // delta_xi = (1/sqrt l - 1/sqrt r)/4
    double zeta_max = 0.0;          // delta_zeta = (sqrt r - sqrt l)^2/(2 sqrt r)
    Interval domain;                // [l, r]
};

// Builds envelope B, or nullopt unless l = beta.lower > 0 (and beta.upper finite): the
// slope 1/(2 sqrt beta) is unbounded as beta -> 0. (The reference clamps l to 0.5e-9,
// which is not conservative when beta really gets smaller.) r = max(beta.upper, l).
// Rounding: [a - delta_xi, a + delta_xi] is computed to contain the outward-rounded
// [1/(2 sqrt r), 1/(2 sqrt l)], and zeta_max is an upward-rounded bound of
// (sqrt r - sqrt l)^2/(2 sqrt r) + (sqrt l - sqrt_anchor) (the anchor's rounding).
std::optional<SqrtMeanValueEnvelope> make_sqrt_mean_value_envelope(Interval beta);

// a beta + b + delta (2 y - 1) with y = x_{y_var}; beta must not depend on y_var
// (CHECK). Constant terms are rounded outward so that the range over y covers
// [a beta + b - delta, a beta + b + delta].
Polynomial sqrt_line_polynomial(const Polynomial& beta, const SqrtLineEnvelope& env,
                                int y_var);

// sqrt(l) + (a + delta_xi (2y - 1)) (beta - l) + delta_zeta x with x = x_{x_var},
// y = x_{y_var}; beta must not depend on x_var or y_var (CHECK), x_var != y_var.
Polynomial sqrt_mean_value_polynomial(const Polynomial& beta,
                                      const SqrtMeanValueEnvelope& env, int x_var,
                                      int y_var);

}  // namespace caustics::math
