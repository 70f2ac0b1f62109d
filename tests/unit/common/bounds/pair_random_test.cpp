// SPDX-License-Identifier: Apache-2.0
// bound_pair on seeded random configurations of all four chains (tests/support/
// two_vertex_cases.h: random T1, T2 across a traced ray, shading normals within 60 deg of
// the face normals, random indices of refraction), checked against the forward-trace
// oracle like the mesh cases; and the bounder's own map (pair_map.h, homogeneous form)
// against the solver's (two_vertex_map.h, unit vectors) at random points.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/bounds/pair_map.h"
#include "common/solve/two_vertex_map.h"
#include "tests/support/two_vertex_cases.h"
#include "tests/unit/common/bounds/pair_check.h"

namespace caustics::bounds::pair_test {
namespace {

scene::Chain chain_of(ct::TwoChain c) {
    switch (c) {
    case ct::TwoChain::RR: return scene::Chain::RR;
    case ct::TwoChain::RT: return scene::Chain::RT;
    case ct::TwoChain::TR: return scene::Chain::TR;
    case ct::TwoChain::TT: return scene::Chain::TT;
    }
    return scene::Chain::TT;
}

std::vector<PairItem> random_items(ct::TwoChain chain, int count, std::uint64_t seed,
                                   bool one_sided) {
    std::mt19937_64 rng(seed);
    std::vector<PairItem> items;
    while (static_cast<int>(items.size()) < count) {
        const double ior = std::uniform_real_distribution<double>(1.2, 2.0)(rng);
        PairItem it;
        double u1, v1;
        if (!ct::random_two_vertex_setup(rng, chain, ior, it.setup, u1, v1))
            continue;
        it.setup.receiver_two_sided = !one_sided;
        it.job.first = ct::to_solver(it.setup.first.tri);
        it.job.second = ct::to_solver(it.setup.second.tri);
        it.job.chain = chain_of(chain);
        it.job.ior1 = it.job.ior2 = ior;
        it.job.receiver_one_sided = one_sided;
        it.name = std::string(ct::two_chain_name(chain)) + " #" + std::to_string(items.size());
        items.push_back(it);
    }
    return items;
}

BoundParams cheap() {
    BoundParams p;
    p.min_box = 1e-3;
    return p;
}

void run_random(ct::TwoChain chain, std::uint64_t seed, bool one_sided = false) {
    const auto items = random_items(chain, 40, seed, one_sided);
    const std::string label =
        std::string("random ") + ct::two_chain_name(chain) + (one_sided ? " one-sided" : "");
    const PairOutcome o = check_items(label, items, 64, cheap(), 5000, seed);
    EXPECT_GE(o.checked, 20000u) << label;
}

TEST(PairRandom, RR) { run_random(ct::TwoChain::RR, 51); }
TEST(PairRandom, RT) { run_random(ct::TwoChain::RT, 52); }
TEST(PairRandom, TR) { run_random(ct::TwoChain::TR, 53); }
TEST(PairRandom, TT) { run_random(ct::TwoChain::TT, 54); }
// receiver_one_sided: boxes reaching only the back side are discarded; front-side paths
// (the oracle's one-sided rule) must all stay covered.
TEST(PairRandom, TTOneSidedReceiver) { run_random(ct::TwoChain::TT, 55, true); }

// The bounder's chain (homogeneous form, pair_map.h) and the solver's (unit vectors,
// two_vertex_map.h) are independent implementations of the same map: at random points of
// random configurations, (u2, v2), (u3, v3) and the Jacobian agree, and every sign of
// pair_map is > 0 at the points the solver calls admissible.
TEST(PairMap, AgreesWithTwoVertexMap) {
    std::mt19937_64 rng(61);
    using DD = solve::detail::Dual<double>;
    int compared = 0, admissible = 0;
    double worst = 0.0;
    for (ct::TwoChain chain :
         {ct::TwoChain::RR, ct::TwoChain::RT, ct::TwoChain::TR, ct::TwoChain::TT}) {
        for (int n = 0; n < 200; ++n) {
            ct::TwoVertexSetup s;
            double u1, v1;
            if (!ct::random_two_vertex_setup(rng, chain, 1.5, s, u1, v1))
                continue;
            const solve::ChainVertex a = ct::to_solver(s.first), b = ct::to_solver(s.second);
            for (int k = 0; k < 20; ++k) {
                double u = std::uniform_real_distribution<double>(0, 1)(rng);
                double v = std::uniform_real_distribution<double>(0, 1)(rng);
                if (u + v > 1) {
                    u = 1 - u;
                    v = 1 - v;
                }
                const solve::TwoVertexPoint p =
                    solve::evaluate_two_vertex(a, b, s.light, s.receiver, u, v, true);
                if (!p.defined)
                    continue;
                pair_detail::PairSetup ps;
                ps.first = a.tri;
                ps.second = b.tri;
                ps.light = s.light;
                ps.receiver = s.receiver;
                ps.v1 = {a.event == solve::Event::refraction, p.entering1 ? 1.0 : -1.0, p.eta1};
                ps.v2 = {b.event == solve::Event::refraction, p.entering2 ? 1.0 : -1.0, p.eta2};
                const auto q = pair_detail::evaluate_pair(ps, DD{u, 1, 0}, DD{v, 0, 1});
                const double got[8] = {q.u2.v,  q.v2.v,  q.u3.v,  q.v3.v,
                                       q.u3.du, q.u3.dv, q.v3.du, q.v3.dv};
                const double want[8] = {p.u2,     p.v2,     p.u3,     p.v3,
                                        p.du3[0], p.du3[1], p.dv3[0], p.dv3[1]};
                for (int i = 0; i < 8; ++i) {
                    const double err = std::fabs(got[i] - want[i]) / (1.0 + std::fabs(want[i]));
                    worst = std::max(worst, err);
                    EXPECT_LT(err, 1e-8)
                        << ct::two_chain_name(chain) << " quantity " << i << " at (" << u
                        << ", " << v << "): " << got[i] << " vs " << want[i];
                }
                ++compared;
                if (p.admissible) {
                    ++admissible;
                    for (int i = 0; i < q.sign_count; ++i)
                        EXPECT_GT(q.sign[i].v, 0.0) << ct::two_chain_name(chain) << " sign "
                                                    << i << " at an admissible "
                                                    << "point (" << u << ", " << v << ")";
                }
            }
        }
    }
    std::printf("[pair map] compared %d points (%d admissible), worst relative error %.2g\n",
                compared, admissible, worst);
    EXPECT_GE(compared, 5000);
    EXPECT_GE(admissible, 1000);
}

}  // namespace
}  // namespace caustics::bounds::pair_test
