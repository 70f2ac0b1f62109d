// SPDX-License-Identifier: Apache-2.0
// Enclosure property of the first-order Taylor models (common/math/taylor1.h) used by the
// two-bounce bounder: for random models x = c + a s + b t + e (s, t in [-1, 1],
// |e| <= r) and random points of them, f(point value) must lie within the result model
// at the same (s, t): |f(x) - (c' + a' s + b' t)| <= r'. Seeded; each case counts what
// it checked, and the square-root case also counts how often the chord form was chosen
// (its ranges reach down near 0, where the tangent form is loose).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "common/math/taylor1.h"

namespace caustics::math {
namespace {

struct Point {
    double s, t, e;
};

double value_at(const Taylor1& m, const Point& p) { return m.c + m.a * p.s + m.b * p.t + p.e; }

bool encloses(const Taylor1& m, const Point& p, double truth) {
    const double lin = m.c + m.a * p.s + m.b * p.t;
    // The check itself is rounded: allow a few ulps of the magnitudes involved.
    const double slack =
        8.0 * 2.2e-16 * (std::fabs(m.c) + std::fabs(m.a) + std::fabs(m.b) + std::fabs(truth));
    return std::fabs(truth - lin) <= m.r + slack;
}

Taylor1 random_model(std::mt19937_64& rng, double lo, double hi) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    // Range [lo', hi'] inside [lo, hi]: centre, split of the radius into a, b, r.
    const double x0 = lo + (hi - lo) * u(rng), x1 = lo + (hi - lo) * u(rng);
    const double c = 0.5 * (x0 + x1), rad = 0.5 * std::fabs(x1 - x0);
    const double wa = u(rng), wb = u(rng), wr = 0.2 * u(rng);
    const double sum = wa + wb + wr + 1e-300;
    return Taylor1{c, rad * wa / sum * (u(rng) < 0.5 ? -1 : 1),
                   rad * wb / sum * (u(rng) < 0.5 ? -1 : 1), rad * wr / sum, false};
}

Point random_point(std::mt19937_64& rng, const Taylor1& m) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    return Point{u(rng), u(rng), m.r * u(rng)};
}

TEST(Taylor1, RootEnclosesTheSquareRootIncludingNearZero) {
    std::mt19937_64 rng(11);
    std::size_t checked = 0, chord = 0;
    for (int k = 0; k < 20000; ++k) {
        // Half the models have ranges close to 0 (grazing refraction: beta -> 0).
        const double hi = k % 2 ? 1.0 : 1e-3;
        const Taylor1 x = random_model(rng, 0.0, hi);
        const Taylor1 y = root(x);
        ASSERT_FALSE(y.empty);
        const Interval rg = range(x);
        if (rg.lower() > 0.0) {
            const double f = std::sqrt(x.c);
            const double f2 = 0.25 / (rg.lower() * std::sqrt(rg.lower()));
            const double m = std::fabs(x.a) + std::fabs(x.b) + x.r;
            chord += y.r < 0.5 / f * x.r + 0.5 * f2 * m * m * 0.999;  // beat the tangent
        }
        for (int p = 0; p < 8; ++p) {
            const Point pt = random_point(rng, x);
            const double v = value_at(x, pt);
            if (!(v >= 0.0))
                continue;  // sqrt undefined there (not an admissible point)
            ASSERT_TRUE(encloses(y, pt, std::sqrt(v)))
                << "x = " << x.c << " + " << x.a << " s + " << x.b << " t +- " << x.r
                << " at " << v << ": model " << y.c << " " << y.a << " " << y.b << " +- "
                << y.r;
            ++checked;
        }
    }
    EXPECT_GT(checked, 100000u);
    EXPECT_GT(chord, 1000u) << "the chord form was (almost) never chosen";
    std::printf("[taylor1] %zu checks, chord form chosen in %zu models\n", checked, chord);
}

TEST(Taylor1, ProductAndReciprocalEnclose) {
    std::mt19937_64 rng(12);
    std::size_t checked = 0;
    for (int k = 0; k < 20000; ++k) {
        const Taylor1 x = random_model(rng, -2.0, 3.0);
        // Divisor ranges of either sign, some close to 0 (the chord form of 1 / x).
        const Taylor1 y = k % 3 == 0   ? random_model(rng, 0.05, 2.0)
                          : k % 3 == 1 ? random_model(rng, 1e-4, 0.1)
                                       : random_model(rng, -0.1, -1e-4);
        const Taylor1 prod = x * y, quot = x / y;
        for (int p = 0; p < 8; ++p) {
            std::uniform_real_distribution<double> u(-1.0, 1.0);
            const double s = u(rng), t = u(rng);
            const Point px{s, t, x.r * u(rng)}, py{s, t, y.r * u(rng)};
            const double vx = value_at(x, px), vy = value_at(y, py);
            const Point q{s, t, 0.0};
            ASSERT_TRUE(encloses(prod, q, vx * vy));
            ASSERT_TRUE(encloses(quot, q, vx / vy));
            ++checked;
        }
    }
    EXPECT_GT(checked, 100000u);
}

}  // namespace
}  // namespace caustics::math
