// SPDX-License-Identifier: Apache-2.0
// Floating-point error-bound constants shared by the polynomial and Bernstein code.
#pragma once

#include <cstddef>
#include <limits>

namespace caustics::math {

// Unit roundoff u = 2^-53 of IEEE double (round to nearest).
inline constexpr double k_unit_roundoff = std::numeric_limits<double>::epsilon() / 2;

// A safe upper bound on Higham's gamma_m = m u / (1 - m u) (Higham, "Accuracy and
// Stability of Numerical Algorithms", §3.1): 2 m u >= gamma_m whenever m u <= 1/2. The
// spare factor (about 2) also absorbs the rounding made while evaluating the error
// bounds themselves (sums of non-negative terms, relative error <= gamma_m), so error
// bounds computed as rounding_gamma(m) * S with S a computed non-negative sum of m
// terms stay upper bounds. Valid for m < 2^40, far beyond any degree used here.
constexpr double rounding_gamma(std::size_t m) {
    return 2.0 * static_cast<double>(m + 1) * k_unit_roundoff;
}

// Absolute error of one operation that underflows into the subnormal range: at most
// half the smallest subnormal; we charge one full subnormal per operation.
inline constexpr double k_underflow_unit = std::numeric_limits<double>::denorm_min();

// Inflates a computed non-negative bound that is a sum or product chain of `terms`
// non-negative rounded values, so that it stays >= the exactly computed value.
constexpr double inflate_bound(double bound, std::size_t terms) {
    return bound * (1.0 + rounding_gamma(terms + 2)) + k_underflow_unit;
}

}  // namespace caustics::math
