// SPDX-License-Identifier: Apache-2.0
// Differential test of the two-variable fast path (math::detail::P2, poly2.h) against the
// generic Polynomial code: on seeded random inputs, every P2 operation must give the same
// bits as the generic operation (coefficients, degrees and error bound, compared with
// memcmp), since the reflection chain (chain_polynomials.cpp, box_analysis.cpp) runs on
// P2 while the rest of the bounder and its tests assume the generic results.
#include "common/math/poly2.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "common/math/bernstein.h"
#include "tests/unit/common/math/random_polynomial.h"

namespace caustics::math {
namespace {

using detail::P2;
using testing::random_polynomial;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

std::string hex(double x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%a", x);
    return buf;
}

// Same degrees, the same coefficient bits and the same error-bound bits.
::testing::AssertionResult same(const P2& f, const Polynomial& g) {
    if (g.num_vars() != 2 || f.ds != g.degree(0) || f.dt != g.degree(1))
        return ::testing::AssertionFailure()
               << "degrees (" << f.ds << ", " << f.dt << ") vs (" << g.degree(0) << ", "
               << (g.num_vars() == 2 ? g.degree(1) : -1) << ")";
    const auto c = g.coefficients();
    for (int i = 0; i < f.size(); ++i)
        if (!same_bits(f.c[i], c[static_cast<std::size_t>(i)]))
            return ::testing::AssertionFailure()
                   << "coefficient " << i << ": P2 " << hex(f.c[i]) << ", generic "
                   << hex(c[static_cast<std::size_t>(i)]);
    if (!same_bits(f.err, g.error_bound()))
        return ::testing::AssertionFailure()
               << "error bound: P2 " << hex(f.err) << ", generic " << hex(g.error_bound());
    // The cached l1 norm, where set, is the value a recomputation gives.
    if (f.l1 >= 0.0 && !same_bits(f.l1, detail::p2_l1(f.c, f.size())))
        return ::testing::AssertionFailure()
               << "cached l1 " << hex(f.l1) << " vs " << hex(detail::p2_l1(f.c, f.size()));
    return ::testing::AssertionSuccess();
}

::testing::AssertionResult same(const BernsteinPoly& f, const BernsteinPoly& g) {
    if (f.num_vars() != g.num_vars() || f.degrees() != g.degrees())
        return ::testing::AssertionFailure() << "Bernstein shapes differ";
    const auto a = f.coefficients(), b = g.coefficients();
    if (a.size() != b.size() || std::memcmp(a.data(), b.data(), a.size_bytes()) != 0)
        return ::testing::AssertionFailure() << "Bernstein coefficients differ";
    if (!same_bits(f.error_bound(), g.error_bound()))
        return ::testing::AssertionFailure()
               << "Bernstein error bound: " << hex(f.error_bound()) << " vs "
               << hex(g.error_bound());
    const Interval ra = f.coefficient_range(), rb = g.coefficient_range();
    if (!same_bits(ra.lower(), rb.lower()) || !same_bits(ra.upper(), rb.upper()))
        return ::testing::AssertionFailure() << "Bernstein ranges differ";
    return ::testing::AssertionSuccess();
}

// A random two-variable polynomial of degrees <= max_deg with a random input error bound
// (zero one time in four), as a generic Polynomial and the same as a P2.
struct Pair {
    Polynomial g;
    P2 f;
};

Pair random_pair(std::mt19937_64& rng, int max_deg, double spread = 3.0) {
    Polynomial g = random_polynomial(rng, 2, max_deg, spread);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (u(rng) < 0.75)
        g.add_error_bound(std::pow(10.0, -16.0 + 4.0 * u(rng)));
    P2 f = detail::p2_from(g);
    return {std::move(g), f};
}

TEST(Poly2Differential, ConversionsAreExactCopies) {
    std::mt19937_64 rng(201);
    for (int trial = 0; trial < 500; ++trial) {
        const Pair p = random_pair(rng, detail::k_p2_max_degree);
        ASSERT_TRUE(same(p.f, p.g)) << "p2_from, trial " << trial;
        const Polynomial back = detail::p2_to(p.f);
        ASSERT_TRUE(same(p.f, back)) << "p2_to, trial " << trial;
    }
}

TEST(Poly2Differential, SumsAndDifferences) {
    std::mt19937_64 rng(202);
    for (int trial = 0; trial < 3000; ++trial) {
        const Pair a = random_pair(rng, 12);
        // Half the trials with b of a's shape (the same-shape loop), half of any shape.
        const Pair b = trial % 2 == 0 ? [&] {
            Pair r = random_pair(rng, 12);
            Polynomial g(2, a.g.degrees());
            std::uniform_real_distribution<double> u(-1.0, 1.0);
            for (double& c : g.coefficients()) c = u(rng) * 100.0;
            g.add_error_bound(r.g.error_bound() + 1e-17);
            return Pair{g, detail::p2_from(g)};
        }() : random_pair(rng, 12);
        ASSERT_TRUE(same(a.f + b.f, a.g + b.g)) << "a + b, trial " << trial;
        ASSERT_TRUE(same(a.f - b.f, a.g - b.g)) << "a - b, trial " << trial;
        ASSERT_TRUE(same(-a.f, -a.g)) << "-a, trial " << trial;
    }
}

TEST(Poly2Differential, Products) {
    std::mt19937_64 rng(203);
    for (int trial = 0; trial < 3000; ++trial) {
        const Pair a = random_pair(rng, 6), b = random_pair(rng, 6);
        ASSERT_TRUE(same(a.f * b.f, a.g * b.g)) << "a * b, trial " << trial;
        ASSERT_TRUE(same(b.f * a.f, b.g * a.g)) << "b * a, trial " << trial;
    }
}

// Products whose rows of b end in zeros (the triangular supports of the bounder, where
// the fast path skips the trailing zeros), with signed zeros and very small or very
// large coefficients (underflow to subnormals and zero, overflow to infinity).
TEST(Poly2Differential, ProductsWithZerosSubnormalsAndOverflow) {
    std::mt19937_64 rng(204);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::size_t overflowed = 0, subnormal = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        Pair a = random_pair(rng, 6, 160.0), b = random_pair(rng, 6, 160.0);
        for (Pair* p : {&a, &b}) {
            const int w = p->g.degree(1) + 1;
            auto c = p->g.coefficients();
            for (std::size_t i = 0; i < c.size(); ++i) {
                const int i0 = static_cast<int>(i) / w, i1 = static_cast<int>(i) % w;
                if (i0 + i1 > p->g.degree(0) || u(rng) < 0.1)  // triangular support
                    c[i] = u(rng) < 0.5 ? 0.0 : -0.0;
            }
            p->f = detail::p2_from(p->g);
        }
        const P2 r = a.f * b.f;
        ASSERT_TRUE(same(r, a.g * b.g)) << "a * b, trial " << trial;
        for (int i = 0; i < r.size(); ++i) {
            overflowed += std::isinf(r.c[i]) ? 1 : 0;
            subnormal += std::fpclassify(r.c[i]) == FP_SUBNORMAL ? 1 : 0;
        }
    }
    EXPECT_GT(overflowed, 0u);  // the cases named above did occur
    EXPECT_GT(subnormal, 0u);
}

// Non-finite coefficients (the generic code then skips the zero b_J explicitly).
TEST(Poly2Differential, ProductsWithNonFiniteCoefficients) {
    std::mt19937_64 rng(205);
    const double inf = std::numeric_limits<double>::infinity();
    for (int trial = 0; trial < 1000; ++trial) {
        Pair a = random_pair(rng, 5), b = random_pair(rng, 5);
        auto c = a.g.coefficients();
        c[rng() % c.size()] = trial % 2 == 0 ? inf : -inf;
        a.f = detail::p2_from(a.g);
        ASSERT_TRUE(same(a.f * b.f, a.g * b.g)) << "a * b, trial " << trial;
        ASSERT_TRUE(same(b.f * a.f, b.g * a.g)) << "b * a, trial " << trial;
    }
}

TEST(Poly2Differential, ScalarOperationsAndErrorBound) {
    std::mt19937_64 rng(206);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 3000; ++trial) {
        Pair a = random_pair(rng, 12);
        const double s = u(rng) * std::pow(10.0, 3.0 * u(rng));
        ASSERT_TRUE(same(a.f * s, a.g * s)) << "a * s, trial " << trial;
        ASSERT_TRUE(same(a.f + s, a.g + s)) << "a + s, trial " << trial;
        ASSERT_TRUE(same(a.f - s, a.g - s)) << "a - s, trial " << trial;
        const double e = std::fabs(s) * 1e-15;
        detail::p2_add_error(a.f, e);
        a.g.add_error_bound(e);
        ASSERT_TRUE(same(a.f, a.g)) << "add error, trial " << trial;
    }
}

TEST(Poly2Differential, DerivativesAndEvaluation) {
    std::mt19937_64 rng(207);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 3000; ++trial) {
        const Pair a = random_pair(rng, 12);
        for (int var = 0; var < 2; ++var)
            ASSERT_TRUE(same(detail::p2_derivative(a.f, var), a.g.derivative(var)))
                << "d/dx" << var << ", trial " << trial;
        const double x[2] = {u(rng), u(rng)};
        const double ours = detail::p2_evaluate(a.f, x[0], x[1]);
        const double theirs = a.g.evaluate(x);
        ASSERT_TRUE(same_bits(ours, theirs))
            << "evaluate, trial " << trial << ": " << hex(ours) << " vs " << hex(theirs);
        const double mid[2] = {0.5, 0.5};
        ASSERT_TRUE(same_bits(detail::p2_evaluate(a.f, 0.5, 0.5), a.g.evaluate(mid)));
    }
}

TEST(Poly2Differential, BernsteinConversionAtOwnAndElevatedDegrees) {
    std::mt19937_64 rng(208);
    for (int trial = 0; trial < 2000; ++trial) {
        const Pair a = random_pair(rng, 12);
        ASSERT_TRUE(same(detail::p2_to_bernstein(a.f), to_bernstein(a.g))) << "trial " << trial;
        Degrees d{};
        d[0] = a.f.ds + static_cast<int>(rng() % 25);
        d[1] = a.f.dt + static_cast<int>(rng() % 25);
        ASSERT_TRUE(same(detail::p2_to_bernstein(a.f, d[0], d[1]), to_bernstein(a.g, d)))
            << "elevated to (" << d[0] << ", " << d[1] << "), trial " << trial;
    }
}

// Random programs: the operation sequences of the reflection chain (dot products,
// scalings, differences, the D3 = q (p_s w_t - p_t w_s) + ... Jacobian and products of
// those) mixed at random over a pool of values, compared after every step. This also
// exercises the l1 norms the fast path caches along the way.
TEST(Poly2Differential, RandomProgramsAgreeStepByStep) {
    std::mt19937_64 rng(209);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::size_t steps = 0;
    for (int program = 0; program < 300; ++program) {
        std::vector<Pair> pool;
        for (int k = 0; k < 4; ++k) pool.push_back(random_pair(rng, 1, 1.0));
        for (int step = 0; step < 40; ++step) {
            const Pair& a = pool[rng() % pool.size()];
            const Pair& b = pool[rng() % pool.size()];
            Pair r{a.g, a.f};
            switch (rng() % 8) {
                case 0: r = {a.g + b.g, a.f + b.f}; break;
                case 1: r = {a.g - b.g, a.f - b.f}; break;
                case 2:
                    if (a.f.ds + b.f.ds > detail::k_p2_max_degree ||
                        a.f.dt + b.f.dt > detail::k_p2_max_degree)
                        continue;
                    r = {a.g * b.g, a.f * b.f};
                    break;
                case 3: {
                    const double s = u(rng) * 4.0;
                    r = {a.g * s, a.f * s};
                    break;
                }
                case 4: {
                    const double s = u(rng);
                    r = {a.g - s, a.f - s};
                    break;
                }
                case 5: r = {-a.g, -a.f}; break;
                case 6: {
                    const int var = static_cast<int>(rng() % 2);
                    r = {a.g.derivative(var), detail::p2_derivative(a.f, var)};
                    break;
                }
                default: {  // a . b over three components, as dot() of chain_polynomials
                    const Pair& c = pool[rng() % pool.size()];
                    if (std::max({a.f.ds, b.f.ds, c.f.ds}) * 2 > detail::k_p2_max_degree ||
                        std::max({a.f.dt, b.f.dt, c.f.dt}) * 2 > detail::k_p2_max_degree)
                        continue;
                    r = {a.g * b.g + b.g * c.g + c.g * a.g, a.f * b.f + b.f * c.f + c.f * a.f};
                    break;
                }
            }
            ASSERT_TRUE(same(r.f, r.g)) << "program " << program << ", step " << step;
            ASSERT_TRUE(same(detail::p2_to_bernstein(r.f), to_bernstein(r.g)))
                << "program " << program << ", step " << step;
            ++steps;
            pool.push_back(std::move(r));
        }
    }
    EXPECT_GT(steps, 6000u);  // the programs did run
}

// The box-analysis Jacobian numerator D3 (box_analysis.cpp) on random receiver-map-like
// inputs of the reflection chain's degrees (numerators and denominator of degree 3 to 4).
TEST(Poly2Differential, JacobianNumeratorD3) {
    std::mt19937_64 rng(210);
    for (int trial = 0; trial < 500; ++trial) {
        const Pair p = random_pair(rng, 4), w = random_pair(rng, 4), q = random_pair(rng, 4);
        const Polynomial p_s = p.g.derivative(0), p_t = p.g.derivative(1);
        const Polynomial w_s = w.g.derivative(0), w_t = w.g.derivative(1);
        const Polynomial q_s = q.g.derivative(0), q_t = q.g.derivative(1);
        const Polynomial d3 = q.g * (p_s * w_t - p_t * w_s) + w.g * (p_t * q_s - p_s * q_t) +
                              p.g * (q_t * w_s - q_s * w_t);
        const P2 fp_s = detail::p2_derivative(p.f, 0), fp_t = detail::p2_derivative(p.f, 1);
        const P2 fw_s = detail::p2_derivative(w.f, 0), fw_t = detail::p2_derivative(w.f, 1);
        const P2 fq_s = detail::p2_derivative(q.f, 0), fq_t = detail::p2_derivative(q.f, 1);
        const P2 fd3 = q.f * (fp_s * fw_t - fp_t * fw_s) + w.f * (fp_t * fq_s - fp_s * fq_t) +
                       p.f * (fq_t * fw_s - fq_s * fw_t);
        ASSERT_TRUE(same(fd3, d3)) << "trial " << trial;
        ASSERT_TRUE(same(detail::p2_to_bernstein(fd3), to_bernstein(d3))) << "trial " << trial;
        const P2 fq3 = q.f * q.f * q.f;
        ASSERT_TRUE(same(fq3, q.g * q.g * q.g)) << "trial " << trial;
    }
}

}  // namespace
}  // namespace caustics::math
