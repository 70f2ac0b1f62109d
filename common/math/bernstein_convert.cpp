// SPDX-License-Identifier: Apache-2.0
// Monomial -> Bernstein conversion with per-coefficient rounding-error tracking.
#include <algorithm>
#include <cstring>
#include <vector>

#include "common/math/bernstein.h"
#include "common/math/poly2.h"
#include "common/math/rounding.h"
#include "common/math/simd.h"
#include "common/util/check.h"

namespace caustics::math {
namespace {

using detail::Vec2;

// w[n][i][k] = C(i,k)/C(n,k) (one correctly rounded division of exact binomials) for
// 0 <= k <= i <= n <= k_max_degree; row i of degree n starts at offset(n) + i (n + 1).
struct WeightTable {
    std::vector<double> w;
    std::size_t start[k_max_degree + 2] = {};
    WeightTable() {
        for (int n = 0; n <= k_max_degree; ++n)
            start[n + 1] = start[n] + static_cast<std::size_t>((n + 1) * (n + 1));
        w.assign(start[k_max_degree + 1], 0.0);
        for (int n = 0; n <= k_max_degree; ++n)
            for (int i = 0; i <= n; ++i)
                for (int k = 0; k <= i; ++k)
                    w[start[n] + static_cast<std::size_t>(i * (n + 1) + k)] =
                        binomial(i, k) / binomial(n, k);
    }
    const double* row(int n, int i) const {
        return w.data() + start[n] + static_cast<std::size_t>(i * (n + 1));
    }
};

const WeightTable& weights() {
    static const WeightTable table;
    return table;
}

// Reusable per-thread buffers (8 doubles of slack for the vector tail reads).
struct Scratch {
    std::vector<double> val[2], err[2];
};

void reserve(std::vector<double>& v, std::size_t n) {
    if (v.size() < n + 8) v.resize(n + 8, 0.0);
}

// One conversion pass along an axis of input degree d, output degree n. Input
// x[k * rows + r] (k in [0, d]); output y[r * (n + 1) + i] (i in [0, n]), i.e. the axis
// moves from slowest to fastest. xe / ye: the per-coefficient error bounds (xe may be
// null for all-zero errors); when ye is null, the largest output error is returned
// instead. Each output follows exactly the scalar recurrence documented in
// to_bernstein, lane by lane.
template <bool with_error, int NB>
double pass_blocks(const double* x, const double* xe, int d, int n, std::size_t rows,
                   double* y, double* ye) {
    constexpr std::size_t B = 2 * NB;  // rows per block
    const WeightTable& wt = weights();
    const std::size_t stride = static_cast<std::size_t>(n) + 1;
    const double g1 = 1.0 + rounding_gamma(1);
    const Vec2 zero = {0.0, 0.0};
    double emax = 0.0;
    // Last k with a non-zero input (value or error) in each block of rows: terms past
    // it are w * 0 = +0 (and |+-0| = +0), which leave the sums (started at +0, never -0
    // in round-to-nearest) unchanged, so they are skipped.
    thread_local std::vector<int> knz;
    const std::size_t blocks = (rows + B - 1) / B;
    if (knz.size() < blocks) knz.resize(blocks);
    for (std::size_t b = 0; b < blocks; ++b) {
        const std::size_t r0 = B * b, r1 = std::min(rows, r0 + B);
        int last = -1;
        for (int k = d; k >= 0 && last < 0; --k) {
            const std::size_t at = static_cast<std::size_t>(k) * rows;
            for (std::size_t r = r0; r < r1; ++r) {
                if (x[at + r] != 0.0 || (with_error && xe[at + r] != 0.0)) {
                    last = k;
                    break;
                }
            }
        }
        knz[b] = last;
    }
    const Vec2 g1v = detail::splat2(g1);
    for (int i = 0; i <= n; ++i) {
        const int kmax = std::min(i, d);
        const double* w = wt.row(n, i);
        const double g = rounding_gamma(static_cast<std::size_t>(kmax) + 3);
        const double und = (kmax + 1) * 2 * k_underflow_unit;
        const auto terms = static_cast<std::size_t>(kmax) + 4;
        // inflate_bound(g a + g1 e + und, terms), lane by lane.
        const Vec2 gv = detail::splat2(g), undv = detail::splat2(und);
        const Vec2 inflate = detail::splat2(1.0 + rounding_gamma(terms + 2));
        const Vec2 tiny = detail::splat2(k_underflow_unit);
        for (std::size_t r0 = 0; r0 < rows; r0 += B) {
            // Rows r0 .. r0+B-1 in NB registers; lanes past `rows` read slack or the
            // next row and are discarded.
            Vec2 sv[NB], av[NB], ev[NB];
            for (int v = 0; v < NB; ++v) sv[v] = av[v] = ev[v] = zero;
            const int kend = std::min(kmax, knz[r0 / B]);
            for (int k = 0; k <= kend; ++k) {
                const Vec2 wk = detail::splat2(w[k]);
                const std::size_t at = static_cast<std::size_t>(k) * rows + r0;
                for (int v = 0; v < NB; ++v) {
                    const Vec2 t = wk * detail::load2(x + at + 2 * v);
                    sv[v] += t;
                    av[v] += detail::abs2(t);
                    if constexpr (with_error) ev[v] += wk * detail::load2(xe + at + 2 * v);
                }
            }
            const std::size_t lanes = std::min<std::size_t>(B, rows - r0);
            for (int v = 0; v < NB; ++v) {
                const Vec2 f = (gv * av[v] + g1v * ev[v] + undv) * inflate + tiny;
                for (std::size_t l = 0; l < 2 && 2 * v + l < lanes; ++l) {
                    const std::size_t out =
                        (r0 + 2 * v + l) * stride + static_cast<std::size_t>(i);
                    y[out] = sv[v][l];
                    const double e = f[l];
                    if (ye)
                        ye[out] = e;
                    else
                        emax = std::max(emax, e);
                }
            }
        }
    }
    return emax;
}

template <bool with_error>
double pass(const double* x, const double* xe, int d, int n, std::size_t rows, double* y,
            double* ye) {
    // Blocks of four rows (eight measured slower: coarser zero skipping, more spills).
    return pass_blocks<with_error, 2>(x, xe, d, n, rows, y, ye);
}

}  // namespace

BernsteinPoly to_bernstein(const Polynomial& p) { return to_bernstein(p, p.degrees()); }

BernsteinPoly to_bernstein(const Polynomial& p, const Degrees& degrees) {
    return detail::to_bernstein_raw(p.num_vars(), p.degrees(), p.coefficients(),
                                    p.error_bound(), degrees);
}

namespace detail {

BernsteinPoly to_bernstein_raw(int nv, const Degrees& src_degrees,
                               std::span<const double> src, double src_error,
                               const Degrees& degrees) {
    for (int v = 0; v < nv; ++v) CAUSTICS_CHECK(degrees[v] >= src_degrees[v]);
    // Axis by axis, the shape goes from p's degrees to the target degrees. `err` is a
    // per-coefficient bound on |b - b~| where b~ is the exact conversion of the
    // *computed* polynomial p. One pass computes b_i = sum_k w_ik a_k with
    // w_ik = C(i,k)/C(n,k) (one division of exact binomials: relative error <= u):
    //   |b_i - b~_i| <= gamma_{m+1} sum_k |w_ik a_k|       (sum of m = min(i,d)+1 terms)
    //                 + u sum_k |w_ik a_k|                    (weight rounding)
    //                 + (1 + u) sum_k w_ik err_k              (propagated).
    // Layout: before the pass on axis v the tensor is stored with axis v slowest,
    // followed by axes v+1.. (source degrees) and then axes 0..v-1 (target degrees);
    // each pass moves its axis to the fastest position, so the first pass reads the
    // row-major source and the last one writes the row-major target. The sums over k
    // thus run over contiguous rows, four independent outputs at a time.
    thread_local Scratch sc;
    BernsteinPoly b(nv, degrees);
    Degrees shape = src_degrees;
    reserve(sc.val[0], src.size());
    std::memcpy(sc.val[0].data(), src.data(), src.size() * sizeof(double));
    int cur = 0;
    double e = 0.0;
    for (int v = 0; v < nv; ++v) {
        const int d = shape[v], n = degrees[v];
        const std::size_t rows =
            tensor_size(nv, shape) / static_cast<std::size_t>(d + 1);
        const std::size_t out_size = rows * static_cast<std::size_t>(n + 1);
        // The source coefficients are exact inputs here: the first pass has no error.
        const auto run = v == 0 ? pass<false> : pass<true>;
        const double* xe = sc.err[cur].data();
        if (v + 1 == nv) {
            e = run(sc.val[cur].data(), xe, d, n, rows, b.coefficients().data(), nullptr);
        } else {
            reserve(sc.val[1 - cur], out_size);
            reserve(sc.err[1 - cur], out_size);
            run(sc.val[cur].data(), xe, d, n, rows, sc.val[1 - cur].data(),
                sc.err[1 - cur].data());
            cur = 1 - cur;
        }
        shape[v] = n;
    }
    // Exact conversion is linear with weights prod_v C(i,k)/C(n,k) <= 1, so the source
    // polynomial's l1 coefficient error E moves each b~_I by at most E.
    b.add_error_bound(inflate_bound(e + src_error, 2));
    return b;
}

}  // namespace detail

}  // namespace caustics::math
