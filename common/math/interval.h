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

Interval operator+(const Interval& a, const Interval& b);
Interval operator-(const Interval& a, const Interval& b);
Interval operator*(const Interval& a, const Interval& b);
// Division; returns entire() if b contains 0 and empty if either operand is empty.
Interval operator/(const Interval& a, const Interval& b);
Interval operator+(const Interval& a, double b);
Interval operator+(double a, const Interval& b);
Interval operator-(const Interval& a, double b);
Interval operator-(double a, const Interval& b);
Interval operator*(const Interval& a, double b);
Interval operator*(double a, const Interval& b);
Interval operator/(const Interval& a, double b);
Interval operator/(double a, const Interval& b);

// sqrt of the non-negative part of a: [sqrt(max(lower, 0)), sqrt(upper)] rounded
// outward (lower end clamped at 0); empty if a is empty or upper < 0.
Interval sqrt(const Interval& a);
// Smallest interval holding both a and b.
Interval hull(const Interval& a, const Interval& b);
// a ∩ b (possibly empty).
Interval intersect(const Interval& a, const Interval& b);

}  // namespace caustics::math
