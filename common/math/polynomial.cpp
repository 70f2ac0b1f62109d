// SPDX-License-Identifier: Apache-2.0
// Monomial-basis polynomial arithmetic with l1 coefficient-error tracking.
#include "common/math/polynomial.h"

#include <algorithm>
#include <cmath>

#include "common/math/rounding.h"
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
    const auto st = tensor_strides(n, d);
    const auto oa = remap_offsets(n, a.m_degrees, st);
    for (std::size_t i = 0; i < oa.size(); ++i) r.m_coeffs[oa[i]] = a.m_coeffs[i];
    const auto ob = remap_offsets(n, b.m_degrees, st);
    for (std::size_t i = 0; i < ob.size(); ++i) r.m_coeffs[ob[i]] += sb * b.m_coeffs[i];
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
    const auto oa = remap_offsets(n, a.m_degrees, st);
    const auto ob = remap_offsets(n, b.m_degrees, st);
    std::vector<std::pair<std::size_t, double>> nb;
    nb.reserve(ob.size());
    for (std::size_t j = 0; j < ob.size(); ++j)
        if (b.m_coeffs[j] != 0.0) nb.emplace_back(ob[j], b.m_coeffs[j]);
    std::size_t nnz_a = 0;
    for (std::size_t i = 0; i < oa.size(); ++i) {
        const double ai = a.m_coeffs[i];
        if (ai == 0.0) continue;
        ++nnz_a;
        double* out = r.m_coeffs.data() + oa[i];
        for (const auto& [off, bj] : nb) out[off] += ai * bj;
    }
    // Error (Higham §3.1, dot products of <= m = min(nnz) terms): rounding
    // <= gamma_{m+1} ||a||_1 ||b||_1; propagated ||a|| E_b + ||b|| E_a + E_a E_b;
    // plus one subnormal per product for underflow.
    const double na = l1_norm(a.m_coeffs), nbn = l1_norm(b.m_coeffs);
    const std::size_t m = std::min(nnz_a, nb.size());
    const double rounding = rounding_gamma(m + 1) * na * nbn +
                            static_cast<double>(nnz_a * nb.size()) * k_underflow_unit;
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
