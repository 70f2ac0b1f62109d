// SPDX-License-Identifier: Apache-2.0
// Tests for CellSampler: exact enumeration of the bins, chi-square frequencies, the
// Horvitz-Thompson estimator, gamma modes and edge cases.
#include "common/table/cell_sampler.h"

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace caustics::table {
namespace {

constexpr double k_inf = std::numeric_limits<double>::infinity();
// The table's "no finite bound" value (k_unbounded, common/bounds/bound_params.h).
constexpr float k_flt_max = FLT_MAX;

// Family-wise significance of every statistical test here (Sidak-corrected per test).
constexpr double k_alpha = 1e-3;

std::vector<std::uint32_t> iota_ids(std::size_t n) {
    std::vector<std::uint32_t> ids(n);
    std::iota(ids.begin(), ids.end(), 100u);
    return ids;
}

CellSampler make_sampler(const std::vector<float>& bounds, GammaChoice choice) {
    std::vector<std::uint32_t> ids = iota_ids(bounds.size());
    return CellSampler(bounds, ids, {}, choice);
}

// A 53-bit uniform in [0, 1).
double uniform(std::mt19937_64& rng) {
    return static_cast<double>(rng() >> 11) * 0x1p-53;
}

// Regularized upper incomplete gamma Q(a, x) (series / continued fraction, Numerical
// Recipes 6.2), for chi-square p-values: p = Q(df / 2, chi2 / 2).
double gamma_q(double a, double x) {
    if (x <= 0)
        return 1;
    const double gln = std::lgamma(a);
    if (x < a + 1) {
        double ap = a, sum = 1 / a, del = sum;
        for (int n = 0; n < 1000; ++n) {
            ap += 1;
            del *= x / ap;
            sum += del;
            if (std::abs(del) < std::abs(sum) * 1e-15)
                break;
        }
        return 1 - sum * std::exp(-x + a * std::log(x) - gln);
    }
    double b = x + 1 - a, c = 1 / DBL_MIN, d = 1 / b, h = d;
    for (int i = 1; i < 1000; ++i) {
        double an = -i * (i - a);
        b += 2;
        d = an * d + b;
        if (std::abs(d) < DBL_MIN)
            d = DBL_MIN;
        c = b + an / c;
        if (std::abs(c) < DBL_MIN)
            c = DBL_MIN;
        d = 1 / d;
        double del = d * c;
        h *= del;
        if (std::abs(del - 1) < 1e-15)
            break;
    }
    return std::exp(-x + a * std::log(x) - gln) * h;
}

double sidak(double alpha, std::size_t tests) {
    return 1 - std::pow(1 - alpha, 1.0 / static_cast<double>(tests));
}

// Bin index of every entry (SIZE_MAX for entries in no bin).
std::vector<std::size_t> bin_of(const CellSampler& s) {
    std::vector<std::size_t> out(s.size(), SIZE_MAX);
    for (std::size_t b = 0; b < s.bin_count(); ++b)
        for (std::size_t z = s.bin_begin(b); z < s.bin_begin(b + 1); ++z)
            out[s.bin_member(z)] = b;
    return out;
}

// Checks the bin invariants every sampler must satisfy.
void expect_valid_bins(const CellSampler& s) {
    double expected = 0;
    std::size_t members = 0;
    for (std::size_t b = 0; b < s.bin_count(); ++b) {
        double sum = 0;
        ASSERT_LT(s.bin_begin(b), s.bin_begin(b + 1)) << "empty bin " << b;
        for (std::size_t z = s.bin_begin(b); z < s.bin_begin(b + 1); ++z) {
            double p = s.probability(s.bin_member(z));
            EXPECT_GT(p, 0);
            sum += p;
            ++members;
        }
        EXPECT_LE(s.bin_total(b), 1.0);
        EXPECT_NEAR(s.bin_total(b), sum, 1e-15);
        expected += sum;
    }
    std::size_t positive = 0;
    for (std::size_t k = 0; k < s.size(); ++k)
        positive += s.probability(k) > 0;
    EXPECT_EQ(members, positive);
    EXPECT_NEAR(s.expected_samples(), expected, 1e-12 * std::max(1.0, expected));
}

// The outcome intervals of bin b: member z owns [lo[z], hi[z]), found by probing draw
// (interval ends are the stored prefix sums, recovered from the probabilities).
struct Outcome {
    double lo, hi;
    std::int64_t entry; // -1: nothing selected
};

std::vector<Outcome> bin_outcomes(const CellSampler& s, std::size_t b) {
    std::vector<Outcome> out;
    double lo = 0;
    for (std::size_t z = s.bin_begin(b); z < s.bin_begin(b + 1); ++z) {
        double hi = z + 1 == s.bin_begin(b + 1) ? s.bin_total(b)
                                                : lo + s.probability(s.bin_member(z));
        out.push_back({lo, hi, s.bin_member(z)});
        lo = hi;
    }
    if (lo < 1)
        out.push_back({lo, 1.0, -1});
    return out;
}

// Draws with bin b's uniform u and the other bins' uniforms at 1 - 2^-53; returns the
// entry selected from bin b, or -1.
std::int64_t probe(const CellSampler& s, std::size_t b, double u) {
    std::vector<double> us(s.bin_count(), 1 - 0x1p-53);
    us[b] = u;
    std::vector<Selected> sel;
    s.draw(us.data(), &sel);
    const std::vector<std::size_t> bins = bin_of(s);
    for (const Selected& x : sel)
        if (bins[x.entry] == b)
            return x.entry;
    return -1;
}

TEST(CellSampler, ExactEnumerationOfSmallCells) {
    // Fixed gamma 1, so P = B; bins of 1 to 4 members. Every outcome of every bin is
    // probed at both ends, then all combinations are enumerated with their exact
    // probabilities (interval lengths).
    const std::vector<std::vector<float>> cells = {
        {0.3f, 0.2f, 0.1f},                        // {.1 .2 .3}
        {0.6f, 0.5f, 0.45f, 0.3f, 0.2f, 0.1f},     // {.1 .2 .3} {.45 .5} {.6}
        {0.9f, 0.25f, 0.25f, 0.25f, 0.25f, 0.05f}, // {.05 .25 .25 .25} {.25} {.9}
        {1.0f, 0.7f, 0.5f, 0.5f, 0.125f, 0.125f},  // {.125 .125 .5} {.5} {.7} {1}
    };
    for (const std::vector<float>& bounds : cells) {
        CellSampler s = make_sampler(bounds, {GammaChoice::fixed, 1.0});
        expect_valid_bins(s);
        ASSERT_LE(s.bin_count(), 4u);
        std::vector<std::size_t> bins = bin_of(s);
        // Every outcome interval maps to its member at both ends.
        std::vector<std::vector<Outcome>> outcomes;
        for (std::size_t b = 0; b < s.bin_count(); ++b) {
            outcomes.push_back(bin_outcomes(s, b));
            for (const Outcome& o : outcomes.back()) {
                EXPECT_EQ(probe(s, b, o.lo), o.entry) << "bin " << b << " u=" << o.lo;
                EXPECT_EQ(probe(s, b, std::nextafter(o.hi, 0.0)), o.entry);
            }
        }
        // Enumerate all combinations of outcomes: marginals, joints, HT expectation.
        const std::size_t n = s.size();
        std::vector<double> marginal(n, 0), joint(n * n, 0);
        std::vector<double> f(n);
        for (std::size_t k = 0; k < n; ++k)
            f[k] = 0.37 * bounds[k] * static_cast<double>(k + 1) / static_cast<double>(n);
        double ht_mean = 0, total_probability = 0;
        std::vector<std::size_t> pick(s.bin_count(), 0);
        while (true) {
            double prob = 1;
            std::vector<double> us(s.bin_count());
            for (std::size_t b = 0; b < s.bin_count(); ++b) {
                const Outcome& o = outcomes[b][pick[b]];
                prob *= o.hi - o.lo;
                us[b] = 0.5 * (o.lo + o.hi);
            }
            std::vector<Selected> sel;
            s.draw(us.data(), &sel);
            double ht = 0;
            for (const Selected& a : sel) {
                marginal[a.entry] += prob;
                ht += f[a.entry] / a.probability;
                EXPECT_EQ(a.tuple, 100 + a.entry);
                EXPECT_EQ(a.tuple2, k_no_tuple);
                for (const Selected& c : sel)
                    if (a.entry != c.entry)
                        joint[a.entry * n + c.entry] += prob;
            }
            ht_mean += prob * ht;
            total_probability += prob;
            std::size_t b = 0;
            while (b < pick.size() && ++pick[b] == outcomes[b].size())
                pick[b++] = 0;
            if (b == pick.size())
                break;
        }
        EXPECT_NEAR(total_probability, 1, 1e-14);
        for (std::size_t a = 0; a < n; ++a) {
            EXPECT_NEAR(marginal[a], s.probability(a), 1e-15) << "entry " << a;
            EXPECT_DOUBLE_EQ(s.probability(a), static_cast<double>(bounds[a]));
            for (std::size_t c = 0; c < n; ++c) {
                if (a == c)
                    continue;
                double want =
                    bins[a] == bins[c] ? 0 : s.probability(a) * s.probability(c);
                EXPECT_NEAR(joint[a * n + c], want, 1e-15) << a << "," << c;
            }
        }
        double sum_f = std::accumulate(f.begin(), f.end(), 0.0);
        EXPECT_NEAR(ht_mean, sum_f, 1e-14 * sum_f);
    }
}

TEST(CellSampler, FirstFitPackingInAscendingOrder) {
    CellSampler s =
        make_sampler({0.6f, 0.5f, 0.45f, 0.3f, 0.2f, 0.1f}, {GammaChoice::fixed, 1.0});
    // Entries in cell order are 0.6 (k = 0) ... 0.1 (k = 5): bins {5 4 3} {2 1} {0}.
    ASSERT_EQ(s.bin_count(), 3u);
    EXPECT_EQ(s.bin_begin(1), 3u);
    EXPECT_EQ(s.bin_begin(2), 5u);
    for (std::uint32_t z = 0; z < 6; ++z)
        EXPECT_EQ(s.bin_member(z), 5 - z);
}

// A cell with many multi-member bins for the statistical tests.
std::vector<float> statistical_cell() {
    std::mt19937_64 rng(7);
    std::vector<float> bounds;
    for (int k = 0; k < 30; ++k)
        bounds.push_back(static_cast<float>(std::ldexp(0.5 + uniform(rng), -(k % 7))));
    bounds.push_back(k_flt_max);
    bounds.push_back(0.0f);
    std::sort(bounds.begin(), bounds.end(), std::greater<>());
    return bounds;
}

TEST(CellSampler, ChiSquareFrequenciesAndJointFrequencies) {
    const std::vector<float> bounds = statistical_cell();
    CellSampler s = make_sampler(bounds, {GammaChoice::fixed, 0.4});
    expect_valid_bins(s);
    const std::size_t n = s.size(), bins = s.bin_count();
    std::vector<std::size_t> bin = bin_of(s);
    std::size_t multi = 0;
    for (std::size_t b = 0; b < bins; ++b)
        multi += s.bin_begin(b + 1) - s.bin_begin(b) >= 2;
    ASSERT_GE(multi, 3u);

    const std::size_t draws = 400000;
    std::mt19937_64 rng(12345);
    std::vector<double> us(bins);
    std::vector<Selected> sel;
    std::vector<std::uint64_t> count(n, 0), joint(n * n, 0);
    for (std::size_t d = 0; d < draws; ++d) {
        for (double& u : us)
            u = uniform(rng);
        sel.clear();
        s.draw(us.data(), &sel);
        for (const Selected& a : sel) {
            ++count[a.entry];
            for (const Selected& c : sel)
                joint[a.entry * n + c.entry] += a.entry < c.entry;
        }
    }
    const double dn = static_cast<double>(draws);

    // Per bin: Pearson chi-square over its outcomes (members + "none"), df = outcomes
    // - 1. Summed over bins (independent) it tests every marginal.
    double chi2 = 0;
    std::size_t df = 0;
    for (std::size_t b = 0; b < bins; ++b) {
        double none_expected = dn * (1 - s.bin_total(b));
        double none_observed = dn;
        for (std::size_t z = s.bin_begin(b); z < s.bin_begin(b + 1); ++z) {
            std::uint32_t e = s.bin_member(z);
            double expected = dn * s.probability(e);
            double diff = static_cast<double>(count[e]) - expected;
            chi2 += diff * diff / expected;
            none_observed -= static_cast<double>(count[e]);
            ++df;
        }
        if (none_expected > 0) {
            double diff = none_observed - none_expected;
            chi2 += diff * diff / none_expected;
        } else {
            EXPECT_EQ(none_observed, 0); // a full bin always selects
            --df;
        }
    }
    double p_marginal = gamma_q(0.5 * static_cast<double>(df), 0.5 * chi2);
    std::printf("[ stats    ] marginals: chi2 = %.2f, df = %zu, p = %.3f\n", chi2, df,
                p_marginal);
    EXPECT_GT(p_marginal, sidak(k_alpha, 2));

    // Pairs: same bin never together; different bins: joint frequency P_a P_b (z-test,
    // Sidak over all pairs of selectable entries in different bins).
    std::size_t pairs = 0;
    for (std::size_t a = 0; a < n; ++a)
        for (std::size_t c = a + 1; c < n; ++c)
            pairs += bin[a] != SIZE_MAX && bin[c] != SIZE_MAX && bin[a] != bin[c];
    double worst_p = 1, worst_z = 0;
    double pair_chi2 = 0;
    for (std::size_t a = 0; a < n; ++a) {
        for (std::size_t c = a + 1; c < n; ++c) {
            if (bin[a] == SIZE_MAX || bin[c] == SIZE_MAX) {
                EXPECT_EQ(joint[a * n + c], 0u);
                continue;
            }
            if (bin[a] == bin[c]) {
                EXPECT_EQ(joint[a * n + c], 0u) << "same bin " << a << "," << c;
                continue;
            }
            double p = s.probability(a) * s.probability(c);
            if (p == 1) {
                EXPECT_EQ(joint[a * n + c], draws);
                continue;
            }
            double z = (static_cast<double>(joint[a * n + c]) - dn * p) /
                       std::sqrt(dn * p * (1 - p));
            pair_chi2 += z * z;
            double pv = std::erfc(std::abs(z) / std::sqrt(2.0));
            if (pv < worst_p) {
                worst_p = pv;
                worst_z = z;
            }
        }
    }
    std::printf("[ stats    ] pairs: %zu cross-bin pairs, sum z^2 = %.1f, worst z = %.2f "
                "(p = %.4f, Sidak threshold %.2e)\n",
                pairs, pair_chi2, worst_z, worst_p, sidak(k_alpha, pairs));
    EXPECT_GT(worst_p, sidak(k_alpha, pairs));
    EXPECT_EQ(count[n - 1], 0u); // the B = 0 entry
    EXPECT_EQ(count[0], draws);  // the unbounded entry
}

TEST(CellSampler, HorvitzThompsonIsUnbiasedWithTheBinVariance) {
    const std::vector<float> bounds = statistical_cell();
    CellSampler s = make_sampler(bounds, {GammaChoice::expected_samples, 4.0});
    std::mt19937_64 rng(99);
    std::vector<double> f(s.size());
    for (std::size_t k = 0; k < s.size(); ++k) // 0 <= f <= B (the bound is conservative)
        f[k] = bounds[k] >= FLT_MAX ? 3.0 : bounds[k] * uniform(rng);
    const double sum_f = std::accumulate(f.begin(), f.end(), 0.0);
    // Var = sum_bins (sum_{T in b} f_T^2 / p_T - (sum_{T in b} f_T)^2) (§4.3).
    double var = 0;
    for (std::size_t b = 0; b < s.bin_count(); ++b) {
        double a = 0, c = 0;
        for (std::size_t z = s.bin_begin(b); z < s.bin_begin(b + 1); ++z) {
            std::uint32_t e = s.bin_member(z);
            a += f[e] * f[e] / s.probability(e);
            c += f[e];
        }
        var += a - c * c;
    }
    const std::size_t draws = 200000;
    std::vector<double> us(s.bin_count());
    std::vector<Selected> sel;
    double mean = 0, m2 = 0;
    for (std::size_t d = 0; d < draws; ++d) {
        for (double& u : us)
            u = uniform(rng);
        sel.clear();
        s.draw(us.data(), &sel);
        double est = 0;
        for (const Selected& x : sel)
            est += f[x.entry] / x.probability;
        double delta = est - mean;
        mean += delta / static_cast<double>(d + 1);
        m2 += delta * (est - mean);
    }
    const double sample_var = m2 / static_cast<double>(draws - 1);
    const double se = std::sqrt(var / static_cast<double>(draws));
    std::printf("[ stats    ] HT: mean %.6f, truth %.6f, (mean - truth) / se = %.2f; "
                "var %.5f vs predicted %.5f\n",
                mean, sum_f, (mean - sum_f) / se, sample_var, var);
    EXPECT_LT(std::abs(mean - sum_f), 4.5 * se); // two-sided p about 7e-6
    EXPECT_NEAR(sample_var, var, 0.05 * var);
}

// Random cells: a mix of magnitudes, optional unbounded and zero entries.
std::vector<float> random_cell(std::uint64_t trial) {
    std::mt19937_64 rng(trial);
    std::size_t n = 1 + rng() % 200;
    std::vector<float> bounds;
    for (std::size_t k = 0; k < n; ++k) {
        std::uint64_t r = rng() % 20;
        if (r == 0 && trial % 3 == 0)
            bounds.push_back(k_flt_max);
        else if (r == 1 && trial % 4 == 0)
            bounds.push_back(std::numeric_limits<float>::infinity());
        else if (r == 2)
            bounds.push_back(0.0f);
        else
            bounds.push_back(static_cast<float>(
                std::ldexp(0.5 + uniform(rng), -static_cast<int>(rng() % 30))));
    }
    std::sort(bounds.begin(), bounds.end(), std::greater<>());
    return bounds;
}

TEST(CellSampler, ExpectedSamplesHitsTarget) {
    for (std::uint64_t trial = 0; trial < 300; ++trial) {
        std::vector<float> bounds = random_cell(trial);
        std::size_t unbounded = 0, positive = 0;
        for (float b : bounds) {
            unbounded += b >= FLT_MAX;
            positive += b > 0;
        }
        for (double k : {0.25, 1.0, 2.5, 7.0, 33.3, 150.0}) {
            CellSampler s = make_sampler(bounds, {GammaChoice::expected_samples, k});
            expect_valid_bins(s);
            SCOPED_TRACE(testing::Message() << "trial " << trial << " K " << k);
            if (k >= static_cast<double>(positive)) {
                EXPECT_EQ(s.expected_samples(), static_cast<double>(positive));
                for (std::size_t i = 0; i < s.size(); ++i)
                    EXPECT_EQ(s.probability(i), bounds[i] > 0 ? 1.0 : 0.0);
            } else if (k <= static_cast<double>(unbounded)) {
                EXPECT_GE(s.expected_samples(), static_cast<double>(unbounded));
                EXPECT_LE(s.expected_samples(), static_cast<double>(unbounded) + 1e-12);
            } else {
                EXPECT_NEAR(s.expected_samples(), k, 1e-9 * k);
            }
        }
    }
}

TEST(CellSampler, VarianceTargetIsMetAndTight) {
    int tight = 0;
    for (std::uint64_t trial = 0; trial < 300; ++trial) {
        std::vector<float> bounds = random_cell(trial);
        double scale = 0;
        for (float b : bounds)
            if (b < FLT_MAX)
                scale += static_cast<double>(b) * b;
        for (double rel : {0.0, 1e-6, 1e-3, 0.1, 1.0, 10.0, 1e3}) {
            const double v = rel * scale;
            CellSampler s = make_sampler(bounds, {GammaChoice::variance_target, v});
            expect_valid_bins(s);
            SCOPED_TRACE(testing::Message() << "trial " << trial << " V " << v);
            EXPECT_LE(s.variance_proxy(), v);
            if (v == 0 || !std::isfinite(s.gamma()))
                continue;
            // The largest 1/gamma: a slightly smaller gamma misses the target.
            CellSampler smaller(bounds, iota_ids(bounds.size()), {},
                                {GammaChoice::fixed, s.gamma() * (1 - 1e-9)});
            EXPECT_GT(smaller.variance_proxy(), v);
            EXPECT_NEAR(s.variance_proxy(), v, 1e-9 * v);
            ++tight;
        }
    }
    EXPECT_GT(tight, 1000);
}

TEST(CellSampler, FixedGammaIsThePaperRule) {
    const std::vector<float> bounds = {0.5f, 0.01f, 1e-3f, 1e-6f, 1e-20f};
    CellSampler s = make_sampler(bounds, {GammaChoice::fixed, 100});
    EXPECT_EQ(s.gamma(), 100);
    EXPECT_EQ(s.probability(0), 1.0);
    EXPECT_DOUBLE_EQ(s.probability(1), 100 * static_cast<double>(0.01f));
    EXPECT_DOUBLE_EQ(s.probability(2), 100 * static_cast<double>(1e-3f));
    EXPECT_DOUBLE_EQ(s.probability(3), 100 * static_cast<double>(1e-6f));
    EXPECT_EQ(s.probability(4), k_min_probability); // floored, never 0
}

TEST(CellSampler, EmptyCell) {
    CellSampler s = make_sampler({}, {GammaChoice::fixed, 100});
    EXPECT_EQ(s.size(), 0u);
    EXPECT_EQ(s.bin_count(), 0u);
    EXPECT_EQ(s.expected_samples(), 0);
    std::vector<Selected> sel;
    s.draw(nullptr, &sel);
    EXPECT_TRUE(sel.empty());
    CellSampler d;
    EXPECT_EQ(d.bin_count(), 0u);
    d.draw(nullptr, &sel);
    EXPECT_TRUE(sel.empty());
    for (GammaChoice c : {GammaChoice{GammaChoice::expected_samples, 3},
                          GammaChoice{GammaChoice::variance_target, 1}}) {
        CellSampler e = make_sampler({}, c);
        EXPECT_EQ(e.bin_count(), 0u);
    }
}

TEST(CellSampler, AllProbabilitiesOneAndHugeGamma) {
    const std::vector<float> bounds = {3.0f, 1e-3f, 1e-30f, FLT_MIN, 1e-45f};
    for (double gamma : {1e300, DBL_MAX, k_inf}) {
        CellSampler s = make_sampler(bounds, {GammaChoice::fixed, gamma});
        ASSERT_EQ(s.bin_count(), bounds.size());
        std::vector<double> us(s.bin_count(), 1 - 0x1p-53);
        std::vector<Selected> sel;
        s.draw(us.data(), &sel);
        EXPECT_EQ(sel.size(), bounds.size());
        for (const Selected& x : sel)
            EXPECT_EQ(x.probability, 1.0);
        EXPECT_EQ(s.expected_samples(), 5.0);
        EXPECT_EQ(s.variance_proxy(), 0);
    }
}

TEST(CellSampler, UnboundedEntriesAlwaysSelected) {
    const std::vector<float> bounds = {std::numeric_limits<float>::infinity(), k_flt_max,
                                       0.2f, 0.1f};
    for (GammaChoice c : {GammaChoice{GammaChoice::fixed, 1e-9},
                          GammaChoice{GammaChoice::expected_samples, 0.5},
                          GammaChoice{GammaChoice::expected_samples, 2.5},
                          GammaChoice{GammaChoice::variance_target, 1e9}}) {
        CellSampler s = make_sampler(bounds, c);
        expect_valid_bins(s);
        EXPECT_EQ(s.probability(0), 1.0);
        EXPECT_EQ(s.probability(1), 1.0);
        EXPECT_GT(s.probability(3), 0);
        EXPECT_TRUE(std::isfinite(s.variance_proxy()));
    }
    CellSampler s = make_sampler(bounds, {GammaChoice::expected_samples, 2.5});
    EXPECT_NEAR(s.expected_samples(), 2.5, 1e-12);
}

TEST(CellSampler, ZeroBoundsAreNeverSelected) {
    CellSampler s = make_sampler({0.5f, 0.0f, 0.0f}, {GammaChoice::fixed, 1.0});
    EXPECT_EQ(s.probability(1), 0);
    EXPECT_EQ(s.bin_count(), 1u);
    EXPECT_EQ(s.bin_begin(1), 1u);
    CellSampler z = make_sampler({0.0f, 0.0f}, {GammaChoice::expected_samples, 1});
    EXPECT_EQ(z.bin_count(), 0u);
    EXPECT_EQ(z.expected_samples(), 0);
    CellSampler v = make_sampler({0.0f}, {GammaChoice::variance_target, 0});
    EXPECT_EQ(v.bin_count(), 0u);
}

TEST(CellSampler, TinyGammaFloorsAndRoundingNeverOverfillsABin) {
    // Every P floored: one bin holds everything.
    std::vector<float> bounds(1000, 1e-10f);
    CellSampler s = make_sampler(bounds, {GammaChoice::fixed, 1e-30});
    EXPECT_EQ(s.bin_count(), 1u);
    EXPECT_EQ(s.probability(0), k_min_probability);
    // Equal P whose sums round near 1 (0.1 ten times, 1/3 three times, 0.04 and 0.2):
    // no bin total exceeds 1 and every member's interval is non-empty and its own.
    for (float p : {0.1f, 1.0f / 3.0f, 0.04f, 0.2f, 0.5f}) {
        CellSampler c =
            make_sampler(std::vector<float>(1000, p), {GammaChoice::fixed, 1});
        expect_valid_bins(c);
        for (std::size_t b = 0; b < c.bin_count(); ++b) {
            std::vector<Outcome> o = bin_outcomes(c, b);
            for (const Outcome& x : o) {
                if (x.entry >= 0) {
                    EXPECT_EQ(probe(c, b, std::nextafter(x.hi, 0.0)), x.entry);
                }
            }
        }
    }
    // P = 0.04: 25 per bin in exact arithmetic; rounding may push the 25th out.
    CellSampler u =
        make_sampler(std::vector<float>(1000, 1.0f), {GammaChoice::fixed, 0.04});
    EXPECT_GE(u.bin_count(), 40u);
    EXPECT_LE(u.bin_count(), 42u);
}

TEST(CellSampler, TwoBounceIdsAreReported) {
    std::vector<float> bounds = {1.0f, 0.5f};
    std::vector<std::uint32_t> t1 = {7, 8}, t2 = {70, 80};
    CellSampler s(bounds, t1, t2, {GammaChoice::fixed, k_inf});
    std::vector<double> us = {0.0, 0.0};
    std::vector<Selected> sel;
    s.draw(us.data(), &sel);
    ASSERT_EQ(sel.size(), 2u);
    for (const Selected& x : sel)
        EXPECT_EQ(x.tuple2, x.tuple * 10);
}

TEST(CellSampler, ValidateRejectsBadChoices) {
    EXPECT_FALSE(validate({GammaChoice::fixed, 0}));
    EXPECT_FALSE(validate({GammaChoice::fixed, -1}));
    EXPECT_FALSE(validate({GammaChoice::fixed, std::nan("")}));
    EXPECT_TRUE(validate({GammaChoice::fixed, k_inf}));
    EXPECT_FALSE(validate({GammaChoice::expected_samples, k_inf}));
    EXPECT_FALSE(validate({GammaChoice::expected_samples, -1}));
    EXPECT_TRUE(validate({GammaChoice::expected_samples, 0}));
    EXPECT_FALSE(validate({GammaChoice::variance_target, -1e-9}));
    EXPECT_TRUE(validate({GammaChoice::variance_target, k_inf}));
    EXPECT_EQ(GammaChoice{}.mode, GammaChoice::fixed);
    EXPECT_EQ(GammaChoice{}.value, 100);
}

} // namespace
} // namespace caustics::table
