// SPDX-License-Identifier: Apache-2.0
// Outward-rounded interval arithmetic (see interval.h).
#include "common/math/interval.h"

namespace caustics::math {
namespace {

// [lo, hi] widened by one ulp on each side: encloses the exact result of a correctly
// rounded operation whose rounded endpoints are lo and hi.
Interval widen(double lo, double hi) { return {next_down(lo), next_up(hi)}; }

// Product with the interval convention 0 * inf = 0 (the factor 0 is exact, so the
// product set is {0}); avoids NaN endpoints for entire() * [0, 0].
double mul0(double a, double b) { return (a == 0.0 || b == 0.0) ? 0.0 : a * b; }

}  // namespace

Interval Interval::from_value_and_error(double v, double err) {
    err = std::fabs(err);
    return widen(v - err, v + err);
}

double Interval::width() const {
    if (is_empty()) return 0.0;
    return next_up(m_upper - m_lower);
}

double Interval::midpoint() const {
    if (is_empty()) return std::numeric_limits<double>::quiet_NaN();
    return 0.5 * m_lower + 0.5 * m_upper;
}

Interval& Interval::operator+=(const Interval& o) { return *this = *this + o; }
Interval& Interval::operator-=(const Interval& o) { return *this = *this - o; }
Interval& Interval::operator*=(const Interval& o) { return *this = *this * o; }
Interval& Interval::operator/=(const Interval& o) { return *this = *this / o; }

Interval operator+(const Interval& a, const Interval& b) {
    if (a.is_empty() || b.is_empty()) return Interval::empty_set();
    return widen(a.lower() + b.lower(), a.upper() + b.upper());
}

Interval operator-(const Interval& a, const Interval& b) {
    if (a.is_empty() || b.is_empty()) return Interval::empty_set();
    return widen(a.lower() - b.upper(), a.upper() - b.lower());
}

Interval operator*(const Interval& a, const Interval& b) {
    if (a.is_empty() || b.is_empty()) return Interval::empty_set();
    const double p[4] = {mul0(a.lower(), b.lower()), mul0(a.lower(), b.upper()),
                         mul0(a.upper(), b.lower()), mul0(a.upper(), b.upper())};
    return widen(std::min({p[0], p[1], p[2], p[3]}), std::max({p[0], p[1], p[2], p[3]}));
}

Interval operator/(const Interval& a, const Interval& b) {
    if (a.is_empty() || b.is_empty()) return Interval::empty_set();
    if (b.contains(0.0)) return Interval::entire();
    // b has one sign, so a / b is monotone in each endpoint; x / inf = 0 is exact.
    const double q[4] = {a.lower() / b.lower(), a.lower() / b.upper(),
                         a.upper() / b.lower(), a.upper() / b.upper()};
    double lo = q[0], hi = q[0];
    for (double v : q) {
        // inf / inf is NaN: only possible if both a and b are unbounded, where the
        // quotient set is unbounded too.
        if (std::isnan(v)) return Interval::entire();
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    return widen(lo, hi);
}

Interval operator+(const Interval& a, double b) { return a + Interval(b); }
Interval operator+(double a, const Interval& b) { return Interval(a) + b; }
Interval operator-(const Interval& a, double b) { return a - Interval(b); }
Interval operator-(double a, const Interval& b) { return Interval(a) - b; }
Interval operator*(const Interval& a, double b) { return a * Interval(b); }
Interval operator*(double a, const Interval& b) { return Interval(a) * b; }
Interval operator/(const Interval& a, double b) { return a / Interval(b); }
Interval operator/(double a, const Interval& b) { return Interval(a) / b; }

Interval sqrt(const Interval& a) {
    if (a.is_empty() || a.upper() < 0.0) return Interval::empty_set();
    // IEEE sqrt is correctly rounded; widen by one ulp and keep the lower end >= 0.
    const double lo = std::max(a.lower(), 0.0);
    return {std::max(0.0, next_down(std::sqrt(lo))), next_up(std::sqrt(a.upper()))};
}

Interval hull(const Interval& a, const Interval& b) {
    if (a.is_empty()) return b;
    if (b.is_empty()) return a;
    return {std::min(a.lower(), b.lower()), std::max(a.upper(), b.upper())};
}

Interval intersect(const Interval& a, const Interval& b) {
    if (a.is_empty() || b.is_empty()) return Interval::empty_set();
    return {std::max(a.lower(), b.lower()), std::min(a.upper(), b.upper())};
}

}  // namespace caustics::math
