// SPDX-License-Identifier: Apache-2.0
// Tightness regressions of the two-bounce bounder: box tests that discard regions without
// admissible points which the plain value tests cannot (each pair here was saturated —
// one unbounded leaf over the whole receiver, so P = 1 in every cell — before its test
// existed). Soundness of the same tests is covered by the
// conservativeness suites (pair_conservativeness_test, pair_hard_cases_test,
// pair_random_test), which compare against forward-traced paths.
#include <gtest/gtest.h>

#include <filesystem>

#include "common/bounds/pair_bounder.h"
#include "common/scene/obj_loader.h"

namespace caustics::bounds {
namespace {

const std::filesystem::path k_meshes = CAUSTICS_TEST_MESHES;

// The Slab set-up of ALGORITHM-two-bounce §9.2 (light (1, 2, -2), the 6 x 6 floor).
const Vec3 k_light(1.0, 2.0, -2.0);
const geometry::Receiver k_floor{Vec3(-3.0, 0.0, -3.0), Vec3(0.0, 0.0, 6.0),
                                 Vec3(6.0, 0.0, 0.0)};

BoundParams cheap() {
    BoundParams p;
    p.min_box = 1e-3;
    return p;
}

std::vector<CellBound> bound_slab_pair(int t1, int t2, int res, PairStats* st) {
    auto mesh = scene::load_obj(k_meshes / "slab.obj");
    EXPECT_TRUE(mesh.has_value());
    if (!mesh)
        return {};
    PairJob job;
    job.first = specular_triangle_of(*mesh, static_cast<std::size_t>(t1));
    job.second = specular_triangle_of(*mesh, static_cast<std::size_t>(t2));
    job.chain = scene::Chain::TT;
    return bound_pair(job, k_light, k_floor, res, cheap(), st);
}

// slab.obj pair (260, 342): in the pass "exit at T1, enter at T2" d1 runs almost
// parallel to T2's plane (kappa2 -> 0), where u2 = u2_hat / kappa2 is unbounded on
// every box, although u2_hat and v2_hat have opposite signs there, so the line meets the
// plane far outside T2. The homogeneous in-T2 test (pair_box.cpp outside_second)
// discards those boxes; without it the pair saturates the grid.
TEST(PairTightness, RayAlmostParallelToSecondPlaneOutsideItIsDiscarded) {
    const int res = 128;
    PairStats st;
    const std::vector<CellBound> cells = bound_slab_pair(260, 342, res, &st);
    EXPECT_EQ(st.pairs, 1);
    EXPECT_EQ(st.saturated, 0);
    EXPECT_LT(cells.size(), static_cast<std::size_t>(res) * res) << cells.size();
}

}  // namespace
}  // namespace caustics::bounds
