// SPDX-License-Identifier: Apache-2.0
// Polynomial derivative, affine reparametrisation (Taylor shift) and trimming.
#include <algorithm>
#include <cmath>

#include "common/math/polynomial.h"
#include "common/math/rounding.h"
#include "common/util/check.h"

namespace caustics::math {
namespace {

// Shape of the fibers along `var`: `outer` fibers before it, `inner` interleaved after.
struct FiberShape {
    std::size_t outer = 1;
    std::size_t inner = 1;
};

FiberShape fiber_shape(int num_vars, const Degrees& d, int var) {
    FiberShape f;
    for (int v = 0; v < var; ++v) f.outer *= static_cast<std::size_t>(d[v] + 1);
    for (int v = var + 1; v < num_vars; ++v)
        f.inner *= static_cast<std::size_t>(d[v] + 1);
    return f;
}

}  // namespace

Polynomial Polynomial::derivative(int var) const {
    CAUSTICS_CHECK(var >= 0 && var < m_num_vars);
    const int d = m_degrees[var];
    Degrees nd = m_degrees;
    nd[var] = std::max(d - 1, 0);
    Polynomial r(m_num_vars, nd);
    if (d == 0) return r;
    const FiberShape f = fiber_shape(m_num_vars, m_degrees, var);
    double l1 = 0.0;
    for (std::size_t o = 0; o < f.outer; ++o) {
        for (int k = 1; k <= d; ++k) {
            const double* src = m_coeffs.data() + (o * (d + 1) + k) * f.inner;
            double* dst = r.m_coeffs.data() + (o * d + (k - 1)) * f.inner;
            for (std::size_t i = 0; i < f.inner; ++i) {
                dst[i] = k * src[i];
                l1 += std::fabs(dst[i]);
            }
        }
    }
    // (k c_k)* - k c_k = k (c*_k - c_k) + rounding: l1 error <= d E + u ||p'||_1.
    r.m_error_bound = inflate_bound(
        d * m_error_bound + k_unit_roundoff * inflate_bound(l1, m_coeffs.size()), 4);
    return r;
}

Polynomial Polynomial::affine_substitute(int var, double a, double b) const {
    CAUSTICS_CHECK(var >= 0 && var < m_num_vars);
    const int d = m_degrees[var];
    Polynomial r = *this;
    if (d == 0) return r;
    const FiberShape f = fiber_shape(m_num_vars, m_degrees, var);
    // m = |a| + |b| bounds |a + b x| on [-1, 1]; the substituted coefficients of
    // sum_k |c_k| (|a| + |b| x)^k have l1 norm sum_k |c_k| m^k (the "absolute
    // computation" of Higham's running error analysis).
    const double m = std::fabs(a) + std::fabs(b);
    const double mpow = std::pow(std::max(1.0, m), d) * (1.0 + rounding_gamma(d + 2));
    double abs_sum = 0.0;
    std::vector<double> c(static_cast<std::size_t>(d) + 1);
    for (std::size_t o = 0; o < f.outer; ++o) {
        for (std::size_t i = 0; i < f.inner; ++i) {
            double* base = r.m_coeffs.data() + o * (d + 1) * f.inner + i;
            for (int k = 0; k <= d; ++k) c[k] = base[k * f.inner];
            double acc = 0.0;
            for (int k = d; k >= 0; --k) acc = acc * m + std::fabs(c[k]);
            abs_sum += acc;
            // Taylor shift p(x) -> p(x + a): d passes of synthetic division (Horner).
            for (int j = 0; j < d; ++j)
                for (int k = d - 1; k >= j; --k) c[k] += a * c[k + 1];
            // Scale: coefficient of x^j gets b^j.
            double bp = 1.0;
            for (int k = 0; k <= d; ++k) {
                base[k * f.inner] = c[k] * bp;
                bp *= b;
            }
        }
    }
    // Each output coefficient is a sum over paths of <= 2d rounded ops (shift) and
    // <= d + 1 more (b^j and the scaling): rounding <= gamma_{3d+2} * abs_sum, plus a
    // subnormal per operation for underflow. Propagated: sum_k |dc_k| m^k <= E
    // max(1,m)^d.
    const double ops = static_cast<double>(f.outer * f.inner) * (d + 1) * (d + 2);
    r.m_error_bound =
        inflate_bound(m_error_bound * mpow +
                          rounding_gamma(3 * static_cast<std::size_t>(d) + 2) *
                              inflate_bound(abs_sum, f.outer * f.inner * (d + 1)) +
                          ops * k_underflow_unit,
                      4);
    return r;
}

Polynomial Polynomial::trimmed() const {
    Degrees nd{};
    const auto st = tensor_strides(m_num_vars, m_degrees);
    for (std::size_t i = 0; i < m_coeffs.size(); ++i) {
        if (m_coeffs[i] == 0.0) continue;
        for (int v = 0; v < m_num_vars; ++v) {
            const int e = static_cast<int>((i / st[v]) % (m_degrees[v] + 1));
            nd[v] = std::max(nd[v], e);
        }
    }
    Polynomial r(m_num_vars, nd);
    r.m_error_bound = m_error_bound;
    const auto map = remap_offsets(m_num_vars, nd, st);
    for (std::size_t i = 0; i < map.size(); ++i) r.m_coeffs[i] = m_coeffs[map[i]];
    return r;
}

}  // namespace caustics::math
