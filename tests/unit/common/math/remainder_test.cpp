// SPDX-License-Identifier: Apache-2.0
// Square-root envelopes (§3.1, §3.2) and their polynomial builders.
#include "common/math/remainder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "common/math/bernstein.h"

namespace caustics::math {
namespace {

constexpr long double k_ld_eps = std::numeric_limits<long double>::epsilon();

// Intervals over many magnitudes plus the adversarial fixed cases of the brief.
std::vector<Interval> test_intervals() {
    std::vector<Interval> out = {
        {0.0, 0.0},         {0.0, 1e-300}, {0.0, 5e-324},    {1e-300, 1e-299},
        {1e10, 1e12},       {2.0, 2.0},    {0.0, 1.0},       {1.0, 4.0},
        {-3.0, 2.0},        {-3.0, -1.0},  {1e-320, 1e-310}, {1e300, 1e308},
        {0.5, 0.5 + 1e-15}, {1e-9, 1.0},
    };
    for (int trial = 0; trial < 3000; ++trial) {
        std::mt19937_64 rng(trial);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        const double e = -300.0 + 600.0 * u(rng);
        const double l = u(rng) < 0.15 ? 0.0 : std::pow(10.0, e);
        const double kind = u(rng);
        const double r = kind < 0.2   ? l
                         : kind < 0.5 ? l * (1.0 + std::pow(10.0, -15.0 * u(rng)))
                                      : std::max(l, std::pow(10.0, e + 8.0 * u(rng)));
        out.emplace_back(l, std::isfinite(r) ? r : l);
    }
    return out;
}

TEST(SqrtLineEnvelope, ContainsSqrtOnDenseSamples) {
    for (const Interval& beta : test_intervals()) {
        const SqrtLineEnvelope env = make_sqrt_line_envelope(beta);
        const long double l = env.domain.lower(), r = env.domain.upper();
        EXPECT_EQ(l, std::max(beta.lower(), 0.0));
        EXPECT_GE(env.half_gap, 0.0);
        std::vector<long double> xs;
        for (int k = 0; k <= 200; ++k) xs.push_back(l + (r - l) * k / 200.0L);
        const long double a = env.slope;
        if (a > 0) xs.push_back(std::clamp(1.0L / (4 * a * a), l, r));  // tangent point
        for (long double x : xs) {
            x = std::clamp(x, l, r);
            const long double line = a * x + env.intercept, s = std::sqrt(x);
            const long double slack = 8 * k_ld_eps * (line + env.half_gap + s);
            EXPECT_LE(line - env.half_gap, s + slack)
                << beta.lower() << " " << beta.upper();
            EXPECT_GE(line + env.half_gap, s - slack)
                << beta.lower() << " " << beta.upper();
        }
        // Not loose: delta is the analytic half-gap up to a few ulps of sqrt(r).
        const long double sl = std::sqrt(l), sr = std::sqrt(r);
        const long double exact =
            sr + sl > 0 ? (sr - sl) * (sr - sl) / (8 * (sl + sr)) : 0;
        EXPECT_LE(env.half_gap, exact + 1e-14L * sr + 1e-300L) << beta.lower();
    }
}

TEST(SqrtLineEnvelope, DegenerateCases) {
    const SqrtLineEnvelope zero = make_sqrt_line_envelope(Interval(0.0, 0.0));
    EXPECT_EQ(zero.slope, 0.0);
    EXPECT_EQ(zero.intercept, 0.0);
    EXPECT_EQ(zero.half_gap, 0.0);
    const SqrtLineEnvelope neg = make_sqrt_line_envelope(Interval(-2.0, -1.0));
    EXPECT_EQ(neg.half_gap, 0.0);
    const SqrtLineEnvelope point = make_sqrt_line_envelope(Interval(4.0, 4.0));
    EXPECT_NEAR(point.slope, 0.25, 1e-16);
    EXPECT_NEAR(point.intercept, 1.0, 1e-15);
    EXPECT_LE(point.half_gap, 1e-15);
    const SqrtLineEnvelope from0 = make_sqrt_line_envelope(Interval(0.0, 4.0));
    EXPECT_NEAR(from0.slope, 0.5, 1e-16);
    EXPECT_NEAR(from0.half_gap, 4.0 / 16.0, 1e-14);  // (2 - 0)^2 / (8 * 2)
}

TEST(SqrtMeanValueEnvelope, ExactSlopeAndRemainderLieInRanges) {
    for (const Interval& beta : test_intervals()) {
        const auto env = make_sqrt_mean_value_envelope(beta);
        if (!(beta.lower() > 0.0)) {
            EXPECT_FALSE(env.has_value());
            continue;
        }
        ASSERT_TRUE(env.has_value());
        const long double l = env->anchor, r = env->domain.upper();
        EXPECT_LE(static_cast<long double>(env->sqrt_anchor), std::sqrt(l));
        const long double lam_lo =
            env->slope_centre - static_cast<long double>(env->slope_half_range);
        const long double lam_hi =
            env->slope_centre + static_cast<long double>(env->slope_half_range);
        for (int k = 0; k <= 100; ++k) {
            const long double b = std::clamp(l + (r - l) * k / 100.0L, l, r);
            const long double sb = std::sqrt(b);
            const long double lam = 1.0L / (2 * sb);
            const long double zeta = sb - env->sqrt_anchor - lam * (b - l);
            const long double zslack = 8 * k_ld_eps * sb;
            EXPECT_LE(lam_lo, lam * (1 + 4 * k_ld_eps)) << l << " " << r;
            EXPECT_GE(lam_hi, lam * (1 - 4 * k_ld_eps)) << l << " " << r;
            EXPECT_GE(zeta, -zslack) << l << " " << r;
            EXPECT_LE(zeta, env->zeta_max + zslack) << l << " " << r;
            // The (x, y) that reproduce sqrt(beta) exactly lie in [0, 1].
            if (env->slope_half_range > 0) {
                const long double y = (lam - lam_lo) / (lam_hi - lam_lo);
                EXPECT_GE(y, -1e-12L);
                EXPECT_LE(y, 1 + 1e-12L);
            }
        }
    }
    EXPECT_FALSE(make_sqrt_mean_value_envelope(Interval(0.0, 1.0)).has_value());
    EXPECT_FALSE(make_sqrt_mean_value_envelope(Interval(-1.0, 1.0)).has_value());
    EXPECT_FALSE(make_sqrt_mean_value_envelope(Interval::empty_set()).has_value());
}

// beta(s, t) > 0 on the unit box in n = 4 variables (s, t, x, y), depending on s, t only.
Polynomial random_beta(std::mt19937_64& rng, double offset_scale) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Degrees d{};
    d[0] = 1 + static_cast<int>(rng() % 4);
    d[1] = 1 + static_cast<int>(rng() % 4);
    Polynomial p(4, d);
    double l1 = 0.0;
    for (double& c : p.coefficients()) {
        c = u(rng);
        l1 += std::fabs(c);
    }
    return (p + l1 * (1.0 + offset_scale) + 1e-12) * std::pow(10.0, 10 * u(rng));
}

TEST(SqrtPolynomials, RangeOverRemainderVariablesContainsSqrt) {
    for (int trial = 0; trial < 4000; ++trial) {
        std::mt19937_64 rng(trial);
        std::uniform_real_distribution<double> u0(0.0, 1.0);
        const Polynomial beta =
            random_beta(rng, trial % 3 == 0 ? 0.0 : 0.5 * (1 + u0(rng)));
        const Interval br = to_bernstein(beta).coefficient_range();
        const SqrtLineEnvelope line = make_sqrt_line_envelope(br);
        const Polynomial pl = sqrt_line_polynomial(beta, line, 3);
        const auto mv = make_sqrt_mean_value_envelope(br);
        ASSERT_TRUE(mv.has_value()) << trial;
        const Polynomial pm = sqrt_mean_value_polynomial(beta, *mv, 2, 3);
        const Interval line_range = to_bernstein(pl).coefficient_range();
        const Interval mv_range = to_bernstein(pm).coefficient_range();
        std::uniform_real_distribution<long double> u(0.0L, 1.0L);
        for (int s = 0; s < 20; ++s) {
            const long double sv = u(rng), tv = u(rng);
            auto at = [&](const Polynomial& p, long double x, long double y) {
                const long double pt[4] = {sv, tv, x, y};
                return p.evaluate(std::span<const long double>(pt, 4));
            };
            const long double root = std::sqrt(at(beta, 0, 0));
            const long double slack = 64 * k_ld_eps * root;
            // Line form is linear in y, mean-value form bilinear in (x, y): extremes
            // at the corners of the remainder square.
            EXPECT_LE(std::min(at(pl, 0, 0), at(pl, 0, 1)), root + slack) << trial;
            EXPECT_GE(std::max(at(pl, 0, 0), at(pl, 0, 1)), root - slack) << trial;
            const long double c[4] = {at(pm, 0, 0), at(pm, 0, 1), at(pm, 1, 0),
                                      at(pm, 1, 1)};
            EXPECT_LE(*std::min_element(c, c + 4), root + slack) << trial;
            EXPECT_GE(*std::max_element(c, c + 4), root - slack) << trial;
            EXPECT_TRUE(line_range.contains(static_cast<double>(root))) << trial;
            EXPECT_TRUE(mv_range.contains(static_cast<double>(root))) << trial;
        }
    }
}

}  // namespace
}  // namespace caustics::math
