// SPDX-License-Identifier: Apache-2.0
// CellSampler: per-cell tuple selection probabilities P_T = min(1, gamma * B_T) and the
// bins that draw them with one uniform each (ALGORITHM-render.md §3.4, §4).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "common/table/table.h"
#include "common/util/result.h"

namespace caustics::table {

// Smallest selection probability of a tuple with a positive bound (the reference code's
// 1e-15 floor, §3.4 item 3): a P of 0 for a tuple that may carry light would be bias.
// Tuples with B = 0 cannot carry light (the bound is conservative) and get P = 0.
inline constexpr double k_min_probability = 1e-15;

// How gamma (the probability per unit bound) is chosen for a cell (§4.1).
//
// - fixed: gamma = value for every cell (value > 0; +inf enumerates). This is the paper's
//   choice (Fig. 13: gamma = 100) and the recommended default: a single global gamma
//   is the Lagrange optimum of the total variance proxy sum_T B_T^2 (1/P_T - 1) over
//   all cells for a given total expected number of solves, since minimizing
//   B^2/P + lambda P gives P = B / sqrt(lambda). The per-cell modes below equalize a
//   per-cell quantity instead and so move work from bright cells to dark ones.
// - expected_samples: per cell, the gamma with sum_T P_T = value (value >= 0), in closed
//   form. If the cell has fewer selectable entries than value, all get P = 1; if it has
//   at least `value` unbounded entries (P = 1 whatever gamma), the finite ones get the
//   floor k_min_probability and the target is exceeded.
// - variance_target: per cell, the smallest gamma (fewest expected solves) with
//   sum_T B_T^2 (1/P_T - 1) <= value (value >= 0; the "expected variance" proxy of
//   §4.1 item 2, i.e. the Bernoulli variance if f_T = B_T). Solved in closed form on
//   each saturation segment, then nudged up by relative steps from 1e-15 until the
//   proxy evaluated with the final P_T is <= value, so the result meets the target
//   and lies within about 1e-12 relative of it (tighter than the reference's
//   bisection, which stops at an absolute width of 1e-5 in 1/gamma). Unbounded
//   entries (P = 1) add 0 to the proxy.
struct GammaChoice {
    enum Mode { fixed, expected_samples, variance_target };
    Mode mode = fixed;
    double value = 100;

    friend bool operator==(const GammaChoice&, const GammaChoice&) = default;
};

// Returns success for a usable choice: fixed needs value > 0 (+inf allowed), the others
// value >= 0 and finite for expected_samples; else invalid_argument naming the mode.
Result<void> validate(const GammaChoice& choice);

// One selected tuple: its entry index in the cell, its ids (tuple2 == k_no_tuple for
// one-bounce chains) and the probability P_T it was selected with (divide by it).
struct Selected {
    std::uint32_t entry = 0;
    std::uint32_t tuple = 0;
    std::uint32_t tuple2 = k_no_tuple;
    double probability = 1;

    friend bool operator==(const Selected&, const Selected&) = default;
};

// The bins of one cell. Entries are ordered by P ascending and packed first-fit in that
// order (the reference's walk: a bin takes the next entry while its sum stays <= 1,
// else a new bin opens), so P = 1 entries sit alone in bins of total 1. Bin b draws one
// uniform u in [0, 1); member z of b is selected iff c_{z-1} <= u < c_z, with c the
// inclusive prefix sums of the members' P (c_{-1} = 0, last c = the bin total <= 1).
// Thus each entry is selected with marginal probability P_T, members of one bin are
// mutually exclusive and bins are independent, so sum_{selected} f_T / P_T is an
// unbiased estimate of sum_T f_T (Horvitz-Thompson, §4.3).
//
// Precision: the interval of a member has length P_T up to the rounding of the prefix
// sums (relative error about n * 2^-53, small P first keeps it low). The uniforms must
// be 53-bit doubles: with a generator of resolution 2^-k, a member's selection
// probability is off by up to 2^-k / P_T relative (float uniforms would bias tuples
// with P below about 1e-6).
class CellSampler {
  public:
    // An empty sampler (no entries, no bins).
    CellSampler() = default;
    // Builds the sampler of a cell's entries. bounds[k] >= 0 (NaN and negative values
    // are CHECKed); bounds >= FLT_MAX (k_unbounded) or +inf mean "no finite bound" and
    // get P = 1. tuples has one id per bound; tuples2 is empty or one id per bound.
    // CHECKs validate(choice).
    CellSampler(std::span<const float> bounds, std::span<const std::uint32_t> tuples,
                std::span<const std::uint32_t> tuples2, GammaChoice choice);
    CellSampler(const CellView& cell, GammaChoice choice)
        : CellSampler(cell.bounds(), cell.tuples(), cell.tuples2(), choice) {}

    // Number of entries of the cell (including B = 0 ones, which are never selected).
    std::size_t size() const { return m_probability.size(); }
    // Number of bins, i.e. uniforms one draw consumes.
    std::size_t bin_count() const { return m_bin_begin.size() - 1; }
    // Returns P of entry k in the cell's order (k < size()).
    double probability(std::size_t k) const { return m_probability[k]; }
    // Returns sum_T P_T: the expected number of selected tuples per draw.
    double expected_samples() const { return m_expected_samples; }
    // Returns the gamma in use (+inf when every entry has P = 1 by choice; 0 when the
    // floor applies to every finite entry).
    double gamma() const { return m_gamma; }
    // Returns the proxy sum_T B_T^2 (1/P_T - 1) over finite-bound entries.
    double variance_proxy() const { return m_variance_proxy; }
    // Returns the bins' totals and membership (for tests and statistics): bin b holds
    // bin_member(z) for z in [bin_begin(b), bin_begin(b + 1)).
    std::size_t bin_begin(std::size_t b) const { return m_bin_begin[b]; }
    std::uint32_t bin_member(std::size_t z) const { return m_order[z]; }
    double bin_total(std::size_t b) const { return m_cum[m_bin_begin[b + 1] - 1]; }

    // Appends the selected entries to *out, in bin order. uniforms[b] in [0, 1) is the
    // uniform of bin b; there must be bin_count() of them (none for an empty cell).
    void draw(const double* uniforms, std::vector<Selected>* out) const;

  private:
    std::vector<double> m_probability;         // per entry, cell order
    std::vector<std::uint32_t> m_tuples;       // per entry, cell order
    std::vector<std::uint32_t> m_tuples2;      // per entry or empty
    std::vector<std::uint32_t> m_order;        // selectable entries in bin order
    std::vector<double> m_cum;                 // inclusive prefix sums within each bin
    std::vector<std::uint32_t> m_bin_begin{0}; // bin b: [begin[b], begin[b + 1])
    double m_expected_samples = 0;
    double m_variance_proxy = 0;
    double m_gamma = 0;
};

// Returns the gamma that `choice` gives for these bounds (same rules as CellSampler).
double choose_gamma(std::span<const float> bounds, const GammaChoice& choice);

// Returns P = min(1, max(k_min_probability, gamma * bound)); 1 for bound >= FLT_MAX or
// +inf; 0 for bound == 0.
double selection_probability(double gamma, float bound);

} // namespace caustics::table
