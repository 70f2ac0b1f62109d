// SPDX-License-Identifier: Apache-2.0
// Monomial -> Bernstein conversion, de Casteljau, subdivision and degree elevation.
#include "common/math/bernstein.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "common/math/rounding.h"
#include "common/util/check.h"

namespace caustics::math {
namespace {

using Table = std::array<std::array<double, k_max_degree + 1>, k_max_degree + 1>;

// Pascal's triangle; every entry (<= C(48,24) ~ 3.2e13 < 2^53) is exact.
constexpr Table make_binomials() {
    Table t{};
    for (int n = 0; n <= k_max_degree; ++n) {
        t[n][0] = 1.0;
        for (int k = 1; k <= n; ++k)
            t[n][k] = t[n - 1][k - 1] + (k < n ? t[n - 1][k] : 0.0);
    }
    return t;
}
constexpr Table k_binomials = make_binomials();

// Fibers along `var` of a row-major tensor: [outer][len][inner].
struct Fibers {
    std::size_t outer = 1;
    std::size_t inner = 1;
};

Fibers fibers(int num_vars, const Degrees& d, int var) {
    Fibers f;
    for (int v = 0; v < var; ++v) f.outer *= static_cast<std::size_t>(d[v] + 1);
    for (int v = var + 1; v < num_vars; ++v)
        f.inner *= static_cast<std::size_t>(d[v] + 1);
    return f;
}

double max_abs(std::span<const double> c) {
    double m = 0.0;
    for (double v : c) m = std::max(m, std::fabs(v));
    return m;
}

}  // namespace

double binomial(int n, int k) {
    CAUSTICS_CHECK(n >= 0 && n <= k_max_degree);
    return (k < 0 || k > n) ? 0.0 : k_binomials[n][k];
}

BernsteinPoly::BernsteinPoly(int num_vars, const Degrees& degrees)
    : m_num_vars(num_vars) {
    CAUSTICS_CHECK(num_vars >= 1 && num_vars <= k_max_vars);
    for (int v = 0; v < num_vars; ++v) {
        CAUSTICS_CHECK(degrees[v] >= 0 && degrees[v] <= k_max_degree);
        m_degrees[v] = degrees[v];
    }
    m_coeffs.assign(tensor_size(num_vars, m_degrees), 0.0);
}

int BernsteinPoly::degree(int var) const {
    CAUSTICS_CHECK(var >= 0 && var < m_num_vars);
    return m_degrees[var];
}

double BernsteinPoly::coefficient(std::span<const int> index) const {
    CAUSTICS_CHECK(static_cast<int>(index.size()) == m_num_vars);
    const auto st = tensor_strides(m_num_vars, m_degrees);
    std::size_t off = 0;
    for (int v = 0; v < m_num_vars; ++v) {
        CAUSTICS_CHECK(index[v] >= 0 && index[v] <= m_degrees[v]);
        off += static_cast<std::size_t>(index[v]) * st[v];
    }
    return m_coeffs[off];
}

void BernsteinPoly::add_error_bound(double e) {
    CAUSTICS_CHECK(e >= 0.0);
    m_error_bound = inflate_bound(m_error_bound + e, 2);
}

double BernsteinPoly::evaluate(std::span<const double> x) const {
    CAUSTICS_CHECK(static_cast<int>(x.size()) == m_num_vars);
    std::vector<double> c(m_coeffs.begin(), m_coeffs.end());
    std::size_t blocks = c.size();
    // Reduce the last remaining axis: each contiguous block collapses to one value.
    for (int v = m_num_vars - 1; v >= 0; --v) {
        const int n = m_degrees[v];
        const double t = x[v], s = 1.0 - t;
        blocks /= static_cast<std::size_t>(n + 1);
        for (std::size_t bl = 0; bl < blocks; ++bl) {
            double* p = c.data() + bl * (n + 1);
            for (int r = 1; r <= n; ++r)
                for (int i = 0; i <= n - r; ++i) p[i] = s * p[i] + t * p[i + 1];
            c[bl] = p[0];
        }
    }
    return c[0];
}

std::pair<BernsteinPoly, BernsteinPoly> BernsteinPoly::subdivide(int var,
                                                                 double t) const {
    CAUSTICS_CHECK(var >= 0 && var < m_num_vars);
    CAUSTICS_CHECK(t >= 0.0 && t <= 1.0);
    BernsteinPoly left(m_num_vars, m_degrees), right(m_num_vars, m_degrees);
    const int n = m_degrees[var];
    const Fibers f = fibers(m_num_vars, m_degrees, var);
    const double s = 1.0 - t;
    std::vector<double> c(static_cast<std::size_t>(n) + 1);
    for (std::size_t o = 0; o < f.outer; ++o) {
        for (std::size_t j = 0; j < f.inner; ++j) {
            const std::size_t base = o * (n + 1) * f.inner + j;
            for (int k = 0; k <= n; ++k) c[k] = m_coeffs[base + k * f.inner];
            left.m_coeffs[base] = c[0];
            right.m_coeffs[base + n * f.inner] = c[n];
            for (int r = 1; r <= n; ++r) {
                for (int i = 0; i <= n - r; ++i) c[i] = s * c[i] + t * c[i + 1];
                left.m_coeffs[base + r * f.inner] = c[0];
                right.m_coeffs[base + (n - r) * f.inner] = c[n - r];
            }
        }
    }
    // Each de Casteljau step c' = fl(fl(1-t) x + t y) errs by <= 3u max(|x|,|y|) and
    // passes input errors on with weights summing to <= 1 + 3u; over n levels, with all
    // intermediates bounded by M (1 + gamma) (convex combinations), M = max |b|:
    //   e' <= e (1 + gamma_{3n}) + gamma_{3n} M + n subnormals (underflow).
    const auto sn = static_cast<std::size_t>(n);
    const double e = inflate_bound(m_error_bound * (1.0 + rounding_gamma(3 * sn)) +
                                       rounding_gamma(3 * sn) * max_abs(m_coeffs) +
                                       (n + 1) * 2 * k_underflow_unit,
                                   4);
    left.m_error_bound = e;
    right.m_error_bound = e;
    return {std::move(left), std::move(right)};
}

BernsteinPoly BernsteinPoly::elevate(const Degrees& degrees) const {
    Degrees shape = m_degrees;
    std::vector<double> cur(m_coeffs.begin(), m_coeffs.end()), next;
    double e = m_error_bound;
    for (int v = 0; v < m_num_vars; ++v) {
        const int d = shape[v], n = degrees[v];
        CAUSTICS_CHECK(n >= d && n <= k_max_degree);
        if (n == d) continue;
        const Fibers f = fibers(m_num_vars, shape, v);
        next.assign(f.outer * (n + 1) * f.inner, 0.0);
        for (std::size_t o = 0; o < f.outer; ++o) {
            const double* src = cur.data() + o * (d + 1) * f.inner;
            double* dst = next.data() + o * (n + 1) * f.inner;
            for (int i = 0; i <= n; ++i) {
                for (int k = std::max(0, i - (n - d)); k <= std::min(i, d); ++k) {
                    const double wk =
                        k_binomials[d][k] * k_binomials[n - d][i - k] / k_binomials[n][i];
                    for (std::size_t j = 0; j < f.inner; ++j)
                        dst[i * f.inner + j] += wk * src[k * f.inner + j];
                }
            }
        }
        // Convex weights (relative error <= 2u each), sums of <= d + 1 terms:
        //   e' <= e (1 + gamma_3) + gamma_{d+4} M + subnormals, M = max |b|.
        const auto sd = static_cast<std::size_t>(d);
        e = inflate_bound(e * (1.0 + rounding_gamma(3)) +
                              rounding_gamma(sd + 4) * max_abs(cur) +
                              (d + 1) * 2 * k_underflow_unit,
                          4);
        cur.swap(next);
        shape[v] = n;
    }
    BernsteinPoly r(m_num_vars, shape);
    r.m_coeffs.assign(cur.begin(), cur.end());
    r.m_error_bound = e;
    return r;
}

Interval BernsteinPoly::coefficient_range() const {
    double lo = m_coeffs[0], hi = m_coeffs[0];
    for (double v : m_coeffs) {
        if (!std::isfinite(v)) return Interval::entire();
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    if (!std::isfinite(m_error_bound)) return Interval::entire();
    return Interval(lo, hi) + Interval(-m_error_bound, m_error_bound);
}

}  // namespace caustics::math
