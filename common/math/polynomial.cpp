// SPDX-License-Identifier: Apache-2.0
// Monomial-basis polynomial arithmetic with l1 coefficient-error tracking.
#include "common/math/polynomial.h"

#include <algorithm>
#include <cmath>

#include "common/math/rounding.h"
#include "common/math/simd.h"
#include "common/math/tensor_rows.h"
#include "common/util/check.h"

namespace caustics::math {
namespace {

double l1_norm(std::span<const double> c) {
    double s = 0.0;
    for (double v : c) s += std::fabs(v);
    return inflate_bound(s, c.size());
}

// Nested Horner over the row-major tensor: x_var is the outermost remaining variable.
template <typename T>
T horner(const double* c, const Degrees& deg,
         const std::array<std::size_t, k_max_vars>& st, int n, int var, const T* x) {
    if (var == n - 1) {
        T r = 0;
        for (int k = deg[var]; k >= 0; --k) r = r * x[var] + static_cast<T>(c[k]);
        return r;
    }
    T r = 0;
    for (int k = deg[var]; k >= 0; --k)
        r = r * x[var] + horner(c + k * st[var], deg, st, n, var + 1, x);
    return r;
}

}  // namespace

std::size_t tensor_size(int num_vars, const Degrees& degrees) {
    std::size_t n = 1;
    for (int v = 0; v < num_vars; ++v) n *= static_cast<std::size_t>(degrees[v] + 1);
    return n;
}

std::array<std::size_t, k_max_vars> tensor_strides(int num_vars, const Degrees& degrees) {
    std::array<std::size_t, k_max_vars> st{};
    std::size_t s = 1;
    for (int v = num_vars - 1; v >= 0; --v) {
        st[v] = s;
        s *= static_cast<std::size_t>(degrees[v] + 1);
    }
    return st;
}

std::vector<std::size_t> remap_offsets(int num_vars, const Degrees& src,
                                       const std::array<std::size_t, k_max_vars>& dst) {
    std::vector<std::size_t> out(tensor_size(num_vars, src));
    std::array<int, k_max_vars> idx{};
    std::size_t off = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
        out[i] = off;
        // Odometer increment, last variable fastest.
        for (int v = num_vars - 1; v >= 0; --v) {
            if (idx[v] < src[v]) {
                ++idx[v];
                off += dst[v];
                break;
            }
            off -= static_cast<std::size_t>(idx[v]) * dst[v];
            idx[v] = 0;
        }
    }
    return out;
}

Polynomial::Polynomial(int num_vars) : Polynomial(num_vars, Degrees{}) {}

Polynomial::Polynomial(int num_vars, const Degrees& degrees)
    : m_num_vars(num_vars), m_degrees{} {
    CAUSTICS_CHECK(num_vars >= 1 && num_vars <= k_max_vars);
    for (int v = 0; v < num_vars; ++v) {
        CAUSTICS_CHECK(degrees[v] >= 0 && degrees[v] <= k_max_degree);
        m_degrees[v] = degrees[v];
    }
    m_coeffs.assign(tensor_size(num_vars, m_degrees), 0.0);
}

Polynomial Polynomial::constant(int num_vars, double c) {
    Polynomial p(num_vars);
    p.m_coeffs[0] = c;
    return p;
}

Polynomial Polynomial::variable(int num_vars, int index) {
    CAUSTICS_CHECK(index >= 0 && index < num_vars);
    Degrees d{};
    d[index] = 1;
    Polynomial p(num_vars, d);
    p.m_coeffs[p.stride(index)] = 1.0;
    return p;
}

int Polynomial::degree(int var) const {
    CAUSTICS_CHECK(var >= 0 && var < m_num_vars);
    return m_degrees[var];
}

std::size_t Polynomial::stride(int var) const {
    CAUSTICS_CHECK(var >= 0 && var < m_num_vars);
    return tensor_strides(m_num_vars, m_degrees)[var];
}

std::size_t Polynomial::offset(std::span<const int> e) const {
    const auto st = tensor_strides(m_num_vars, m_degrees);
    std::size_t off = 0;
    for (int v = 0; v < m_num_vars; ++v) off += static_cast<std::size_t>(e[v]) * st[v];
    return off;
}

double Polynomial::coefficient(std::span<const int> e) const {
    CAUSTICS_CHECK(static_cast<int>(e.size()) == m_num_vars);
    for (int v = 0; v < m_num_vars; ++v)
        if (e[v] < 0 || e[v] > m_degrees[v]) return 0.0;
    return m_coeffs[offset(e)];
}

void Polynomial::set_coefficient(std::span<const int> e, double value) {
    CAUSTICS_CHECK(static_cast<int>(e.size()) == m_num_vars);
    for (int v = 0; v < m_num_vars; ++v)
        CAUSTICS_CHECK(e[v] >= 0 && e[v] <= m_degrees[v]);
    m_coeffs[offset(e)] = value;
}

void Polynomial::add_error_bound(double e) {
    CAUSTICS_CHECK(e >= 0.0);
    m_error_bound = inflate_bound(m_error_bound + e, 2);
}

double Polynomial::evaluate(std::span<const double> x) const {
    CAUSTICS_CHECK(static_cast<int>(x.size()) == m_num_vars);
    const auto st = tensor_strides(m_num_vars, m_degrees);
    return horner(m_coeffs.data(), m_degrees, st, m_num_vars, 0, x.data());
}

long double Polynomial::evaluate(std::span<const long double> x) const {
    CAUSTICS_CHECK(static_cast<int>(x.size()) == m_num_vars);
    const auto st = tensor_strides(m_num_vars, m_degrees);
    return horner(m_coeffs.data(), m_degrees, st, m_num_vars, 0, x.data());
}

// Computes a + sb * b (sb = +1 or -1, so the scaling is exact).
Polynomial add_scaled(const Polynomial& a, const Polynomial& b, double sb) {
    CAUSTICS_CHECK(a.m_num_vars == b.m_num_vars);
    const int n = a.m_num_vars;
    Degrees d{};
    for (int v = 0; v < n; ++v) d[v] = std::max(a.m_degrees[v], b.m_degrees[v]);
    Polynomial r(n, d);
    double* out = r.m_coeffs.data();
    const double* ac = a.m_coeffs.data();
    const double* bc = b.m_coeffs.data();
    if (a.m_degrees == d && b.m_degrees == d) {
        for (std::size_t i = 0; i < r.m_coeffs.size(); ++i) out[i] = ac[i] + sb * bc[i];
    } else {
        // Same operations as the same-shape loop: r = a, then r += sb * b, per row.
        const auto st = tensor_strides(n, d);
        detail::for_each_row(n, a.m_degrees, st, [&](std::size_t src, std::size_t dst,
                                                     std::size_t len) {
            std::copy(ac + src, ac + src + len, out + dst);
        });
        detail::for_each_row(n, b.m_degrees, st, [&](std::size_t src, std::size_t dst,
                                                     std::size_t len) {
            for (std::size_t t = 0; t < len; ++t) out[dst + t] += sb * bc[src + t];
        });
    }
    // Each sum rounds by <= u |result|: l1 error <= E_a + E_b + u ||r||_1.
    r.m_error_bound = inflate_bound(
        a.m_error_bound + b.m_error_bound + k_unit_roundoff * l1_norm(r.m_coeffs), 4);
    return r;
}

Polynomial operator+(const Polynomial& a, const Polynomial& b) {
    return add_scaled(a, b, 1.0);
}
Polynomial operator-(const Polynomial& a, const Polynomial& b) {
    return add_scaled(a, b, -1.0);
}

Polynomial operator*(const Polynomial& a, const Polynomial& b) {
    CAUSTICS_CHECK(a.m_num_vars == b.m_num_vars);
    const int n = a.m_num_vars;
    Degrees d{};
    for (int v = 0; v < n; ++v) d[v] = a.m_degrees[v] + b.m_degrees[v];
    Polynomial r(n, d);
    const auto st = tensor_strides(n, d);
    // Offsets are linear in the exponent, so off(I + J) = off(I) + off(J) in r's strides.
    // r_K accumulates a_I b_J over the non-zero a_I in a's order; for a fixed I, J -> K
    // is injective, so the order over J does not matter. Zero b_J may be included for a
    // finite a_I: the product is +-0 and an accumulator starting at +0 never becomes
    // -0 in round-to-nearest, so adding +-0 leaves it unchanged (as skipping would).
    const double* bc = b.m_coeffs.data();
    std::size_t nnz_b = 0;
    for (double v : b.m_coeffs) nnz_b += v != 0.0;
    detail::SmallVector<std::size_t, 64> brow;  // offset in r of each row of b
    detail::for_each_row(n, b.m_degrees, st,
                         [&](std::size_t, std::size_t dst, std::size_t) { brow.push(dst); });
    const std::size_t blen = static_cast<std::size_t>(b.m_degrees[n - 1]) + 1;
    std::size_t nnz_a = 0;
    double* rc = r.m_coeffs.data();
    const double* ac = a.m_coeffs.data();
    detail::for_each_row(n, a.m_degrees, st, [&](std::size_t src, std::size_t dst,
                                                 std::size_t len) {
        for (std::size_t t = 0; t < len; ++t) {
            const double ai = ac[src + t];
            if (ai == 0.0) continue;
            ++nnz_a;
            double* out = rc + dst + t;
            const bool finite = std::isfinite(ai);
            const detail::Vec2 av = detail::splat2(ai);
            for (std::size_t j = 0; j < brow.size(); ++j) {
                double* o = out + brow[j];
                const double* bs = bc + j * blen;
                if (finite) {
                    std::size_t u = 0;
                    for (; u + 2 <= blen; u += 2)
                        detail::store2(o + u, detail::load2(o + u) + av * detail::load2(bs + u));
                    if (u < blen) o[u] += ai * bs[u];
                } else {
                    for (std::size_t u = 0; u < blen; ++u)
                        if (bs[u] != 0.0) o[u] += ai * bs[u];
                }
            }
        }
    });
    // Error (Higham §3.1, dot products of <= m = min(nnz) terms): rounding
    // <= gamma_{m+1} ||a||_1 ||b||_1; propagated ||a|| E_b + ||b|| E_a + E_a E_b;
    // plus one subnormal per product for underflow.
    const double na = l1_norm(a.m_coeffs), nbn = l1_norm(b.m_coeffs);
    const std::size_t m = std::min(nnz_a, nnz_b);
    const double rounding = rounding_gamma(m + 1) * na * nbn +
                            static_cast<double>(nnz_a * nnz_b) * k_underflow_unit;
    const double propagated =
        na * b.m_error_bound + nbn * a.m_error_bound + a.m_error_bound * b.m_error_bound;
    r.m_error_bound = inflate_bound(rounding + propagated, 6);
    return r;
}

Polynomial& Polynomial::operator+=(const Polynomial& o) { return *this = *this + o; }
Polynomial& Polynomial::operator-=(const Polynomial& o) { return *this = *this - o; }
Polynomial& Polynomial::operator*=(const Polynomial& o) { return *this = *this * o; }

Polynomial& Polynomial::operator*=(double c) {
    for (double& v : m_coeffs) v *= c;
    // |c| E plus u per product (relative) and a subnormal per product (underflow).
    m_error_bound =
        inflate_bound(std::fabs(c) * m_error_bound + k_unit_roundoff * l1_norm(m_coeffs) +
                          static_cast<double>(m_coeffs.size()) * k_underflow_unit,
                      4);
    return *this;
}

Polynomial& Polynomial::operator+=(double c) {
    m_coeffs[0] += c;
    m_error_bound =
        inflate_bound(m_error_bound + k_unit_roundoff * std::fabs(m_coeffs[0]), 2);
    return *this;
}

Polynomial Polynomial::operator-() const {
    Polynomial r = *this;
    for (double& v : r.m_coeffs) v = -v;
    return r;
}

Polynomial operator*(const Polynomial& a, double c) { return Polynomial(a) *= c; }
Polynomial operator*(double c, const Polynomial& a) { return Polynomial(a) *= c; }
Polynomial operator+(const Polynomial& a, double c) { return Polynomial(a) += c; }
Polynomial operator+(double c, const Polynomial& a) { return Polynomial(a) += c; }
Polynomial operator-(const Polynomial& a, double c) { return Polynomial(a) += -c; }
Polynomial operator-(double c, const Polynomial& a) { return (-a) += c; }

}  // namespace caustics::math
