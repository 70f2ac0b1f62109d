// SPDX-License-Identifier: Apache-2.0
// Polynomial: arithmetic, derivative and affine substitution against evaluation.
#include "common/math/polynomial.h"

#include <gtest/gtest.h>

#include "tests/unit/common/math/random_polynomial.h"

#include <cmath>
#include <random>
#include <vector>

namespace caustics::math {
namespace {

using testing::random_polynomial;

std::vector<long double> random_point(std::mt19937_64& rng, int nv) {
    std::uniform_real_distribution<long double> u(0.0L, 1.0L);
    std::vector<long double> x(nv);
    for (auto& v : x) v = u(rng);
    return x;
}

// sum_I |c_I| |x|^I: the scale of the rounding error of evaluating p at x.
long double abs_eval(const Polynomial& p, const std::vector<long double>& x) {
    Polynomial a = p;
    for (double& c : a.coefficients()) c = std::fabs(c);
    std::vector<long double> ax(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) ax[i] = std::fabs(x[i]);
    return a.evaluate(std::span<const long double>(ax));
}

// Long double evaluation slack (Horner error <= gamma_2d of the absolute evaluation).
long double ld_slack(const Polynomial& p, const std::vector<long double>& x) {
    int total = 1;
    for (int v = 0; v < p.num_vars(); ++v) total += p.degree(v);
    return 4.0L * total * std::numeric_limits<long double>::epsilon() * abs_eval(p, x);
}

long double ev(const Polynomial& p, const std::vector<long double>& x) {
    return p.evaluate(std::span<const long double>(x));
}

TEST(Polynomial, ConstantAndVariable) {
    const Polynomial c = Polynomial::constant(3, 2.5);
    const Polynomial y = Polynomial::variable(3, 1);
    const double x[3] = {0.3, 0.7, 0.9};
    EXPECT_EQ(c.evaluate(x), 2.5);
    EXPECT_EQ(y.evaluate(x), 0.7);
    EXPECT_EQ(y.degree(1), 1);
    EXPECT_EQ(y.degree(0), 0);
    const Polynomial q = (y * y - 1.0) * 3.0 + c;  // 3y^2 - 0.5
    EXPECT_NEAR(q.evaluate(x), 3 * 0.49 - 0.5, 1e-15);
    const int e[3] = {0, 2, 0};
    EXPECT_EQ(q.coefficient(e), 3.0);
    const int far[3] = {0, 5, 0};
    EXPECT_EQ(q.coefficient(far), 0.0);
}

TEST(Polynomial, ArithmeticMatchesEvaluationWithinErrorBound) {
    for (int trial = 0; trial < 1500; ++trial) {
        std::mt19937_64 rng(trial);
        const int nv = 1 + trial % 4;
        const int md = nv <= 2 ? 8 : 4;
        const Polynomial p = random_polynomial(rng, nv, md);
        const Polynomial q = random_polynomial(rng, nv, md);
        const double c = std::uniform_real_distribution<double>(-10.0, 10.0)(rng);
        const Polynomial prod = p * q, sum = p + q, diff = p - q, scaled = p * c;
        for (int s = 0; s < 4; ++s) {
            const auto x = random_point(rng, nv);
            const long double pv = ev(p, x), qv = ev(q, x);
            // Computed results differ from exact ones by <= error_bound on the unit box.
            EXPECT_LE(std::fabs(ev(prod, x) - pv * qv),
                      prod.error_bound() + ld_slack(prod, x) +
                          ld_slack(p, x) * abs_eval(q, x) * 2)
                << trial;
            EXPECT_LE(
                std::fabs(ev(sum, x) - (pv + qv)),
                sum.error_bound() + ld_slack(sum, x) + ld_slack(p, x) + ld_slack(q, x))
                << trial;
            EXPECT_LE(
                std::fabs(ev(diff, x) - (pv - qv)),
                diff.error_bound() + ld_slack(diff, x) + ld_slack(p, x) + ld_slack(q, x))
                << trial;
            EXPECT_LE(std::fabs(ev(scaled, x) - pv * c),
                      scaled.error_bound() + ld_slack(scaled, x) + ld_slack(p, x) * 20)
                << trial;
            // The bound is tight enough to be useful: relative 1e-12 of the scale.
            const std::vector<long double> ones(nv, 1.0L);
            EXPECT_LE(prod.error_bound(),
                      1e-12L * abs_eval(p, ones) * abs_eval(q, ones) + 1e-300L);
            // Plain double evaluation agrees with the long double oracle.
            std::vector<double> xd(x.begin(), x.end());
            EXPECT_NEAR(prod.evaluate(xd), static_cast<double>(pv * qv),
                        1e-13 * static_cast<double>(abs_eval(prod, x)) + 1e-300);
        }
    }
}

TEST(Polynomial, DerivativeMatchesMonomialRuleAndFiniteDifferences) {
    for (int trial = 0; trial < 1000; ++trial) {
        std::mt19937_64 rng(trial);
        const int nv = 1 + trial % 4;
        const Polynomial p = random_polynomial(rng, nv, nv <= 2 ? 8 : 4);
        const int var = static_cast<int>(rng() % nv);
        const Polynomial dp = p.derivative(var);
        EXPECT_EQ(dp.degree(var), std::max(p.degree(var) - 1, 0));
        // Exact monomial rule on every coefficient.
        const auto st = tensor_strides(nv, dp.degrees());
        for (std::size_t i = 0; i < dp.num_coefficients(); ++i) {
            int e[k_max_vars] = {};
            for (int v = 0; v < nv; ++v)
                e[v] = static_cast<int>((i / st[v]) % (dp.degree(v) + 1));
            int src[k_max_vars];
            std::copy(e, e + k_max_vars, src);
            ++src[var];
            const double expect =
                (e[var] + 1) * p.coefficient(std::span<const int>(src, nv));
            EXPECT_EQ(dp.coefficient(std::span<const int>(e, nv)), expect) << trial;
        }
        // Central finite difference in long double.
        auto x = random_point(rng, nv);
        const long double h = 1e-6L;
        auto xp = x, xm = x;
        xp[var] += h;
        xm[var] -= h;
        const long double fd = (ev(p, xp) - ev(p, xm)) / (2 * h);
        const long double scale =
            abs_eval(p.derivative(var).derivative(var).derivative(var), x) +
            abs_eval(p, x) * 1e-6L + 1e-30L;
        EXPECT_NEAR(static_cast<double>(ev(dp, x)), static_cast<double>(fd),
                    static_cast<double>(1e-9L * scale + 1e-6L * abs_eval(dp, x)))
            << trial;
    }
}

TEST(Polynomial, AffineSubstituteMatchesEvaluationAtMappedPoint) {
    for (int trial = 0; trial < 1500; ++trial) {
        std::mt19937_64 rng(trial);
        const int nv = 1 + trial % 4;
        const Polynomial p = random_polynomial(rng, nv, nv <= 2 ? 8 : 4);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        const int var = static_cast<int>(rng() % nv);
        const double a = u(rng), b = (1.0 - a) * u(rng);
        const Polynomial q = p.affine_substitute(var, a, b);
        for (int s = 0; s < 4; ++s) {
            const auto x = random_point(rng, nv);
            auto y = x;
            y[var] = a + static_cast<long double>(b) * x[var];
            EXPECT_LE(std::fabs(ev(q, x) - ev(p, y)),
                      q.error_bound() + ld_slack(q, x) + ld_slack(p, y))
                << trial;
        }
    }
}

TEST(Polynomial, TrimmedDropsZeroSlices) {
    const Polynomial x = Polynomial::variable(2, 0);
    const Polynomial p = x * x + Polynomial::variable(2, 1) - x * x;
    EXPECT_EQ(p.degree(0), 2);
    const Polynomial t = p.trimmed();
    EXPECT_EQ(t.degree(0), 0);
    EXPECT_EQ(t.degree(1), 1);
    const double pt[2] = {0.4, 0.6};
    EXPECT_EQ(t.evaluate(pt), p.evaluate(pt));
}

// Coefficient storage (pooled per-thread blocks): shapes from tiny to beyond the cached
// size classes survive copies, moves and reuse of freed blocks intact.
TEST(Polynomial, StorageAcrossSizesCopiesAndMoves) {
    for (int round = 0; round < 3; ++round) {
        for (int deg : {0, 1, 3, 7, 12, 30, 48}) {
            Degrees d{};
            d[0] = deg;
            d[1] = deg;
            Polynomial p(2, d);
            auto c = p.coefficients();
            for (std::size_t i = 0; i < c.size(); ++i) c[i] = static_cast<double>(i) + 0.5;
            const Polynomial copy = p;
            Polynomial moved = std::move(p);
            Polynomial sum = copy + moved;
            ASSERT_EQ(sum.num_coefficients(), c.size());
            for (std::size_t i = 0; i < c.size(); ++i) {
                EXPECT_EQ(copy.coefficients()[i], static_cast<double>(i) + 0.5);
                EXPECT_EQ(sum.coefficients()[i], 2.0 * (static_cast<double>(i) + 0.5));
            }
        }
    }
}

}  // namespace
}  // namespace caustics::math
