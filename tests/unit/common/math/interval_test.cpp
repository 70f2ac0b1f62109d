// SPDX-License-Identifier: Apache-2.0
// Interval: outward rounding encloses long double results; special cases.
#include "common/math/interval.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace caustics::math {
namespace {

// A random double with random sign and magnitude 10^[-30, 30]; sometimes exactly 0.
double random_value(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (u(rng) < 0.05) return 0.0;
    const double mag = std::pow(10.0, -30.0 + 60.0 * u(rng));
    return (u(rng) < 0.5 ? -1.0 : 1.0) * mag * (1.0 + u(rng));
}

Interval random_interval(std::mt19937_64& rng) {
    const double a = random_value(rng);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double b = u(rng) < 0.3 ? a * (1.0 + 1e-12 * u(rng)) : random_value(rng);
    return {std::min(a, b), std::max(a, b)};
}

// A point of iv: an endpoint or a random interior point.
long double sample(std::mt19937_64& rng, const Interval& iv) {
    std::uniform_int_distribution<int> pick(0, 3);
    const int k = pick(rng);
    if (k == 0) return iv.lower();
    if (k == 1) return iv.upper();
    std::uniform_real_distribution<long double> u(0.0L, 1.0L);
    const long double v =
        iv.lower() + (static_cast<long double>(iv.upper()) - iv.lower()) * u(rng);
    return std::clamp(v, static_cast<long double>(iv.lower()),
                      static_cast<long double>(iv.upper()));
}

bool encloses(const Interval& iv, long double v) {
    return iv.lower() <= v && v <= iv.upper();
}

TEST(Interval, OutwardRoundingEnclosesLongDoubleResults) {
    for (int trial = 0; trial < 20000; ++trial) {
        std::mt19937_64 rng(trial);
        const Interval a = random_interval(rng), b = random_interval(rng);
        const long double x = sample(rng, a), y = sample(rng, b);
        EXPECT_TRUE(encloses(a + b, x + y)) << trial;
        EXPECT_TRUE(encloses(a - b, x - y)) << trial;
        EXPECT_TRUE(encloses(a * b, x * y)) << trial;
        if (y != 0.0L) {
            EXPECT_TRUE(encloses(a / b, x / y)) << trial;
        }
        if (x >= 0.0L) {
            EXPECT_TRUE(encloses(sqrt(a), std::sqrt(x))) << trial;
        }
        const double c = random_value(rng);
        EXPECT_TRUE(encloses(a * c, x * c)) << trial;
        EXPECT_TRUE(encloses(c + a, c + x)) << trial;
    }
}

TEST(Interval, PointOperationsAreStrictlyWidened) {
    const Interval third = Interval(1.0) / Interval(3.0);
    EXPECT_LT(third.lower(), third.upper());
    EXPECT_TRUE(encloses(third, 1.0L / 3.0L));
    EXPECT_GT(third.width(), 0.0);
}

TEST(Interval, DivisionByIntervalContainingZeroIsEntire) {
    EXPECT_EQ(Interval(1.0, 2.0) / Interval(-1.0, 1.0), Interval::entire());
    EXPECT_EQ(Interval(1.0, 2.0) / Interval(0.0, 1.0), Interval::entire());
    EXPECT_EQ(Interval(1.0, 2.0) / 0.0, Interval::entire());
}

TEST(Interval, SpecialCases) {
    const Interval zero(0.0);
    const Interval prod = Interval::entire() * zero;
    EXPECT_FALSE(std::isnan(prod.lower()));
    EXPECT_TRUE(prod.contains(0.0));
    EXPECT_TRUE(Interval::empty_set().is_empty());
    EXPECT_TRUE((Interval::empty_set() + Interval(1.0)).is_empty());
    EXPECT_TRUE(sqrt(Interval(-2.0, -1.0)).is_empty());
    const Interval s = sqrt(Interval(-1.0, 4.0));
    EXPECT_EQ(s.lower(), 0.0);
    EXPECT_TRUE(s.contains(2.0));
    const Interval e = Interval::from_value_and_error(1.0, 0.5);
    EXPECT_TRUE(e.contains(Interval(0.5, 1.5)));
    EXPECT_EQ(Interval(2.0, 1.0).width(), 0.0);
    EXPECT_TRUE(Interval(0.0, 3.0).contains(Interval(1.0, 2.0)));
    EXPECT_FALSE(Interval(0.0, 3.0).contains(Interval(1.0, 4.0)));
    const double big = std::numeric_limits<double>::max();
    EXPECT_EQ((Interval(big) + Interval(big)).upper(),
              std::numeric_limits<double>::infinity());
    EXPECT_EQ(hull(Interval(0.0, 1.0), Interval(3.0, 4.0)), Interval(0.0, 4.0));
    EXPECT_TRUE(intersect(Interval(0.0, 1.0), Interval(3.0, 4.0)).is_empty());
}

// next_up / next_down agree bit for bit with std::nextafter towards +-inf.
void expect_next_matches(double v) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const double up = std::nextafter(v, inf), down = std::nextafter(v, -inf);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(next_up(v)), std::bit_cast<std::uint64_t>(up))
        << v;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(next_down(v)),
              std::bit_cast<std::uint64_t>(down))
        << v;
}

TEST(Interval, NextUpDownMatchNextafter) {
    using L = std::numeric_limits<double>;
    const double specials[] = {0.0,          -0.0,         L::denorm_min(), -L::denorm_min(),
                               L::min(),     -L::min(),    L::max(),        -L::max(),
                               L::infinity(), -L::infinity(), 1.0,          -1.0,
                               L::min() - L::denorm_min(), -(L::min() - L::denorm_min()),
                               2.0 * L::denorm_min(), L::epsilon()};
    for (double v : specials) expect_next_matches(v);
    std::mt19937_64 rng(7);
    for (int i = 0; i < 20000; ++i) {
        // Random bit patterns cover subnormals and every exponent; skip NaNs.
        const double v = std::bit_cast<double>(rng());
        if (!std::isnan(v)) expect_next_matches(v);
        expect_next_matches(random_value(rng));
    }
    EXPECT_TRUE(std::isnan(next_up(L::quiet_NaN())));
    EXPECT_TRUE(std::isnan(next_down(L::quiet_NaN())));
}

}  // namespace
}  // namespace caustics::math

namespace caustics::math {
namespace {

// The product as first written (every product with the 0 * inf = 0 convention, then
// min / max, then one ulp outward): the reference the fast paths of operator* must
// reproduce bit for bit.
Interval reference_product(const Interval& a, const Interval& b) {
    if (a.is_empty() || b.is_empty()) return Interval::empty_set();
    auto mul0 = [](double x, double y) { return (x == 0.0 || y == 0.0) ? 0.0 : x * y; };
    const double p[4] = {mul0(a.lower(), b.lower()), mul0(a.lower(), b.upper()),
                         mul0(a.upper(), b.lower()), mul0(a.upper(), b.upper())};
    return {next_down(std::min({p[0], p[1], p[2], p[3]})),
            next_up(std::max({p[0], p[1], p[2], p[3]}))};
}

bool same_bits(const Interval& x, const Interval& y) {
    return std::bit_cast<std::uint64_t>(x.lower()) == std::bit_cast<std::uint64_t>(y.lower()) &&
           std::bit_cast<std::uint64_t>(x.upper()) == std::bit_cast<std::uint64_t>(y.upper());
}

// Endpoints drawn from finite values and the special ones (+-0, +-inf, NaN, extremes).
double endpoint(std::mt19937_64& rng) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const double specials[] = {0.0, -0.0, inf, -inf, std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::max(),
                               std::numeric_limits<double>::denorm_min(), 1.0, -1.0};
    std::uniform_int_distribution<int> pick(0, 14);
    const int k = pick(rng);
    return k < 9 ? specials[k] : random_value(rng);
}

TEST(Interval, FastProductsMatchTheReferenceBitForBit) {
    std::mt19937_64 rng(20261221);
    for (int i = 0; i < 200000; ++i) {
        double a0 = endpoint(rng), a1 = endpoint(rng), b0 = endpoint(rng), b1 = endpoint(rng);
        if (i % 4 != 0) {  // mostly ordered (non-empty) intervals
            if (a0 > a1) std::swap(a0, a1);
            if (b0 > b1) std::swap(b0, b1);
        }
        const Interval a(a0, a1), b(b0, b1);
        const Interval ref = reference_product(a, b);
        const Interval got = a * b;
        ASSERT_TRUE(same_bits(got, ref) || (got.is_empty() && ref.is_empty()))
            << "[" << a0 << ", " << a1 << "] * [" << b0 << ", " << b1 << "]: got ["
            << got.lower() << ", " << got.upper() << "], reference [" << ref.lower() << ", "
            << ref.upper() << "]";
        // The scalar forms against the product with the point interval.
        const Interval scalar_ref = reference_product(a, Interval(b0));
        const Interval right = a * b0, left = b0 * a;
        ASSERT_TRUE(same_bits(right, scalar_ref) || (right.is_empty() && scalar_ref.is_empty()))
            << "[" << a0 << ", " << a1 << "] * " << b0 << ": got [" << right.lower() << ", "
            << right.upper() << "]";
        ASSERT_TRUE(same_bits(left, right) || (left.is_empty() && right.is_empty()));
    }
}

}  // namespace
}  // namespace caustics::math
