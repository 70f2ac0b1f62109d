// SPDX-License-Identifier: Apache-2.0
// BernsteinPoly: enclosure on random sub-boxes, round trip, subdivision, elevation.
#include "common/math/bernstein.h"

#include <gtest/gtest.h>

#include "tests/unit/common/math/random_polynomial.h"

#include <cmath>
#include <random>
#include <vector>

namespace caustics::math {
namespace {

using testing::random_polynomial;

int max_degree_for(int nv) { return nv == 1 ? 10 : nv == 2 ? 8 : nv == 3 ? 5 : 3; }

// sum_I |c_I| |y|^I in long double.
long double abs_eval(const Polynomial& p, const std::vector<long double>& y) {
    Polynomial a = p;
    for (double& c : a.coefficients()) c = std::fabs(c);
    return a.evaluate(std::span<const long double>(y));
}

long double ld_slack(const Polynomial& p, const std::vector<long double>& y) {
    int total = 1;
    for (int v = 0; v < p.num_vars(); ++v) total += p.degree(v);
    return 4.0L * total * std::numeric_limits<long double>::epsilon() * abs_eval(p, y);
}

// A sample of [0,1]^n: a corner (1 in 4) or a uniform point.
std::vector<long double> sample_unit(std::mt19937_64& rng, int nv) {
    std::uniform_real_distribution<long double> u(0.0L, 1.0L);
    const bool corner = rng() % 4 == 0;
    std::vector<long double> x(nv);
    for (auto& v : x) v = corner ? static_cast<long double>(rng() % 2) : u(rng);
    return x;
}

TEST(Bernstein, RangeEnclosesValuesOnRandomSubBoxes) {
    for (int trial = 0; trial < 10000; ++trial) {
        std::mt19937_64 rng(trial);
        const int nv = 1 + trial % 4;
        const Polynomial p = random_polynomial(rng, nv, max_degree_for(nv), 4.0);
        // Random sub-box [a_v, a_v + b_v] of the unit box, sometimes very thin.
        std::uniform_real_distribution<double> u(0.0, 1.0);
        std::vector<double> a(nv), b(nv);
        Polynomial sub = p;
        for (int v = 0; v < nv; ++v) {
            a[v] = u(rng);
            b[v] = (1.0 - a[v]) * (u(rng) < 0.2 ? 1e-6 * u(rng) : u(rng));
            sub = sub.affine_substitute(v, a[v], b[v]);
        }
        const BernsteinPoly bp = to_bernstein(sub);
        const Interval range = bp.coefficient_range();
        for (int s = 0; s < 20; ++s) {
            const auto x = sample_unit(rng, nv);
            std::vector<long double> y(nv);
            for (int v = 0; v < nv; ++v)
                y[v] = std::clamp(a[v] + static_cast<long double>(b[v]) * x[v],
                                  static_cast<long double>(a[v]),
                                  static_cast<long double>(a[v]) + b[v]);
            const long double f = p.evaluate(std::span<const long double>(y));
            const long double slack = ld_slack(p, y);
            EXPECT_LE(range.lower(), f + slack) << trial;
            EXPECT_GE(range.upper(), f - slack) << trial;
        }
    }
}

TEST(Bernstein, RoundTripEvaluationMatchesMonomial) {
    for (int trial = 0; trial < 2000; ++trial) {
        std::mt19937_64 rng(trial);
        const int nv = 1 + trial % 4;
        const Polynomial p = random_polynomial(rng, nv, max_degree_for(nv), 3.0);
        Degrees d = p.degrees();
        for (int v = 0; v < nv; ++v) d[v] += static_cast<int>(rng() % 3);
        const BernsteinPoly bp = to_bernstein(p, d);
        const std::vector<long double> ones(nv, 1.0L);
        for (int s = 0; s < 5; ++s) {
            const auto x = sample_unit(rng, nv);
            const std::vector<double> xd(x.begin(), x.end());
            EXPECT_NEAR(bp.evaluate(xd), p.evaluate(xd),
                        1e-13 * static_cast<double>(abs_eval(p, ones)) + 1e-300)
                << trial;
        }
    }
}

TEST(Bernstein, SubdivisionHalvesTightenAndAgree) {
    for (int trial = 0; trial < 2000; ++trial) {
        std::mt19937_64 rng(trial);
        const int nv = 1 + trial % 4;
        const Polynomial p = random_polynomial(rng, nv, max_degree_for(nv), 3.0);
        const BernsteinPoly bp = to_bernstein(p);
        const int var = static_cast<int>(rng() % nv);
        const double t =
            trial % 2 ? 0.5 : std::uniform_real_distribution<double>(0.05, 0.95)(rng);
        const auto [left, right] = bp.subdivide(var, t);
        const Interval parent = bp.coefficient_range();
        // Exact halves' coefficients are convex combinations of the parent's, so the
        // halves' ranges stay inside the parent's up to the rounding added by subdivide.
        const double added = left.error_bound() - bp.error_bound();
        const Interval widened = parent + Interval(-2 * added, 2 * added);
        EXPECT_TRUE(widened.contains(left.coefficient_range())) << trial;
        EXPECT_TRUE(widened.contains(right.coefficient_range())) << trial;
        const std::vector<long double> ones(nv, 1.0L);
        const double tol = 1e-12 * static_cast<double>(abs_eval(p, ones)) + 1e-300;
        for (int s = 0; s < 5; ++s) {
            const auto x = sample_unit(rng, nv);
            std::vector<double> xd(x.begin(), x.end()), xl = xd, xr = xd;
            xl[var] = t * xd[var];
            xr[var] = t + (1.0 - t) * xd[var];
            EXPECT_NEAR(left.evaluate(xd), p.evaluate(xl), tol) << trial;
            EXPECT_NEAR(right.evaluate(xd), p.evaluate(xr), tol) << trial;
            // Values of the halves are enclosed by the halves' own ranges.
            EXPECT_TRUE(
                left.coefficient_range().contains(p.evaluate(xl)) ||
                std::fabs(p.evaluate(xl) - left.coefficient_range().lower()) < tol ||
                std::fabs(p.evaluate(xl) - left.coefficient_range().upper()) < tol)
                << trial;
        }
    }
}

TEST(Bernstein, ElevationKeepsValuesAndTightensRange) {
    for (int trial = 0; trial < 2000; ++trial) {
        std::mt19937_64 rng(trial);
        const int nv = 1 + trial % 4;
        const Polynomial p = random_polynomial(rng, nv, max_degree_for(nv), 3.0);
        const BernsteinPoly low = to_bernstein(p);
        Degrees d = p.degrees();
        for (int v = 0; v < nv; ++v) d[v] += static_cast<int>(rng() % 4);
        const BernsteinPoly elevated = low.elevate(d);
        const BernsteinPoly direct = to_bernstein(p, d);
        const std::vector<long double> ones(nv, 1.0L);
        const double tol = 1e-12 * static_cast<double>(abs_eval(p, ones)) + 1e-300;
        for (int s = 0; s < 5; ++s) {
            const auto x = sample_unit(rng, nv);
            const std::vector<double> xd(x.begin(), x.end());
            EXPECT_NEAR(elevated.evaluate(xd), low.evaluate(xd), tol) << trial;
        }
        for (std::size_t i = 0; i < direct.coefficients().size(); ++i)
            EXPECT_NEAR(direct.coefficients()[i], elevated.coefficients()[i], tol)
                << trial;
        // Exact elevated coefficients lie in the hull of the exact lower ones.
        const Interval lr = low.coefficient_range();
        for (const BernsteinPoly* hi : {&elevated, &direct}) {
            const double e = 2 * hi->error_bound();
            EXPECT_TRUE((lr + Interval(-e, e)).contains(hi->coefficient_range()))
                << trial;
        }
    }
}

TEST(Bernstein, KnownCoefficientsAndExactness) {
    // x on [0,1] at degree 2: Bernstein coefficients 0, 1/2, 1.
    const Polynomial x = Polynomial::variable(1, 0);
    Degrees d{};
    d[0] = 2;
    const BernsteinPoly b = to_bernstein(x, d);
    ASSERT_EQ(b.coefficients().size(), 3u);
    EXPECT_EQ(b.coefficients()[0], 0.0);
    EXPECT_EQ(b.coefficients()[1], 0.5);
    EXPECT_EQ(b.coefficients()[2], 1.0);
    // 4x(1-x) has range [0, 1] and Bernstein coefficients (0, 2, 0).
    const BernsteinPoly h = to_bernstein(x * (1.0 - x) * 4.0);
    EXPECT_NEAR(h.coefficients()[1], 2.0, 1e-15);
    EXPECT_TRUE(h.coefficient_range().contains(Interval(0.0, 1.0)));
    EXPECT_LE(h.error_bound(), 1e-13);
    EXPECT_EQ(binomial(48, 24), 32247603683100.0);
}

TEST(Bernstein, CancellationIsCoveredByErrorBound) {
    // (x - 1/3)^8 expanded has large alternating coefficients; the true minimum is 0 at
    // x = 1/3, and the range must still contain every sampled value.
    const Polynomial x = Polynomial::variable(1, 0);
    Polynomial p = Polynomial::constant(1, 1.0);
    for (int k = 0; k < 8; ++k) p = p * (x * 1e3 - 1e3 / 3.0);
    const Interval r = to_bernstein(p).coefficient_range();
    for (int i = 0; i <= 1000; ++i) {
        const long double xv = i / 1000.0L;
        const long double v = std::pow(1e3L * xv - 1e3L / 3.0L, 8);
        EXPECT_LE(r.lower(), v);
        EXPECT_GE(r.upper(), v * (1 - 1e-15L));
    }
}

}  // namespace
}  // namespace caustics::math
