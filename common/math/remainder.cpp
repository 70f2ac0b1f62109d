// SPDX-License-Identifier: Apache-2.0
// Square-root envelopes (line and mean-value forms) and their polynomial builders.
#include "common/math/remainder.h"

#include <algorithm>
#include <cmath>

#include "common/util/check.h"

namespace caustics::math {
namespace {

// True iff p has no term involving x_var with a non-zero coefficient.
bool independent_of(const Polynomial& p, int var) { return p.trimmed().degree(var) == 0; }

// c0 + c1 y with c0 <= lo and c0 + c1 >= hi in exact arithmetic (c1 >= 0), so the range
// of c0 + c1 y over y in [0, 1] covers [lo, hi].
std::pair<double, double> covering_line(Interval lo_hi) {
    const double c0 = lo_hi.lower();
    const double c1 = (Interval(lo_hi.upper()) - Interval(c0)).upper();
    return {c0, std::max(c1, 0.0)};
}

}  // namespace

SqrtLineEnvelope make_sqrt_line_envelope(Interval beta) {
    CAUSTICS_CHECK(!beta.is_empty() && std::isfinite(beta.upper()));
    const double l = std::max(beta.lower(), 0.0), r = std::max(beta.upper(), 0.0);
    SqrtLineEnvelope env;
    env.domain = Interval(l, r);
    if (r == 0.0) return env;  // sqrt on [0, 0] is the constant 0: exact.
    // §3.1 in stable form: sqrt r - sqrt l = (r - l)/(sqrt r + sqrt l).
    const double sl = std::sqrt(l), sr = std::sqrt(r), sum = sl + sr;
    const double a = 1.0 / sum;
    const double diff = (r - l) / sum;
    const double delta0 = diff * (diff / (8.0 * sum));
    const double b = sl * (sr / sum) + delta0;
    // Rigorous half-gap for the rounded a, b (see remainder.h): g = sqrt x - a x - b.
    const Interval ia(a), ib(b);
    const Interval g_max = 1.0 / (4.0 * ia) - ib;              // sup_{x>=0} g
    const Interval neg_g_l = ib + ia * l - sqrt(Interval(l));  // -g(l)
    const Interval neg_g_r = ib + ia * r - sqrt(Interval(r));  // -g(r)
    env.slope = a;
    env.intercept = b;
    env.half_gap =
        std::max({delta0, g_max.upper(), neg_g_l.upper(), neg_g_r.upper(), 0.0});
    return env;
}

std::optional<SqrtMeanValueEnvelope> make_sqrt_mean_value_envelope(Interval beta) {
    if (beta.is_empty() || !(beta.lower() > 0.0) || !std::isfinite(beta.upper()))
        return std::nullopt;
    const double l = beta.lower(), r = std::max(beta.upper(), l);
    const Interval sl = sqrt(Interval(l)), sr = sqrt(Interval(r));
    // sqrt'(x) = 1/(2 sqrt x) ranges over [1/(2 sqrt r), 1/(2 sqrt l)] on [l, r].
    const double lam_lo = (1.0 / (2.0 * sr)).lower();
    const double lam_hi = (1.0 / (2.0 * sl)).upper();
    SqrtMeanValueEnvelope env;
    env.domain = Interval(l, r);
    env.anchor = l;
    env.sqrt_anchor = sl.lower();
    // a = (1/sqrt l + 1/sqrt r)/4, delta_xi = (1/sqrt l - 1/sqrt r)/4, made to cover
    // [lam_lo, lam_hi] exactly despite rounding.
    env.slope_centre = 0.5 * lam_lo + 0.5 * lam_hi;
    env.slope_half_range = std::max((Interval(lam_hi) - env.slope_centre).upper(),
                                    (Interval(env.slope_centre) - lam_lo).upper());
    // zeta(beta) = (sqrt beta - sqrt l)^2/(2 sqrt beta) + (sqrt l - sqrt_anchor) is
    // increasing in beta >= l, so its max is at r; sqrt r - sqrt l = (r - l)/(sr + sl).
    const Interval d = (Interval(r) - Interval(l)) / (sr + sl);
    const Interval dd = intersect(d, Interval(0.0, d.upper()));  // d >= 0 since r >= l
    const Interval zeta = dd * dd / (2.0 * sr) + (sl - env.sqrt_anchor);
    env.zeta_max = std::max(zeta.upper(), 0.0);
    return env;
}

Polynomial sqrt_line_polynomial(const Polynomial& beta, const SqrtLineEnvelope& env,
                                int y_var) {
    CAUSTICS_CHECK(y_var >= 0 && y_var < beta.num_vars());
    CAUSTICS_CHECK(independent_of(beta, y_var));
    // b + delta (2y - 1) = c0 + c1 y covering [b - delta, b + delta].
    const Interval ib(env.intercept), id(env.half_gap);
    const auto [c0, c1] = covering_line(Interval((ib - id).lower(), (ib + id).upper()));
    const int n = beta.num_vars();
    return beta * env.slope + c0 + Polynomial::variable(n, y_var) * c1;
}

Polynomial sqrt_mean_value_polynomial(const Polynomial& beta,
                                      const SqrtMeanValueEnvelope& env, int x_var,
                                      int y_var) {
    const int n = beta.num_vars();
    CAUSTICS_CHECK(x_var >= 0 && x_var < n && y_var >= 0 && y_var < n && x_var != y_var);
    CAUSTICS_CHECK(independent_of(beta, x_var) && independent_of(beta, y_var));
    // lambda = a + delta_xi (2y - 1) = c0 + c1 y covering [a - delta_xi, a + delta_xi].
    const Interval ia(env.slope_centre), id(env.slope_half_range);
    const auto [c0, c1] = covering_line(Interval((ia - id).lower(), (ia + id).upper()));
    const Polynomial lambda = Polynomial::variable(n, y_var) * c1 + c0;
    return env.sqrt_anchor + lambda * (beta - env.anchor) +
           Polynomial::variable(n, x_var) * env.zeta_max;
}

}  // namespace caustics::math
