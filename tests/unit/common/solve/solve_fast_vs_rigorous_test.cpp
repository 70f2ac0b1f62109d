// SPDX-License-Identifier: Apache-2.0
// The fast solver (cone exclusion, certified Newton root, else interval search) returns
// the same paths as the rigorous interval search alone: seeded random lookups on every
// vendored mesh (tests/support/solver_comparison.h; `caustics-solve-compare` runs the
// same comparison with 10^5 lookups a mesh).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "common/scene/obj_loader.h"
#include "tests/support/solver_comparison.h"

namespace caustics::testing {
namespace {

TEST(SolverComparison, FastEqualsRigorousOnEveryVendoredMesh) {
    std::size_t meshes = 0;
    for (const auto& entry : std::filesystem::directory_iterator(CAUSTICS_TEST_MESHES)) {
        if (entry.path().extension() != ".obj")
            continue;
        auto mesh = scene::load_obj(entry.path());
        ASSERT_TRUE(mesh.has_value()) << entry.path() << ": " << mesh.error().message;
        ++meshes;
        const ComparisonReport r = compare_on_random_lookups(*mesh, 300, 1000 + meshes);
        SCOPED_TRACE(entry.path().filename().string());
        EXPECT_EQ(r.lookups, 300u);
        EXPECT_EQ(r.mismatched_solves, 0u)
            << (r.first_mismatches.empty() ? std::string() : r.first_mismatches.front());
        EXPECT_EQ(r.paths_fast, r.paths_rigorous);
        EXPECT_EQ(r.work_exceeded, 0u);
        // The draw reaches both outcomes and every branch of the fast method.
        EXPECT_GT(r.paths_rigorous, 50u);
        EXPECT_GT(r.cone_excluded, 0u);
        EXPECT_GT(r.certified, 0u);
        EXPECT_GT(r.searched, 0u);
    }
    EXPECT_GE(meshes, 10u) << "vendored meshes in " << CAUSTICS_TEST_MESHES;
}

// The comparison itself can fail: a result with a path dropped or moved is reported.
TEST(SolverComparison, ADroppedOrMovedPathIsAMismatch) {
    // One traced path on a flat mirror: light (0, 2, 0), x2 (1, 2, 0) reflect at (0.5, 0, 0).
    bounds::SpecularTriangle tri{Vec3(-1, 0, -1), Vec3(3, 0, 0), Vec3(0, 0, 3),
                                 Vec3(0, 1, 0),   Vec3(0.0),     Vec3(0.0)};
    const solve::SolveRecord r{
        tri, Vec3(0, 2, 0), Vec3(1, 2, 0), Vec3(0.0), solve::Event::reflection, 1.0};
    ComparisonReport ok;
    compare_solve(r, {}, ok);
    EXPECT_EQ(ok.paths_rigorous, 1u);
    EXPECT_EQ(ok.mismatched_solves, 0u);
    ComparisonReport strict;
    compare_solve(r, {-1.0, 1e-9}, strict);  // no (u, v) difference is small enough
    EXPECT_EQ(strict.mismatched_solves, 1u);
    ASSERT_EQ(strict.first_mismatches.size(), 1u);
}

}  // namespace
}  // namespace caustics::testing
