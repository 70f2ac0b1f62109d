// SPDX-License-Identifier: Apache-2.0
// Tensor-product Bernstein form on the unit box with a rigorous coefficient error bound.
#pragma once

#include <span>
#include <utility>
#include <vector>

#include "common/math/interval.h"
#include "common/math/polynomial.h"

namespace caustics::math {

// f(x) = sum_I b_I prod_v B_{I_v, n_v}(x_v), B_{i,n}(x) = C(n,i) x^i (1-x)^(n-i), on
// [0,1]^num_vars; coefficients row-major, last variable fastest (as Polynomial).
//
// error_bound() = e bounds max_I |b_I - b*_I|, where b* are the exact Bernstein
// coefficients of the exact polynomial the coefficients approximate (for to_bernstein:
// the exact counterpart p* of the source Polynomial, see Polynomial::error_bound()).
// With the enclosure property min_I b*_I <= f* <= max_I b*_I on the box (§5.2),
// coefficient_range() = [min b - e, max b + e] (rounded outward) encloses f* there.
class BernsteinPoly {
public:
    // The zero polynomial with the given shape.
    BernsteinPoly(int num_vars, const Degrees& degrees);

    int num_vars() const { return m_num_vars; }
    int degree(int var) const;
    const Degrees& degrees() const { return m_degrees; }
    std::span<const double> coefficients() const { return m_coeffs; }
    // Mutable coefficients; values written are taken as exact (error_bound unchanged).
    std::span<double> coefficients() { return m_coeffs; }
    // b_I for a multi-index with num_vars entries (CHECK within the degrees).
    double coefficient(std::span<const int> index) const;
    double error_bound() const { return m_error_bound; }
    // Adds e >= 0 to error_bound().
    void add_error_bound(double e);

    // f(x) by tensor de Casteljau; x in [0,1]^num_vars (num_vars entries).
    double evaluate(std::span<const double> x) const;
    // The two pieces of f on x_var in [0, t] and [t, 1], each re-expressed on [0, 1]
    // (de Casteljau at t, §5.4). t must lie in [0, 1].
    std::pair<BernsteinPoly, BernsteinPoly> subdivide(int var, double t = 0.5) const;
    // The same polynomial at degrees >= degrees() per variable (CHECK); coefficients
    // b'_i = sum_k C(d,k) C(n-d,i-k) / C(n,i) b_k along each axis.
    BernsteinPoly elevate(const Degrees& degrees) const;
    // [min b_I - e, max b_I + e] rounded outward; encloses f* on the unit box.
    // entire() if a coefficient is not finite.
    Interval coefficient_range() const;

private:
    int m_num_vars = 1;
    Degrees m_degrees{};
    std::vector<double, detail::CoeffAllocator<double>> m_coeffs;
    double m_error_bound = 0.0;
};

// Bernstein form of p on [0,1]^n at p's own degrees.
BernsteinPoly to_bernstein(const Polynomial& p);
// Bernstein form of p at degrees >= p.degree(v) per variable (CHECK), i.e. with
// implicit degree elevation: 1-D b_i = sum_{k <= min(i, d)} C(i,k) / C(n,k) a_k applied
// along each axis (§5.2). Only the k <= min(i, d) entries are ever formed (§11.9).
BernsteinPoly to_bernstein(const Polynomial& p, const Degrees& degrees);

// C(n, k) as an exact double for 0 <= k <= n <= k_max_degree (0 for k outside [0, n]).
double binomial(int n, int k);

}  // namespace caustics::math
