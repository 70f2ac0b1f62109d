// SPDX-License-Identifier: Apache-2.0
// Dense multivariate polynomials in the monomial basis with tracked rounding error.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "common/math/coeff_alloc.h"

namespace caustics::math {

namespace detail {
struct PolynomialAccess;  // internal fast paths (poly2.cpp)
}

// Most variables a polynomial may have (s, t plus remainder variables).
inline constexpr int k_max_vars = 6;
// Largest degree per variable (binomial coefficients stay exact doubles up to here).
inline constexpr int k_max_degree = 48;

// Per-variable degrees; entries at index >= num_vars are 0.
using Degrees = std::array<int, k_max_vars>;

// p(x) = sum_I c_I x^I over the tensor-product exponent box I_v in [0, degree(v)].
// Coefficients are stored row-major, LAST variable fastest: the offset of exponent I is
// sum_v I_v * stride(v), stride(n-1) = 1, stride(v) = stride(v+1) * (degree(v+1) + 1).
//
// Rounding is tracked: error_bound() bounds sum_I |c_I - c*_I|, where c* are the
// coefficients exact real arithmetic would produce from the same double inputs
// (constants, set_coefficient values and the a, b of affine_substitute are exact).
// Hence |p(x) - p*(x)| <= error_bound() for every x in [-1, 1]^n (the unit box).
class Polynomial {
public:
    // The zero polynomial in one variable.
    Polynomial() : Polynomial(1) {}
    // The zero polynomial in num_vars variables (all degrees 0).
    explicit Polynomial(int num_vars);
    // The zero polynomial with the given coefficient shape.
    Polynomial(int num_vars, const Degrees& degrees);

    // The constant c in num_vars variables.
    static Polynomial constant(int num_vars, double c);
    // The polynomial x_index in num_vars variables.
    static Polynomial variable(int num_vars, int index);

    int num_vars() const { return m_num_vars; }
    int degree(int var) const;
    const Degrees& degrees() const { return m_degrees; }
    std::size_t num_coefficients() const { return m_coeffs.size(); }
    std::size_t stride(int var) const;
    std::span<const double> coefficients() const { return m_coeffs; }
    // Mutable coefficients; values written are taken as exact (error_bound unchanged).
    std::span<double> coefficients() { return m_coeffs; }
    // Coefficient of x^exponents (num_vars entries); 0 beyond the stored degrees.
    double coefficient(std::span<const int> exponents) const;
    // Sets the coefficient of x^exponents, which must lie within the stored degrees.
    void set_coefficient(std::span<const int> exponents, double value);
    // Bound on the l1 norm of the coefficient rounding error (see the class comment).
    double error_bound() const { return m_error_bound; }
    // Adds e >= 0 to error_bound() (for coefficients computed by the caller).
    void add_error_bound(double e);

    // p(x) by nested Horner; x has num_vars entries.
    double evaluate(std::span<const double> x) const;
    // The same in long double (a test oracle for double results).
    long double evaluate(std::span<const long double> x) const;

    // d p / d x_var (monomial rule k c_k x^(k-1)); degree(var) drops by one (min 0).
    Polynomial derivative(int var) const;
    // q(x) = p(x with x_var replaced by a + b x_var). For 0 <= a, a + b <= 1 this is
    // the exact reparametrisation of p on the sub-box x_var in [a, a+b] to [0, 1].
    // Computed by a Taylor shift (repeated synthetic division) then scaling by b^j.
    Polynomial affine_substitute(int var, double a, double b) const;
    // The same polynomial with trailing all-zero exponent slices removed.
    Polynomial trimmed() const;

    Polynomial operator-() const;
    Polynomial& operator+=(const Polynomial& o);
    Polynomial& operator-=(const Polynomial& o);
    Polynomial& operator*=(const Polynomial& o);
    Polynomial& operator*=(double c);
    Polynomial& operator+=(double c);
    Polynomial& operator-=(double c) { return *this += -c; }

private:
    friend Polynomial operator+(const Polynomial& a, const Polynomial& b);
    friend Polynomial operator-(const Polynomial& a, const Polynomial& b);
    friend Polynomial operator*(const Polynomial& a, const Polynomial& b);
    friend Polynomial add_scaled(const Polynomial& a, const Polynomial& b, double sb);
    friend struct detail::PolynomialAccess;

    std::size_t offset(std::span<const int> exponents) const;

    int m_num_vars = 1;
    Degrees m_degrees{};
    std::vector<double, detail::CoeffAllocator<double>> m_coeffs;
    double m_error_bound = 0.0;
};

// a + b and a - b: degrees are the per-variable max; num_vars must match (CHECK).
Polynomial operator+(const Polynomial& a, const Polynomial& b);
Polynomial operator-(const Polynomial& a, const Polynomial& b);
// a * b: degrees add (CHECK <= k_max_degree); zero coefficients are skipped.
Polynomial operator*(const Polynomial& a, const Polynomial& b);
Polynomial operator*(const Polynomial& a, double c);
Polynomial operator*(double c, const Polynomial& a);
Polynomial operator+(const Polynomial& a, double c);
Polynomial operator+(double c, const Polynomial& a);
Polynomial operator-(const Polynomial& a, double c);
Polynomial operator-(double c, const Polynomial& a);

// Number of coefficients of a tensor shape: prod_v (degrees[v] + 1).
std::size_t tensor_size(int num_vars, const Degrees& degrees);
// Row-major strides (last variable fastest) of a tensor shape.
std::array<std::size_t, k_max_vars> tensor_strides(int num_vars, const Degrees& degrees);
// For every linear index of shape `src`, the offset of the same exponent in a tensor
// with strides `dst_strides` (src must fit in the destination shape).
std::vector<std::size_t> remap_offsets(
    int num_vars, const Degrees& src,
    const std::array<std::size_t, k_max_vars>& dst_strides);

}  // namespace caustics::math
