// SPDX-License-Identifier: Apache-2.0
// Upward rounding for table bounds: double -> float narrowing and double sums.
#pragma once

#include <cfloat>
#include <cmath>
#include <limits>

namespace caustics::table {

// Returns the smallest float >= d (d itself when it is a float). Finite doubles above
// FLT_MAX and +inf give +inf; finite doubles below -FLT_MAX give -FLT_MAX; -inf and NaN
// stay as they are. A stored bound is never lower than the double it came from (pbrt
// NextFloatUp habit).
inline float round_up_to_float(double d) {
    if (std::isnan(d))
        return std::numeric_limits<float>::quiet_NaN();
    if (d > static_cast<double>(FLT_MAX))
        return std::numeric_limits<float>::infinity();
    if (d < -static_cast<double>(FLT_MAX))
        return std::isinf(d) ? -std::numeric_limits<float>::infinity() : -FLT_MAX;
    // In range: the cast rounds to nearest (one of the two neighbours of d), then step
    // up once if that neighbour lies below d.
    auto f = static_cast<float>(d);
    if (static_cast<double>(f) < d)
        f = std::nextafter(f, std::numeric_limits<float>::infinity());
    return f;
}

// Returns a double >= the exact real sum a + b (a, b >= 0 or +inf; never NaN): the
// round-to-nearest sum, stepped up one ulp when TwoSum (Knuth) shows it fell below.
inline double add_round_up(double a, double b) {
    double s = a + b;
    if (!std::isfinite(s))
        return s;
    // TwoSum: a + b == s + e exactly.
    double bb = s - a;
    double e = (a - (s - bb)) + (b - bb);
    if (e > 0)
        s = std::nextafter(s, std::numeric_limits<double>::infinity());
    return s;
}

} // namespace caustics::table
