// SPDX-License-Identifier: Apache-2.0
// Tests for upward double -> float narrowing and upward double addition.
#include "common/table/rounding.h"

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace caustics::table {
namespace {

constexpr double k_inf = std::numeric_limits<double>::infinity();
constexpr float k_inf_f = std::numeric_limits<float>::infinity();

// A random double with a random 52-bit mantissa and exponent in [lo, hi].
double random_double(std::mt19937_64& rng, int lo, int hi) {
    std::uniform_int_distribution<int> exponent(lo, hi);
    double mantissa = 1.0 + std::ldexp(static_cast<double>(rng() >> 12), -52);
    double sign = (rng() & 1) ? -1.0 : 1.0;
    return sign * std::ldexp(mantissa, exponent(rng));
}

TEST(RoundUpToFloat, SmallestFloatNotBelowRandomDoubles) {
    for (std::uint64_t trial = 0; trial < 200000; ++trial) {
        std::mt19937_64 rng(trial);
        // Exponents from deep float subnormals to beyond FLT_MAX.
        double d = random_double(rng, -170, 140);
        float f = round_up_to_float(d);
        ASSERT_GE(static_cast<double>(f), d) << "trial " << trial << " d=" << d;
        if (d > static_cast<double>(FLT_MAX)) {
            ASSERT_EQ(f, k_inf_f) << "trial " << trial;
        } else if (d >= -static_cast<double>(FLT_MAX)) {
            float below = std::nextafter(f, -k_inf_f);
            ASSERT_LT(static_cast<double>(below), d) << "trial " << trial << " d=" << d;
        } else {
            ASSERT_EQ(f, -FLT_MAX) << "trial " << trial;
        }
    }
}

TEST(RoundUpToFloat, ExactFloatsUnchanged) {
    for (std::uint64_t trial = 0; trial < 100000; ++trial) {
        std::mt19937_64 rng(trial);
        auto f = std::bit_cast<float>(static_cast<std::uint32_t>(rng()));
        if (!std::isfinite(f))
            continue;
        float r = round_up_to_float(static_cast<double>(f));
        ASSERT_EQ(std::bit_cast<std::uint32_t>(r), std::bit_cast<std::uint32_t>(f))
            << "trial " << trial;
    }
}

TEST(RoundUpToFloat, InfinityOverflowAndSpecials) {
    EXPECT_EQ(round_up_to_float(k_inf), k_inf_f);
    EXPECT_EQ(round_up_to_float(-k_inf), -k_inf_f);
    EXPECT_EQ(round_up_to_float(static_cast<double>(FLT_MAX)), FLT_MAX);
    EXPECT_EQ(round_up_to_float(std::nextafter(static_cast<double>(FLT_MAX), k_inf)),
              k_inf_f);
    EXPECT_EQ(round_up_to_float(1e300), k_inf_f);
    EXPECT_EQ(round_up_to_float(DBL_MAX), k_inf_f);
    EXPECT_EQ(round_up_to_float(-1e300), -FLT_MAX);
    EXPECT_TRUE(std::isnan(round_up_to_float(std::nan(""))));
    EXPECT_EQ(round_up_to_float(0.0), 0.0f);
    EXPECT_EQ(round_up_to_float(DBL_MIN), std::numeric_limits<float>::denorm_min());
    EXPECT_EQ(round_up_to_float(0.1), 0.1f); // (float)0.1 is above 0.1
    EXPECT_EQ(round_up_to_float(1.0 + 0x1p-40), std::nextafter(1.0f, 2.0f));
    EXPECT_EQ(round_up_to_float(1.0 - 0x1p-40), 1.0f);
}

TEST(AddRoundUp, NeverBelowExactSum) {
    for (std::uint64_t trial = 0; trial < 200000; ++trial) {
        std::mt19937_64 rng(trial);
        // Exponents within 10 of each other: the long double (64-bit mantissa) sum is
        // then exact and serves as the oracle.
        std::uniform_int_distribution<int> base(-1000, 1000);
        int e = base(rng);
        double a = std::abs(random_double(rng, e, e));
        double b = std::abs(random_double(rng, e - 10, e));
        long double exact = static_cast<long double>(a) + static_cast<long double>(b);
        double s = add_round_up(a, b);
        ASSERT_GE(static_cast<long double>(s), exact) << "trial " << trial;
        ASSERT_LT(static_cast<long double>(std::nextafter(s, 0.0)), exact)
            << "trial " << trial;
    }
}

TEST(AddRoundUp, TinyTermsStillCount) {
    double s = 1.0;
    s = add_round_up(s, 0x1p-60);
    EXPECT_GT(s, 1.0);
    EXPECT_EQ(add_round_up(1.0, 2.0), 3.0);
    EXPECT_EQ(add_round_up(k_inf, 1.0), k_inf);
    EXPECT_EQ(add_round_up(DBL_MAX, DBL_MAX), k_inf);
    EXPECT_EQ(add_round_up(0.0, 0.0), 0.0);
}

} // namespace
} // namespace caustics::table
