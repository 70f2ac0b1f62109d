// SPDX-License-Identifier: Apache-2.0
// First-order Taylor models in two box variables (affine arithmetic with one remainder
// term): the set { c + a s + b t + e : s, t in [-1, 1], |e| <= r }. The two-bounce
// bounder evaluates its chain with Taylor1 (and solve::detail::Dual<Taylor1> for the
// derivatives): unlike plain intervals, the linear dependence on the box variables is
// carried through every operation, so ranges are tight to second order in the box size
// (no dependency blow-up along a long chain).
//
// Rigour: each operation computes c, a, b in round-to-nearest and adds a bound of every
// rounding error (<= eps per operation, relative to the magnitudes involved) and of every
// neglected higher-order term to r; r is then inflated by a relative 1e-14 (> the
// rounding of the few non-negative terms it sums) and 16 subnormals (underflow). Any
// non-finite coefficient makes the model unbounded (r = inf); `empty` marks the empty set
// (square root of a negative range) and propagates.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/math/interval.h"

namespace caustics::math {

struct Taylor1 {
    double c = 0.0, a = 0.0, b = 0.0, r = 0.0;
    bool empty = false;
};

namespace taylor_detail {

inline constexpr double k_eps = std::numeric_limits<double>::epsilon();
inline constexpr double k_inf = std::numeric_limits<double>::infinity();

inline double up(double x) {
    return x * (1.0 + 1e-14) + 16.0 * std::numeric_limits<double>::denorm_min();
}

// Finishes a result: unbounded if anything is not finite.
inline Taylor1 finish(double c, double a, double b, double r, bool empty) {
    if (empty)
        return Taylor1{0.0, 0.0, 0.0, 0.0, true};
    if (!std::isfinite(c) || !std::isfinite(a) || !std::isfinite(b) || !std::isfinite(r))
        return Taylor1{0.0, 0.0, 0.0, k_inf, false};
    return Taylor1{c, a, b, up(r), false};
}

// |a| + |b| + r: the radius of the model around c (rounded up).
inline double radius(const Taylor1& x) { return up(std::fabs(x.a) + std::fabs(x.b) + x.r); }

}  // namespace taylor_detail

// The exact point v (no box dependence).
inline Taylor1 taylor_constant(double v) { return Taylor1{v, 0.0, 0.0, 0.0, false}; }

// The model of a box coordinate x in [lo, hi]: centre + half-width * s (+ the rounding
// of centre and half-width).
inline Taylor1 taylor_variable(double lo, double hi, bool along_s) {
    const double c = 0.5 * lo + 0.5 * hi, h = 0.5 * hi - 0.5 * lo;
    const double r = taylor_detail::k_eps * (std::fabs(c) + std::fabs(h));
    return along_s ? Taylor1{c, h, 0.0, taylor_detail::up(r), false}
                   : Taylor1{c, 0.0, h, taylor_detail::up(r), false};
}

// Range of the model over the box (outward rounded).
inline Interval range(const Taylor1& x) {
    if (x.empty)
        return Interval::empty_set();
    if (!(x.r < taylor_detail::k_inf))
        return Interval::entire();
    const double m = taylor_detail::radius(x);
    return Interval(next_down(x.c - m), next_up(x.c + m));
}

inline Taylor1 operator-(const Taylor1& x) { return Taylor1{-x.c, -x.a, -x.b, x.r, x.empty}; }

inline Taylor1 operator+(const Taylor1& x, const Taylor1& y) {
    const double c = x.c + y.c, a = x.a + y.a, b = x.b + y.b;
    const double err = taylor_detail::k_eps * (std::fabs(c) + std::fabs(a) + std::fabs(b));
    return taylor_detail::finish(c, a, b, x.r + y.r + err, x.empty || y.empty);
}
inline Taylor1 operator-(const Taylor1& x, const Taylor1& y) { return x + (-y); }

inline Taylor1 operator+(const Taylor1& x, double k) {
    const double c = x.c + k;
    return taylor_detail::finish(c, x.a, x.b, x.r + taylor_detail::k_eps * std::fabs(c),
                                 x.empty);
}
inline Taylor1 operator+(double k, const Taylor1& x) { return x + k; }
inline Taylor1 operator-(const Taylor1& x, double k) { return x + (-k); }
inline Taylor1 operator-(double k, const Taylor1& x) { return (-x) + k; }

inline Taylor1 operator*(const Taylor1& x, double k) {
    const double c = x.c * k, a = x.a * k, b = x.b * k;
    const double err = taylor_detail::k_eps * (std::fabs(c) + std::fabs(a) + std::fabs(b));
    return taylor_detail::finish(c, a, b, std::fabs(k) * x.r + err, x.empty);
}
inline Taylor1 operator*(double k, const Taylor1& x) { return x * k; }

// (c1 + a1 s + b1 t + e1)(c2 + a2 s + b2 t + e2): linear part exact up to rounding;
// a1 a2 s^2 + b1 b2 t^2 = (a1 a2 + b1 b2) / 2 + halves times (2 s^2 - 1) in [-1, 1];
// (a1 b2 + b1 a2) s t in +-|.|; remainders times the other factor's magnitude.
inline Taylor1 operator*(const Taylor1& x, const Taylor1& y) {
    using std::fabs;
    const double cc = x.c * y.c, ca = x.c * y.a, ac = x.a * y.c;
    const double cb = x.c * y.b, bc = x.b * y.c;
    const double qaa = x.a * y.a, qbb = x.b * y.b, qab = x.a * y.b + x.b * y.a;
    const double c = cc + 0.5 * (qaa + qbb);
    const double a = ca + ac, b = cb + bc;
    const double quad = 0.5 * (fabs(qaa) + fabs(qbb)) + fabs(qab);
    const double mx = fabs(x.c) + fabs(x.a) + fabs(x.b);
    const double my = fabs(y.c) + fabs(y.a) + fabs(y.b);
    const double rem = x.r * (my + y.r) + y.r * mx;
    const double err = 2.0 * taylor_detail::k_eps *
                       (fabs(cc) + fabs(ca) + fabs(ac) + fabs(cb) + fabs(bc) + fabs(qaa) +
                        fabs(qbb) + fabs(x.a * y.b) + fabs(x.b * y.a) + fabs(c));
    return taylor_detail::finish(c, a, b, quad + rem + err, x.empty || y.empty);
}

// f(x) = f(c) + f'(c) (x - c) + f''(xi) / 2 (x - c)^2 with |x - c| <= m: given f(c)
// (fc), f'(c) (fp) as computed (relative errors <= 2 eps) and a bound f2 >= |f''| on
// the range.
inline Taylor1 taylor_compose(const Taylor1& x, double fc, double fp, double f2) {
    using std::fabs;
    const double m = taylor_detail::radius(x);
    const double a = fp * x.a, b = fp * x.b;
    const double err = 2.0 * taylor_detail::k_eps * fabs(fc) +
                       4.0 * taylor_detail::k_eps * (fabs(a) + fabs(b) + fabs(fp) * m);
    return taylor_detail::finish(fc, a, b, fabs(fp) * x.r + 0.5 * f2 * m * m + err, false);
}

namespace taylor_detail {

// 1 / x on the model's values in [l, h] (0 < l < h) in chord form: with s the chord slope
// (any s < 0 is valid), 1 / x = (1 / l - s l) + s x + g(x), where g(x) = 1 / x - 1 / l -
// s (x - l) is convex with g(l) = 0, so on [l, h] it lies between its minimum
// 2 sqrt(-s) - 1 / l + s l (at x* = 1 / sqrt(-s)) and max(0, g(h)).
inline Taylor1 reciprocal_chord(const Taylor1& x, double l, double h) {
    const double s = -1.0 / (l * h);
    if (!(s < 0.0) || !std::isfinite(s))
        return Taylor1{0.0, 0.0, 0.0, k_inf, false};
    const Interval S(s), L(l), H(h);
    const Interval inv_l = Interval(1.0) / L;
    const Interval g_h = Interval(1.0) / H - inv_l - S * (H - L);
    const Interval g_min = Interval(2.0) * sqrt(-S) - inv_l + S * L;
    const Interval g = hull(hull(Interval(0.0), g_h), g_min);
    const double g_mid = g.midpoint();
    const Interval k = (inv_l - S * L) + Interval(g_mid);
    const double kc = k.midpoint();
    const double c = kc + s * x.c, a = s * x.a, b = s * x.b;
    const double r = std::fabs(s) * x.r + (g.upper() - g_mid) + (k.upper() - kc) +
                     2.0 * k_eps * (std::fabs(c) + std::fabs(s * x.c) + std::fabs(a) + std::fabs(b));
    return finish(c, a, b, r, false);
}

}  // namespace taylor_detail

// 1 / x: unbounded when the range holds 0. Otherwise the Taylor form (f'' = 2 / x^3) or
// the chord form (taylor_detail::reciprocal_chord, mirrored for negative ranges),
// whichever has the smaller remainder (the chord's wins when the range nears 0).
inline Taylor1 reciprocal(const Taylor1& x) {
    if (x.empty)
        return x;
    const Interval rg = range(x);
    if (!(rg.lower() > 0.0 || rg.upper() < 0.0) || !std::isfinite(rg.lower()) ||
        !std::isfinite(rg.upper()))
        return Taylor1{0.0, 0.0, 0.0, taylor_detail::k_inf, false};
    const double mn = std::min(std::fabs(rg.lower()), std::fabs(rg.upper()));
    const double mx = std::max(std::fabs(rg.lower()), std::fabs(rg.upper()));
    const double f = 1.0 / x.c;
    const double f2 =
        taylor_detail::up(2.0 / (mn * mn * mn) * (1.0 + 8.0 * taylor_detail::k_eps));
    const Taylor1 tangent = taylor_compose(x, f, -(f * f), f2);
    if (!(mx > 1.5 * mn))
        return tangent;  // a narrow relative range: the tangent form is as tight
    const Taylor1 chord = rg.lower() > 0.0
                              ? taylor_detail::reciprocal_chord(x, mn, mx)
                              : -taylor_detail::reciprocal_chord(-x, mn, mx);
    return chord.r < tangent.r ? chord : tangent;
}

inline Taylor1 operator/(const Taylor1& x, const Taylor1& y) { return x * reciprocal(y); }
inline Taylor1 operator/(const Taylor1& x, double k) {
    return x * reciprocal(taylor_constant(k));
}

namespace taylor_detail {

// sqrt on the model's values in [l, h] (0 <= l < h) in chord form: with s the chord
// slope (any s > 0 is valid), sqrt(x) = (sqrt(l) - s l) + s x + g(x), where
// g(x) = sqrt(x) - sqrt(l) - s (x - l) is concave with g(l) = 0, so on [l, h] it lies
// between min(0, g(h)) and its maximum 1 / (4 s) - sqrt(l) + s l (at x* = 1 / (4 s^2)).
// Keeps the linear dependence where the tangent form's f'' bound explodes (l near 0).
inline Taylor1 root_chord(const Taylor1& x, double l, double h) {
    const double s = (std::sqrt(h) - std::sqrt(l)) / (h - l);
    if (!(s > 0.0) || !std::isfinite(s))
        return Taylor1{0.0, 0.0, 0.0, k_inf, false};
    const Interval S(s), L(l);
    const Interval root_l = sqrt(L);
    const Interval g_h = sqrt(Interval(h)) - root_l - S * (Interval(h) - L);
    const Interval g_max = Interval(1.0) / (Interval(4.0) * S) - root_l + S * L;
    const Interval g = hull(hull(Interval(0.0), g_h), g_max);
    const double g_mid = g.midpoint();
    const Interval k = (root_l - S * L) + Interval(g_mid);
    const double kc = k.midpoint();
    const double c = kc + s * x.c, a = s * x.a, b = s * x.b;
    const double r = s * x.r + (g.upper() - g_mid) + (k.upper() - kc) +
                     2.0 * k_eps * (std::fabs(c) + std::fabs(s * x.c) + std::fabs(a) + std::fabs(b));
    return finish(c, a, b, r, false);
}

}  // namespace taylor_detail

// sqrt(x) on the non-negative part of the range (the points where it is defined): empty
// if the range is negative; the constant model [0, sqrt(hi)] if it reaches 0 (the chord
// form on [0, hi] keeps the dependence but its values for the model's negative points
// widened later ranges: measured worse on slab pairs); otherwise the Taylor form with
// f'' = -1 / (4 x^{3/2}) or the chord form on [lo, hi] (taylor_detail::root_chord),
// whichever has the smaller remainder (the chord's wins near TIR, lo << hi).
inline Taylor1 root(const Taylor1& x) {
    if (x.empty)
        return x;
    const Interval rg = range(x);
    if (rg.upper() < 0.0)
        return Taylor1{0.0, 0.0, 0.0, 0.0, true};
    if (!std::isfinite(rg.upper()))
        return Taylor1{0.0, 0.0, 0.0, taylor_detail::k_inf, false};
    if (!(rg.lower() > 0.0)) {
        const double hi = next_up(std::sqrt(rg.upper()));
        return taylor_detail::finish(0.5 * hi, 0.0, 0.0, 0.5 * hi + taylor_detail::k_eps * hi,
                                     false);
    }
    const double f = std::sqrt(x.c);
    const double lo = rg.lower();
    const double f2 =
        taylor_detail::up(0.25 / (lo * std::sqrt(lo)) * (1.0 + 8.0 * taylor_detail::k_eps));
    const Taylor1 tangent = taylor_compose(x, f, 0.5 / f, f2);
    if (!(rg.upper() > 1.5 * lo))
        return tangent;  // a narrow relative range: the tangent form is as tight
    const Taylor1 chord = taylor_detail::root_chord(x, lo, rg.upper());
    return chord.r < tangent.r ? chord : tangent;
}

inline Taylor1 square(const Taylor1& x) { return x * x; }

}  // namespace caustics::math
