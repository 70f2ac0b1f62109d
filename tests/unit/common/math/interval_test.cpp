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
