// SPDX-License-Identifier: Apache-2.0
// Closed intervals of doubles with outward rounding (pbrt's Interval, snake_case).
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>

namespace caustics::math {

// A closed interval [lower, upper] of the extended reals. Every operation rounds the
// computed endpoints outward by one ulp (std::nextafter), which is at least the 0.5 ulp
// error of a correctly rounded IEEE operation, so each result encloses the exact set
// {x op y}. An interval with lower > upper (or a NaN endpoint) is empty; operations on
// empty intervals return empty intervals.
class Interval {
public:
    // The degenerate interval [0, 0].
    constexpr Interval() = default;
    // The exact point [v, v] (no widening: v is taken as exact).
    constexpr explicit Interval(double v) : m_lower(v), m_upper(v) {}
    // [lower, upper] as given (no widening); lower > upper gives an empty interval.
    constexpr Interval(double lower, double upper) : m_lower(lower), m_upper(upper) {}

    // [-inf, +inf].
    static constexpr Interval entire() {
        return {-std::numeric_limits<double>::infinity(),
                std::numeric_limits<double>::infinity()};
    }
    // The canonical empty interval [+inf, -inf].
    static constexpr Interval empty_set() {
        return {std::numeric_limits<double>::infinity(),
                -std::numeric_limits<double>::infinity()};
    }
    // [v - err, v + err] rounded outward; err < 0 is treated as |err|.
    static Interval from_value_and_error(double v, double err);

    constexpr double lower() const { return m_lower; }
    constexpr double upper() const { return m_upper; }
    // True if the interval holds no number (lower > upper or a NaN endpoint).
    constexpr bool is_empty() const { return !(m_lower <= m_upper); }
    // upper - lower rounded up; 0 for an empty interval.
    double width() const;
    // Midpoint (lower + upper) / 2 computed without overflow; NaN if empty.
    double midpoint() const;
    constexpr bool contains(double v) const { return m_lower <= v && v <= m_upper; }
    // True if other is a subset of this interval (the empty set is in every interval).
    constexpr bool contains(const Interval& other) const {
        return other.is_empty() || (m_lower <= other.m_lower && other.m_upper <= m_upper);
    }
    constexpr bool operator==(const Interval&) const = default;

    Interval operator-() const { return {-m_upper, -m_lower}; }
    Interval& operator+=(const Interval& o);
    Interval& operator-=(const Interval& o);
    Interval& operator*=(const Interval& o);
    Interval& operator/=(const Interval& o);

private:
    double m_lower = 0.0;
    double m_upper = 0.0;
};

// Next double below / above v (identity on -inf / +inf respectively; NaN stays NaN).
// Bit-exact with std::nextafter(v, -/+inf) for every non-NaN v (tested), via the
// ordering of IEEE bit patterns: for finite non-zero v, the next double away from zero
// has bit pattern + 1, towards zero - 1; +-0 step to +-denorm_min.
inline double next_up(double v) {
    if (!(v < std::numeric_limits<double>::infinity())) return v;  // +inf, NaN
    if (v == 0.0) return std::numeric_limits<double>::denorm_min();
    const auto b = std::bit_cast<std::uint64_t>(v);
    return std::bit_cast<double>(v > 0.0 ? b + 1 : b - 1);
}
inline double next_down(double v) {
    if (!(v > -std::numeric_limits<double>::infinity())) return v;  // -inf, NaN
    if (v == 0.0) return -std::numeric_limits<double>::denorm_min();
    const auto b = std::bit_cast<std::uint64_t>(v);
    return std::bit_cast<double>(v > 0.0 ? b - 1 : b + 1);
}

// The operations, inline: the exact solver's interval exclusion calls them in its
// innermost loop (issue 10: out of line they took 75 % of a refraction render).
namespace interval_detail {

// [lo, hi] widened by one ulp on each side: encloses the exact result of a correctly
// rounded operation whose rounded endpoints are lo and hi.
inline Interval widen(double lo, double hi) { return {next_down(lo), next_up(hi)}; }

// Product with the interval convention 0 * inf = 0 (the factor 0 is exact, so the
// product set is {0}); avoids NaN endpoints for entire() * [0, 0].
inline double mul0(double a, double b) { return (a == 0.0 || b == 0.0) ? 0.0 : a * b; }

}  // namespace interval_detail

inline Interval Interval::from_value_and_error(double v, double err) {
    err = std::fabs(err);
    return interval_detail::widen(v - err, v + err);
}

inline double Interval::width() const {
    if (is_empty()) return 0.0;
    return next_up(m_upper - m_lower);
}

inline double Interval::midpoint() const {
    if (is_empty()) return std::numeric_limits<double>::quiet_NaN();
    return 0.5 * m_lower + 0.5 * m_upper;
}

inline Interval operator+(const Interval& a, const Interval& b) {
    if (a.is_empty() || b.is_empty()) return Interval::empty_set();
    return interval_detail::widen(a.lower() + b.lower(), a.upper() + b.upper());
}

inline Interval operator-(const Interval& a, const Interval& b) {
    if (a.is_empty() || b.is_empty()) return Interval::empty_set();
    return interval_detail::widen(a.lower() - b.upper(), a.upper() - b.lower());
}

inline Interval operator*(const Interval& a, const Interval& b) {
    if (a.is_empty() || b.is_empty()) return Interval::empty_set();
    // Fast path: the four plain products. One is NaN only for 0 * inf (the sum is NaN
    // then, or for inf - inf); those cases take the 0 * inf = 0 convention below. The
    // sign of a zero product does not matter: widen maps -0 and +0 alike.
    const double p0 = a.lower() * b.lower(), p1 = a.lower() * b.upper();
    const double p2 = a.upper() * b.lower(), p3 = a.upper() * b.upper();
    if (!std::isnan(p0 + p1 + p2 + p3))
        return interval_detail::widen(std::min(std::min(p0, p1), std::min(p2, p3)),
                                      std::max(std::max(p0, p1), std::max(p2, p3)));
    using interval_detail::mul0;
    const double p[4] = {mul0(a.lower(), b.lower()), mul0(a.lower(), b.upper()),
                         mul0(a.upper(), b.lower()), mul0(a.upper(), b.upper())};
    return interval_detail::widen(std::min({p[0], p[1], p[2], p[3]}),
                                  std::max({p[0], p[1], p[2], p[3]}));
}

// Division; returns entire() if b contains 0 and empty if either operand is empty.
inline Interval operator/(const Interval& a, const Interval& b) {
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
    return interval_detail::widen(lo, hi);
}

inline Interval& Interval::operator+=(const Interval& o) { return *this = *this + o; }
inline Interval& Interval::operator-=(const Interval& o) { return *this = *this - o; }
inline Interval& Interval::operator*=(const Interval& o) { return *this = *this * o; }
inline Interval& Interval::operator/=(const Interval& o) { return *this = *this / o; }

inline Interval operator+(const Interval& a, double b) { return a + Interval(b); }
inline Interval operator+(double a, const Interval& b) { return Interval(a) + b; }
inline Interval operator-(const Interval& a, double b) { return a - Interval(b); }
inline Interval operator-(double a, const Interval& b) { return Interval(a) - b; }
// a * [b, b]: rounding is monotone, so the ends are a.lower() b and a.upper() b (in
// that order for b > 0); b = 0 gives [0, 0] (0 * inf = 0), a NaN b the empty set.
inline Interval operator*(const Interval& a, double b) {
    if (a.is_empty() || std::isnan(b)) return Interval::empty_set();
    if (b == 0.0) return interval_detail::widen(0.0, 0.0);
    if (std::isinf(b)) return a * Interval(b);  // 0 * inf = 0 in the interval product
    return b > 0.0 ? interval_detail::widen(a.lower() * b, a.upper() * b)
                   : interval_detail::widen(a.upper() * b, a.lower() * b);
}
inline Interval operator*(double a, const Interval& b) { return b * a; }
inline Interval operator/(const Interval& a, double b) { return a / Interval(b); }
inline Interval operator/(double a, const Interval& b) { return Interval(a) / b; }

// sqrt of the non-negative part of a: [sqrt(max(lower, 0)), sqrt(upper)] rounded
// outward (lower end clamped at 0); empty if a is empty or upper < 0.
inline Interval sqrt(const Interval& a) {
    if (a.is_empty() || a.upper() < 0.0) return Interval::empty_set();
    // IEEE sqrt is correctly rounded; widen by one ulp and keep the lower end >= 0.
    const double lo = std::max(a.lower(), 0.0);
    return {std::max(0.0, next_down(std::sqrt(lo))), next_up(std::sqrt(a.upper()))};
}

// Smallest interval holding both a and b.
inline Interval hull(const Interval& a, const Interval& b) {
    if (a.is_empty()) return b;
    if (b.is_empty()) return a;
    return {std::min(a.lower(), b.lower()), std::max(a.upper(), b.upper())};
}

// a ∩ b (possibly empty).
inline Interval intersect(const Interval& a, const Interval& b) {
    if (a.is_empty() || b.is_empty()) return Interval::empty_set();
    return {std::max(a.lower(), b.lower()), std::min(a.upper(), b.upper())};
}

}  // namespace caustics::math
