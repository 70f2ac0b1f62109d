// SPDX-License-Identifier: Apache-2.0
// Internal: fixed-capacity two-variable polynomials on the stack for the hot paths of the
// bounder (the reflection chain and its Jacobian). Every operation performs exactly the
// floating-point operations of the corresponding Polynomial operation, in the same order,
// and computes the same rounding-error bound with the same formula (polynomial.cpp,
// polynomial_transform.cpp), so results are bit-identical to the generic code; only the
// heap traffic and the shape bookkeeping are gone. Layout as Polynomial: row-major,
// the second variable (t) fastest.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <cstddef>
#include <cstring>

#include "common/math/bernstein.h"
#include "common/math/polynomial.h"
#include "common/math/rounding.h"
#include "common/math/simd.h"
#include "common/util/check.h"

namespace caustics::math {

namespace detail {

// Largest degree per variable held by a P2 (the irradiance numerator / denominator of
// the reflection chain reach (12, 12)).
inline constexpr int k_p2_max_degree = 12;
inline constexpr int k_p2_capacity = (k_p2_max_degree + 1) * (k_p2_max_degree + 1);

struct P2 {
    int ds = 0, dt = 0;  // degrees in s (variable 0) and t (variable 1)
    double err = 0.0;    // as Polynomial::error_bound()
    // p2_l1(c, size()) once computed (< 0: not yet); the same value as recomputing it.
    mutable double l1 = -1.0;
    alignas(16) double c[k_p2_capacity + 2];  // + slack for padded two-lane updates
    int size() const { return (ds + 1) * (dt + 1); }

    P2() = default;
    // Copies only the coefficients in use.
    P2(const P2& o) : ds(o.ds), dt(o.dt), err(o.err), l1(o.l1) {
        std::memcpy(c, o.c, sizeof(double) * static_cast<std::size_t>(o.size()));
    }
    P2& operator=(const P2& o) {
        ds = o.ds;
        dt = o.dt;
        err = o.err;
        l1 = o.l1;
        std::memmove(c, o.c, sizeof(double) * static_cast<std::size_t>(o.size()));
        return *this;
    }
};

// Sets the shape and zero-fills the coefficients.
inline void p2_zero(P2& r, int ds, int dt) {
    CAUSTICS_CHECK(ds >= 0 && dt >= 0 && ds <= k_p2_max_degree && dt <= k_p2_max_degree);
    r.ds = ds;
    r.dt = dt;
    r.err = 0.0;
    r.l1 = -1.0;
    std::memset(r.c, 0, sizeof(double) * static_cast<std::size_t>(r.size()));
}

// l1_norm of polynomial.cpp.
inline double p2_l1(const double* c, int n) {
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += std::fabs(c[i]);
    return inflate_bound(s, static_cast<std::size_t>(n));
}
inline double p2_l1(const P2& p) {
    if (p.l1 < 0.0) p.l1 = p2_l1(p.c, p.size());
    return p.l1;
}

// add_scaled(a, b, sb) of polynomial.cpp (sb = +-1).
inline P2 p2_add_scaled(const P2& a, const P2& b, double sb) {
    P2 r;
    const int ds = std::max(a.ds, b.ds), dt = std::max(a.dt, b.dt);
    r.ds = ds;
    r.dt = dt;
    const int n = r.size();
    if (a.ds == ds && a.dt == dt && b.ds == ds && b.dt == dt) {
        for (int i = 0; i < n; ++i) r.c[i] = a.c[i] + sb * b.c[i];
    } else {
        std::memset(r.c, 0, sizeof(double) * static_cast<std::size_t>(n));
        const int w = dt + 1;
        for (int i = 0; i <= a.ds; ++i)
            for (int j = 0; j <= a.dt; ++j) r.c[i * w + j] = a.c[i * (a.dt + 1) + j];
        for (int i = 0; i <= b.ds; ++i)
            for (int j = 0; j <= b.dt; ++j) r.c[i * w + j] += sb * b.c[i * (b.dt + 1) + j];
    }
    r.l1 = p2_l1(r.c, n);
    r.err = inflate_bound(a.err + b.err + k_unit_roundoff * r.l1, 4);
    return r;
}
inline P2 operator+(const P2& a, const P2& b) { return p2_add_scaled(a, b, 1.0); }
inline P2 operator-(const P2& a, const P2& b) { return p2_add_scaled(a, b, -1.0); }

// operator*(Polynomial, Polynomial): r_K accumulates a_I b_J over the non-zero a_I in
// a's storage order (a fixed I reaches each K at most once), as the generic code.
inline P2 operator*(const P2& a, const P2& b) {
    P2 r;
    p2_zero(r, a.ds + b.ds, a.dt + b.dt);
    const int nb_c = b.size();
    std::size_t nnz_b = 0;
    for (int i = 0; i < nb_c; ++i) nnz_b += b.c[i] != 0.0;
    std::size_t nnz_a = 0;
    const int w = r.dt + 1, aw = a.dt + 1, bw = b.dt + 1;
    // As the generic code: for each non-zero a_I in storage order, r_{I+J} += a_I b_J
    // over b's rows. Trailing zeros of each b row are skipped (the polynomials of the
    // bounder have triangular supports): for a finite a_I they would add a_I * 0 = +-0
    // to an accumulator that started at +0, hence is never -0 in round-to-nearest, and
    // so is left unchanged. For a non-finite a_I the zero b_J are skipped anyway.
    int bext[k_p2_max_degree + 1];  // used length of each b row
    for (int bi = 0; bi <= b.ds; ++bi) {
        int e = bw;
        while (e > 0 && b.c[bi * bw + e - 1] == 0.0) --e;
        bext[bi] = e;
    }
    for (int i = 0; i <= a.ds; ++i) {
        for (int j = 0; j <= a.dt; ++j) {
            const double ai = a.c[i * aw + j];
            if (ai == 0.0) continue;
            ++nnz_a;
            double* out = r.c + i * w + j;
            if (std::isfinite(ai)) {
                const Vec2 av = splat2(ai);
                for (int bi = 0; bi <= b.ds; ++bi) {
                    double* o = out + bi * w;
                    const double* bs = b.c + bi * bw;
                    const int e = bext[bi];
                    int u = 0;
                    for (; u + 2 <= e; u += 2) store2(o + u, load2(o + u) + av * load2(bs + u));
                    if (u < e) o[u] += ai * bs[u];
                }
            } else {
                for (int bi = 0; bi <= b.ds; ++bi) {
                    double* o = out + bi * w;
                    const double* bs = b.c + bi * bw;
                    for (int u = 0; u < bw; ++u)
                        if (bs[u] != 0.0) o[u] += ai * bs[u];
                }
            }
        }
    }
    const double na = p2_l1(a), nbn = p2_l1(b);
    const std::size_t m = std::min(nnz_a, nnz_b);
    const double rounding = rounding_gamma(m + 1) * na * nbn +
                            static_cast<double>(nnz_a * nnz_b) * k_underflow_unit;
    const double propagated = na * b.err + nbn * a.err + a.err * b.err;
    r.err = inflate_bound(rounding + propagated, 6);
    return r;
}

// Polynomial::operator*=(double).
inline P2 operator*(const P2& a, double c) {
    P2 r;
    r.ds = a.ds;
    r.dt = a.dt;
    const int n = r.size();
    for (int i = 0; i < n; ++i) r.c[i] = a.c[i] * c;
    r.l1 = p2_l1(r.c, n);
    r.err = inflate_bound(std::fabs(c) * a.err + k_unit_roundoff * r.l1 +
                              static_cast<double>(n) * k_underflow_unit,
                          4);
    return r;
}

// Polynomial::operator+=(double); a - c is a + (-c) as in the generic code.
inline P2 operator+(const P2& a, double c) {
    P2 r = a;
    r.l1 = -1.0;
    r.c[0] += c;
    r.err = inflate_bound(a.err + k_unit_roundoff * std::fabs(r.c[0]), 2);
    return r;
}
inline P2 operator-(const P2& a, double c) { return a + -c; }

// Polynomial::operator-().
inline P2 operator-(const P2& a) {
    P2 r;
    r.ds = a.ds;
    r.dt = a.dt;
    r.err = a.err;
    r.l1 = a.l1;  // |-x| = |x|
    const int n = a.size();
    for (int i = 0; i < n; ++i) r.c[i] = -a.c[i];
    return r;
}

// Polynomial::add_error_bound.
inline void p2_add_error(P2& p, double e) {
    CAUSTICS_CHECK(e >= 0.0);
    p.err = inflate_bound(p.err + e, 2);
}

// Polynomial::derivative(var), var 0 = s, 1 = t.
inline P2 p2_derivative(const P2& a, int var) {
    P2 r;
    const int d = var == 0 ? a.ds : a.dt;
    p2_zero(r, var == 0 ? std::max(a.ds - 1, 0) : a.ds, var == 1 ? std::max(a.dt - 1, 0) : a.dt);
    if (d == 0) return r;
    double l1 = 0.0;
    if (var == 0) {
        const int inner = a.dt + 1;
        for (int k = 1; k <= d; ++k) {
            const double* src = a.c + k * inner;
            double* dst = r.c + (k - 1) * inner;
            for (int i = 0; i < inner; ++i) {
                dst[i] = k * src[i];
                l1 += std::fabs(dst[i]);
            }
        }
    } else {
        for (int o = 0; o <= a.ds; ++o)
            for (int k = 1; k <= d; ++k) {
                const double v = k * a.c[o * (d + 1) + k];
                r.c[o * d + (k - 1)] = v;
                l1 += std::fabs(v);
            }
    }
    r.err = inflate_bound(
        d * a.err + k_unit_roundoff * inflate_bound(l1, static_cast<std::size_t>(a.size())), 4);
    return r;
}

// Polynomial::evaluate (nested Horner) at (x0, x1).
inline double p2_evaluate(const P2& a, double x0, double x1) {
    double r = 0;
    for (int k = a.ds; k >= 0; --k) {
        double r2 = 0;
        const double* row = a.c + k * (a.dt + 1);
        for (int j = a.dt; j >= 0; --j) r2 = r2 * x1 + row[j];
        r = r * x0 + r2;
    }
    return r;
}

// to_bernstein(p, degrees) for a polynomial given by its parts (bernstein_convert.cpp).
BernsteinPoly to_bernstein_raw(int num_vars, const Degrees& src_degrees,
                               std::span<const double> coefficients, double error_bound,
                               const Degrees& degrees);

// to_bernstein of a P2 at degrees (ds, dt) >= its own (at its own by default).
inline BernsteinPoly p2_to_bernstein(const P2& p, int ds, int dt) {
    Degrees src{}, dst{};
    src[0] = p.ds;
    src[1] = p.dt;
    dst[0] = ds;
    dst[1] = dt;
    return to_bernstein_raw(2, src, std::span<const double>(p.c, static_cast<std::size_t>(p.size())),
                            p.err, dst);
}
inline BernsteinPoly p2_to_bernstein(const P2& p) { return p2_to_bernstein(p, p.ds, p.dt); }

// Conversions from / to the generic two-variable Polynomial (exact copies).
P2 p2_from(const Polynomial& p);
Polynomial p2_to(const P2& p);

}  // namespace detail
}  // namespace caustics::math
