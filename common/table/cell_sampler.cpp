// SPDX-License-Identifier: Apache-2.0
// CellSampler: gamma choice (§4.1), probabilities, first-fit bins, draws (§3.4, §4.2).
#include "common/table/cell_sampler.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <string>

#include "common/util/check.h"

namespace caustics::table {
namespace {

constexpr double k_inf = std::numeric_limits<double>::infinity();

bool is_unbounded(float bound) { return !(bound < FLT_MAX); }

// The finite positive bounds in descending order, and the number of unbounded ones.
struct FiniteBounds {
    std::vector<double> b;
    std::size_t unbounded = 0;
};

FiniteBounds finite_bounds(std::span<const float> bounds) {
    FiniteBounds out;
    out.b.reserve(bounds.size());
    for (float bound : bounds) {
        if (is_unbounded(bound))
            ++out.unbounded;
        else if (bound > 0)
            out.b.push_back(bound);
    }
    std::sort(out.b.begin(), out.b.end(), std::greater<>());
    return out;
}

// Returns sum_T B_T^2 (1/P_T - 1) over the finite positive bounds b at gamma.
double variance_proxy_at(const std::vector<double>& b, double gamma) {
    double sum = 0;
    for (double bound : b) {
        double p = selection_probability(gamma, static_cast<float>(bound));
        if (p < 1)
            sum += bound * bound * (1 / p - 1);
    }
    return sum;
}

// expected_samples: sum_T min(1, gamma B_T) = k. With j entries saturated (the j largest
// bounds) and suffix sums S_j = sum_{i >= j} b_i, gamma = (k - u - j) / S_j, valid once
// gamma b_j <= 1 (water filling; equivalent to the reference's closed form on the
// ascending list). If gamma b_j > 1 then k - u - j > 1, so the numerator stays > 0.
double gamma_for_expected_samples(const FiniteBounds& fb, double k) {
    const std::size_t m = fb.b.size();
    const double u = static_cast<double>(fb.unbounded);
    if (m == 0 || k >= u + static_cast<double>(m))
        return k_inf;
    if (k <= u)
        return 0;
    std::vector<double> suffix(m + 1, 0.0);
    for (std::size_t i = m; i-- > 0;)
        suffix[i] = suffix[i + 1] + fb.b[i];
    for (std::size_t j = 0; j < m; ++j) {
        double gamma = (k - u - static_cast<double>(j)) / suffix[j];
        if (gamma * fb.b[j] <= 1)
            return gamma;
    }
    return k_inf; // unreachable in exact arithmetic
}

// variance_target: on the segment where the j largest bounds are saturated, the proxy is
// S_j / gamma - Q_j (Q_j = sum_{i >= j} b_i^2), decreasing in gamma; its value at the
// segment's upper end gamma = 1/b_j is S_j b_j - Q_j. The first segment whose upper end
// meets v holds the smallest gamma with proxy <= v: gamma = S_j / (v + Q_j).
double gamma_for_variance(const FiniteBounds& fb, double v) {
    const std::size_t m = fb.b.size();
    if (m == 0 || v <= 0)
        return k_inf;
    std::vector<double> s(m + 1, 0.0), q(m + 1, 0.0);
    for (std::size_t i = m; i-- > 0;) {
        s[i] = s[i + 1] + fb.b[i];
        q[i] = q[i + 1] + fb.b[i] * fb.b[i];
    }
    double gamma = k_inf;
    for (std::size_t j = 0; j < m; ++j) {
        if (s[j] * fb.b[j] - q[j] <= v) {
            gamma = s[j] / (v + q[j]);
            break;
        }
    }
    // Rounding may leave the proxy a few ulps above v: nudge gamma up (relative steps
    // 1e-15, 2e-15, 4e-15, ...) until the proxy with the final P_T meets the target.
    double step = 1e-15;
    for (int it = 0; it < 64 && std::isfinite(gamma); ++it, step *= 2) {
        if (variance_proxy_at(fb.b, gamma) <= v)
            return gamma;
        gamma *= 1 + step;
    }
    return k_inf; // every P = 1: proxy 0
}

double choose_gamma_for(const FiniteBounds& fb, const GammaChoice& choice) {
    CAUSTICS_CHECK(validate(choice).has_value());
    switch (choice.mode) {
    case GammaChoice::fixed:
        return choice.value;
    case GammaChoice::expected_samples:
        return gamma_for_expected_samples(fb, choice.value);
    case GammaChoice::variance_target:
        return gamma_for_variance(fb, choice.value);
    }
    return choice.value;
}

} // namespace

Result<void> validate(const GammaChoice& choice) {
    switch (choice.mode) {
    case GammaChoice::fixed:
        if (!(choice.value > 0))
            return fail(ErrorCode::invalid_argument,
                        "gamma (fixed) must be > 0, got " + std::to_string(choice.value));
        return {};
    case GammaChoice::expected_samples:
        if (!(choice.value >= 0) || !std::isfinite(choice.value))
            return fail(ErrorCode::invalid_argument,
                        "gamma (expected samples) must be finite and >= 0, got " +
                            std::to_string(choice.value));
        return {};
    case GammaChoice::variance_target:
        if (!(choice.value >= 0))
            return fail(ErrorCode::invalid_argument,
                        "gamma (variance target) must be >= 0, got " +
                            std::to_string(choice.value));
        return {};
    }
    return fail(ErrorCode::invalid_argument, "gamma: unknown mode");
}

double selection_probability(double gamma, float bound) {
    if (is_unbounded(bound))
        return 1;
    if (bound == 0)
        return 0;
    // gamma may be +inf (enumerate): inf * bound = inf, and min gives 1.
    return std::min(1.0, std::max(k_min_probability, gamma * static_cast<double>(bound)));
}

double choose_gamma(std::span<const float> bounds, const GammaChoice& choice) {
    return choose_gamma_for(finite_bounds(bounds), choice);
}

CellSampler::CellSampler(std::span<const float> bounds,
                         std::span<const std::uint32_t> tuples,
                         std::span<const std::uint32_t> tuples2, GammaChoice choice) {
    CAUSTICS_CHECK(tuples.size() == bounds.size());
    CAUSTICS_CHECK(tuples2.empty() || tuples2.size() == bounds.size());
    CAUSTICS_CHECK(bounds.size() < std::numeric_limits<std::uint32_t>::max());
    for (float bound : bounds)
        CAUSTICS_CHECK(bound >= 0 && !std::signbit(bound)); // rejects NaN and -0

    // The proxy is summed exactly as the variance_target search sums it, so a target
    // met there is met by variance_proxy() too.
    const FiniteBounds fb = finite_bounds(bounds);
    m_gamma = choose_gamma_for(fb, choice);
    m_variance_proxy = variance_proxy_at(fb.b, m_gamma);
    m_tuples.assign(tuples.begin(), tuples.end());
    m_tuples2.assign(tuples2.begin(), tuples2.end());
    m_probability.resize(bounds.size());
    for (std::size_t k = 0; k < bounds.size(); ++k) {
        double p = selection_probability(m_gamma, bounds[k]);
        m_probability[k] = p;
        m_expected_samples += p;
        if (p > 0)
            m_order.push_back(static_cast<std::uint32_t>(k));
    }

    // Ascending P, ties by entry index (the reference sorts by (a, index)): small P first
    // keeps their prefix sums, and so their interval lengths, accurate.
    std::sort(m_order.begin(), m_order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return m_probability[a] != m_probability[b] ? m_probability[a] < m_probability[b]
                                                    : a < b;
    });

    // First-fit in sorted order: the bin takes the next entry while the computed sum
    // stays <= 1. The stored prefix sums are exactly those computed sums, so no bin
    // total exceeds 1 and the last member's interval ends at the bin total.
    m_cum.reserve(m_order.size());
    double sum = 0;
    for (std::size_t z = 0; z < m_order.size(); ++z) {
        double p = m_probability[m_order[z]];
        if (z > 0 && !(sum + p <= 1.0)) {
            m_bin_begin.push_back(static_cast<std::uint32_t>(z));
            sum = 0;
        }
        double next = sum + p;
        CAUSTICS_CHECK(next > sum && next <= 1.0); // non-empty interval, total <= 1
        sum = next;
        m_cum.push_back(sum);
    }
    if (!m_order.empty())
        m_bin_begin.push_back(static_cast<std::uint32_t>(m_order.size()));
}

void CellSampler::draw(const double* uniforms, std::vector<Selected>* out) const {
    const std::size_t bins = bin_count();
    for (std::size_t b = 0; b < bins; ++b) {
        const double u = uniforms[b];
        CAUSTICS_DCHECK(u >= 0 && u < 1);
        const double* first = m_cum.data() + m_bin_begin[b];
        const double* last = m_cum.data() + m_bin_begin[b + 1];
        if (!(u < last[-1]))
            continue; // u in [total, 1): nothing from this bin
        // Member z owns [c_{z-1}, c_z): the first prefix sum > u.
        const double* hit = std::upper_bound(first, last, u);
        const std::uint32_t entry = m_order[static_cast<std::size_t>(hit - m_cum.data())];
        out->push_back(Selected{entry, m_tuples[entry],
                                m_tuples2.empty() ? k_no_tuple : m_tuples2[entry],
                                m_probability[entry]});
    }
}

} // namespace caustics::table
