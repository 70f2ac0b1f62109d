// SPDX-License-Identifier: Apache-2.0
// rational_bound: encloses p/q when the denominator is certified one-signed.
#include "common/math/rational_bound.h"

#include <gtest/gtest.h>

#include "tests/unit/common/math/random_polynomial.h"

#include <cmath>
#include <random>
#include <vector>

namespace caustics::math {
namespace {

using testing::random_polynomial;

double l1(const Polynomial& p) {
    double s = 0.0;
    for (double c : p.coefficients()) s += std::fabs(c);
    return s;
}

long double abs_eval(const Polynomial& p, const std::vector<long double>& y) {
    Polynomial a = p;
    for (double& c : a.coefficients()) c = std::fabs(c);
    return a.evaluate(std::span<const long double>(y));
}

std::vector<long double> sample_unit(std::mt19937_64& rng, int nv) {
    std::uniform_real_distribution<long double> u(0.0L, 1.0L);
    const bool corner = rng() % 4 == 0;
    std::vector<long double> x(nv);
    for (auto& v : x) v = corner ? static_cast<long double>(rng() % 2) : u(rng);
    return x;
}

TEST(RationalBound, ContainsTrueValueOnRandomBoxes) {
    int definite = 0, indefinite = 0;
    for (int trial = 0; trial < 8000; ++trial) {
        std::mt19937_64 rng(trial);
        const int nv = 1 + trial % 4;
        const int md = nv <= 2 ? 6 : 3;
        const Polynomial p = random_polynomial(rng, nv, md, 3.0);
        Polynomial q = random_polynomial(rng, nv, md, 2.0);
        // Offset in [0.3, 2] x ||q||_1: often one-signed, sometimes straddling zero.
        const double off = std::uniform_real_distribution<double>(0.3, 2.0)(rng) * l1(q);
        q = (rng() % 2 ? 1.0 : -1.0) * (q + off);
        const RationalBound rb = rational_bound(p, q);
        EXPECT_FALSE(std::isnan(rb.value.lower()) || std::isnan(rb.value.upper()));
        bool saw_positive = false, saw_negative = false;
        for (int s = 0; s < 30; ++s) {
            const auto x = sample_unit(rng, nv);
            const long double pv = p.evaluate(std::span<const long double>(x));
            const long double qv = q.evaluate(std::span<const long double>(x));
            saw_positive |= qv > 0;
            saw_negative |= qv < 0;
            if (!rb.denominator_sign_definite) continue;
            const long double eps = 64 * std::numeric_limits<long double>::epsilon();
            const long double ratio = pv / qv;
            const long double slack =
                eps * (abs_eval(p, x) / std::fabs(qv) +
                       std::fabs(ratio) * abs_eval(q, x) / std::fabs(qv));
            EXPECT_LE(rb.value.lower(), ratio + slack) << trial;
            EXPECT_GE(rb.value.upper(), ratio - slack) << trial;
        }
        if (saw_positive && saw_negative) {
            EXPECT_FALSE(rb.denominator_sign_definite) << trial;
        }
        if (rb.denominator_sign_definite) {
            ++definite;
        } else {
            ++indefinite;
            EXPECT_EQ(rb.value, Interval::entire()) << trial;
        }
    }
    EXPECT_GT(definite, 1500);
    EXPECT_GT(indefinite, 300);
}

TEST(RationalBound, StraddlingDenominatorIsNotDefinite) {
    const Polynomial s = Polynomial::variable(2, 0);
    const Polynomial t = Polynomial::variable(2, 1);
    const RationalBound rb = rational_bound(s + t, s - 0.5);
    EXPECT_FALSE(rb.denominator_sign_definite);
    EXPECT_EQ(rb.value, Interval::entire());
}

TEST(RationalBound, ZeroBernsteinCoefficientIsNotDefinite) {
    // q = s has Bernstein coefficients (0, 1): q vanishes at s = 0 (§9.8).
    const Polynomial s = Polynomial::variable(1, 0);
    const RationalBound rb = rational_bound(Polynomial::constant(1, 1.0), s);
    EXPECT_FALSE(rb.denominator_sign_definite);
    EXPECT_EQ(rb.value, Interval::entire());
    EXPECT_FALSE(one_signed(to_bernstein(s).coefficient_range()));
    EXPECT_EQ(sign_of_range(Interval(0.0, 1.0)), RangeSign::k_touches_zero);
    EXPECT_EQ(sign_of_range(Interval(0.0, 0.0)), RangeSign::k_touches_zero);
    EXPECT_EQ(sign_of_range(Interval(-1.0, 1.0)), RangeSign::k_straddles);
    EXPECT_EQ(sign_of_range(Interval(0.5, 1.0)), RangeSign::k_positive);
    EXPECT_EQ(sign_of_range(Interval(-2.0, -1.0)), RangeSign::k_negative);
    EXPECT_EQ(sign_of_range(Interval::empty_set()), RangeSign::k_empty);
    // 2-D: q = 1 - s t has a zero coefficient at the corner (1, 1).
    const Polynomial s2 = Polynomial::variable(2, 0), t2 = Polynomial::variable(2, 1);
    EXPECT_FALSE(rational_bound(s2, 1.0 - s2 * t2).denominator_sign_definite);
}

TEST(RationalBound, ExactCasesAreTight) {
    // (1 + s) / 2 on [0, 1] is [0.5, 1].
    const Polynomial s = Polynomial::variable(1, 0);
    const RationalBound rb = rational_bound(1.0 + s, Polynomial::constant(1, 2.0));
    ASSERT_TRUE(rb.denominator_sign_definite);
    EXPECT_TRUE(rb.value.contains(Interval(0.5, 1.0)));
    EXPECT_LT(rb.value.width(), 0.5 + 1e-12);
    // Negative denominator: s / (-1 - s) lies in [-1/2, 0].
    const RationalBound neg = rational_bound(s, -1.0 - s);
    ASSERT_TRUE(neg.denominator_sign_definite);
    EXPECT_TRUE(neg.value.contains(Interval(-0.5, 0.0)));
    // Bernstein overload at different degrees elevates to the common degree.
    const RationalBound bb =
        rational_bound(to_bernstein(s * s), to_bernstein(Polynomial::constant(1, 4.0)));
    ASSERT_TRUE(bb.denominator_sign_definite);
    EXPECT_TRUE(bb.value.contains(Interval(0.0, 0.25)));
}

TEST(RationalBound, TinyDenominatorNeverGivesNaN) {
    const Polynomial s = Polynomial::variable(1, 0);
    const RationalBound rb = rational_bound(1e300 + s, 1e-300 + s * 1e-300);
    EXPECT_TRUE(rb.denominator_sign_definite);
    EXPECT_FALSE(std::isnan(rb.value.lower()) || std::isnan(rb.value.upper()));
    EXPECT_TRUE(rb.value.contains(1e300 / 1e-300) || rb.value.upper() == INFINITY);
}

}  // namespace
}  // namespace caustics::math
