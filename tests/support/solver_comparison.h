// SPDX-License-Identifier: Apache-2.0
// The fast exact solver against the rigorous one (issue 10, "nothing may get lost"):
// both solve the same tuples of randomly drawn lookups (or of recorded ones) and must
// return the same paths: same count, (u, v) within uv_tolerance, irradiance within
// irradiance_rel_tolerance relative. Used by the unit test SolverComparison.* and by
// `caustics-solve-compare` (tests/bench/solve_compare_bench.cpp, 10^5 lookups a mesh).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/geometry/mesh.h"
#include "common/solve/solve_record.h"
#include "common/solve/specular_solve.h"

namespace caustics::testing {

struct ComparisonTolerance {
    double uv_tolerance = 1e-7;
    double irradiance_rel_tolerance = 1e-9;
};

struct ComparisonReport {
    std::size_t lookups = 0;
    std::size_t solves = 0;
    std::size_t paths_fast = 0, paths_rigorous = 0;
    std::size_t mismatched_solves = 0;  // count, (u, v) or irradiance differ
    std::size_t work_exceeded = 0;      // solves where either method hit max_boxes
    std::size_t cone_excluded = 0, certified = 0, searched = 0;  // fast-method sub-problems
    double max_uv_difference = 0.0;
    double max_irradiance_rel_difference = 0.0;
    std::vector<std::string> first_mismatches;  // up to 5, human-readable
};

// Compares the methods on one solve; adds it to `report`.
void compare_solve(const solve::SolveRecord& record, const ComparisonTolerance& tolerance,
                   ComparisonReport& report);

// Draws `lookups` lookups on `mesh` (seeded): a light above the mesh, a triangle k and a
// point (u, v) of it, x2 on the traced reflected (even lookups) or refracted (odd,
// ior 1.33) ray at a random distance, then moved off the ray by 0, 1e-3 or 1e-2 of the
// mesh size (near misses); the lookup's tuples are triangles k - 2 .. k + 2 (mesh
// neighbours in file order) and one random triangle. Compares every tuple's solve.
ComparisonReport compare_on_random_lookups(const geometry::Mesh& mesh, std::size_t lookups,
                                           std::uint64_t seed,
                                           const ComparisonTolerance& tolerance = {});

}  // namespace caustics::testing
