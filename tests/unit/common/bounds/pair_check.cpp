// SPDX-License-Identifier: Apache-2.0
#include "tests/unit/common/bounds/pair_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "common/util/parallel.h"

namespace caustics::bounds::pair_test {
namespace {

// Moller-Trumbore: distance along the unit ray o + t d to triangle t, or -1.
double ray_hit(const ct::SpecularTriangle& tri, const Vec3& o, const Vec3& d) {
    const Vec3 e1 = tri.p[1] - tri.p[0], e2 = tri.p[2] - tri.p[0];
    const Vec3 p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (std::fabs(det) < 1e-300)
        return -1.0;
    const Vec3 s = o - tri.p[0];
    const double u = glm::dot(s, p) / det;
    const Vec3 q = glm::cross(s, e1);
    const double v = glm::dot(d, q) / det;
    if (u < 0.0 || v < 0.0 || u + v > 1.0)
        return -1.0;
    return glm::dot(e2, q) / det;
}

// Uniform barycentrics on a triangle (folded unit square).
void draw_uv(std::mt19937_64& rng, double* u, double* v) {
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    *u = uni(rng);
    *v = uni(rng);
    if (*u + *v > 1.0) {
        *u = 1.0 - *u;
        *v = 1.0 - *v;
    }
}

double quantile(std::vector<double> v, double q) {
    if (v.empty())
        return 0.0;
    const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
}

// The oracle's setup for the pair (t1, t2) of case c.
ct::TwoVertexSetup with_pair(const PairCase& c, const ct::SpecularTriangle& t1,
                             const ct::SpecularTriangle& t2) {
    ct::TwoVertexSetup s = c.setup;
    s.first.tri = t1;
    s.second.tri = t2;
    s.receiver_two_sided = !c.receiver_one_sided;
    return s;
}

std::vector<ct::SpecularTriangle> corners_of(const geometry::Mesh& m) {
    std::vector<ct::SpecularTriangle> out;
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        out.push_back(ct::specular_triangle(m, t));
    return out;
}

}  // namespace

std::vector<PairRef> find_pairs(const PairCase& c) {
    const auto a = corners_of(c.first), b = corners_of(c.second);
    std::mt19937_64 rng(c.seed * 104729 + 3);
    std::set<std::pair<int, int>> seen;
    std::vector<PairRef> out;
    for (std::size_t k = 0; k < c.search_draws && out.size() < c.pairs; ++k) {
        const int t1 = static_cast<int>(rng() % a.size());
        if (c.first.is_degenerate(static_cast<std::size_t>(t1)))
            continue;
        double u, v;
        draw_uv(rng, &u, &v);
        // The first segment with the oracle's map (any T2 plane: only d1 is used).
        const auto h =
            ct::extend_two_vertex(with_pair(c, a[static_cast<std::size_t>(t1)],
                                            b[static_cast<std::size_t>(t1 % b.size())]),
                                  u, v);
        if (!h)
            continue;
        double best = 1e300;
        int t2 = -1;
        for (std::size_t j = 0; j < b.size(); ++j) {
            if ((c.same_mesh && static_cast<int>(j) == t1) || c.second.is_degenerate(j))
                continue;
            const double t = ray_hit(b[j], h->x1, h->d1);
            if (t > 1e-9 && t < best) {
                best = t;
                t2 = static_cast<int>(j);
            }
        }
        if (t2 < 0)
            continue;
        const auto full = ct::trace_two_vertex(
            with_pair(c, a[static_cast<std::size_t>(t1)], b[static_cast<std::size_t>(t2)]), u,
            v);
        if (!full || !full->on_receiver || !seen.insert({t1, t2}).second)
            continue;
        out.push_back(PairRef{t1, t2});
    }
    return out;
}

PairOutcome check_pairs(const PairCase& c, const std::vector<PairRef>& pairs) {
    const auto a = corners_of(c.first), b = corners_of(c.second);
    std::vector<PairItem> items;
    for (const PairRef& pr : pairs) {
        PairItem it;
        it.setup = with_pair(c, a[static_cast<std::size_t>(pr.first)],
                             b[static_cast<std::size_t>(pr.second)]);
        it.job.first = specular_triangle_of(c.first, static_cast<std::size_t>(pr.first));
        it.job.second = specular_triangle_of(c.second, static_cast<std::size_t>(pr.second));
        it.job.chain = c.chain;
        it.job.ior1 = c.setup.first.ior;
        it.job.ior2 = c.setup.second.ior;
        it.job.receiver_one_sided = c.receiver_one_sided;
        it.name = "(" + std::to_string(pr.first) + ", " + std::to_string(pr.second) + ")";
        items.push_back(it);
    }
    return check_items(c.label, items, c.res, c.params, c.samples_per_pair, c.seed);
}

PairOutcome check_items(const std::string& label, const std::vector<PairItem>& items, int res,
                        const BoundParams& params, std::size_t samples_per_item,
                        std::uint64_t seed) {
    PairOutcome out;
    out.pairs = items.size();
    std::vector<std::unordered_map<long, double>> maps(items.size()), max_maps(items.size());
    std::vector<PairStats> stats(items.size());
    std::vector<double> seconds(items.size(), 0.0);
    std::vector<std::size_t> bad(items.size(), 0);
    parallel_for(items.size(), 2, [&](std::size_t k, int) {
        const PairItem& it = items[k];
        const Vec3& light = it.setup.light;
        const geometry::Receiver& rc = it.setup.receiver;
        const auto t0 = std::chrono::steady_clock::now();
        const auto cells = bound_pair(it.job, light, rc, res, params, &stats[k]);
        seconds[k] =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        for (const CellBound& cb : cells) {
            if (!(cb.bound >= 0.0) || !(cb.bound <= k_unbounded) || cb.i < 0 || cb.j < 0 ||
                cb.i >= res || cb.j >= res)
                ++bad[k];
            maps[k][static_cast<long>(cb.j) * res + cb.i] = cb.bound;
        }
        for (const CellBound& cb : bound_pair_max_only(it.job, light, rc, res, params, nullptr))
            max_maps[k][static_cast<long>(cb.j) * res + cb.i] = cb.bound;
    });
    std::vector<double> ratios, max_ratios;
    int printed = 0;
    std::mt19937_64 rng(seed * 7919 + 11);
    for (std::size_t k = 0; k < items.size(); ++k) {
        out.stats += stats[k];
        out.bound_seconds += seconds[k];
        out.bad_values += bad[k];
        const ct::TwoVertexSetup& setup = items[k].setup;
        for (std::size_t s = 0; s < samples_per_item; ++s) {
            double u, v;
            draw_uv(rng, &u, &v);
            const auto h = ct::trace_two_vertex(setup, u, v);
            if (!h || !h->on_receiver)
                continue;
            ++out.admissible;
            const geometry::CellIndex cell = geometry::cell_of(Vec2(h->u3, h->v3), res);
            const long key = static_cast<long>(cell.j) * res + cell.i;
            const auto it = maps[k].find(key);
            const bool missing = it == maps[k].end();
            bool violated = missing;
            const ct::IrradianceEstimate e = ct::two_vertex_irradiance_fd(setup, u, v);
            if (!missing && e.reliable) {
                ++out.checked;
                if (it->second >= k_unbounded)
                    ++out.on_unbounded;
                else if (e.value > 0.0)
                    ratios.push_back(it->second / e.value);
                const auto mo = max_maps[k].find(key);
                if (mo != max_maps[k].end() && mo->second < k_unbounded && e.value > 0.0)
                    max_ratios.push_back(mo->second / e.value);
                violated = e.value - e.error > it->second;
            } else if (!e.reliable) {
                ++out.unreliable;
            }
            out.missing += missing;
            if (violated) {
                ++out.violations;
                if (printed++ < 10)
                    ADD_FAILURE()
                        << label << ": pair " << items[k].name << " (u1,v1)=(" << u << "," << v
                        << ") (u2,v2)=(" << h->u2 << "," << h->v2 << ") (u3,v3)=(" << h->u3
                        << "," << h->v3 << ") E=" << e.value << " +- " << e.error << " bound="
                        << (missing ? std::string("MISSING") : std::to_string(it->second));
            }
        }
    }
    out.median = quantile(ratios, 0.5);
    out.p99 = quantile(ratios, 0.99);
    out.max_only_median = quantile(max_ratios, 0.5);
    out.ratios = ratios;
    std::printf(
        "[pairs] %-22s pairs %3zu admissible %6zu checked %6zu unreliable %5zu "
        "missing %zu violations %zu on_unbounded %zu bound/E median %.3g p99 %.3g "
        "(max-only median %.3g) nodes %ld leaves %ld unbounded leaves %ld "
        "(uncertified %ld, unresolved %ld) groups %ld max depth %d skipped %ld, "
        "%.2f ms/pair\n",
        label.c_str(), out.pairs, out.admissible, out.checked, out.unreliable, out.missing,
        out.violations, out.on_unbounded, out.median, out.p99, out.max_only_median,
        out.stats.nodes, out.stats.leaves, out.stats.unbounded_leaves,
        out.stats.uncertified_leaves, out.stats.unresolved_leaves, out.stats.certified_groups,
        out.stats.max_depth, out.stats.skipped,
        out.pairs ? 1e3 * out.bound_seconds / static_cast<double>(out.pairs) : 0.0);
    std::fflush(stdout);
    EXPECT_EQ(out.violations, 0u) << label;
    EXPECT_EQ(out.bad_values, 0u) << label << ": NaN, negative, +inf or off-grid cells";
    return out;
}

}  // namespace caustics::bounds::pair_test
