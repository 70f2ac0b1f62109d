// SPDX-License-Identifier: Apache-2.0
// Brute-force oracle: seeded path samples and all solutions per receiver point.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "common/geometry/mesh.h"
#include "common/geometry/receiver.h"
#include "common/geometry/vec.h"
#include "tests/support/forward_oracle.h"

namespace caustics::testing {

// A triangle with the ids a table entry names (CONTRACT.md: object, triangle).
struct TriangleRef {
    int object = 0;
    int triangle = 0;
    SpecularTriangle tri;
};

// Returns the non-degenerate triangles of `mesh` (mesh.degenerate flags; ids stay the
// mesh's triangle indices) tagged with `object`.
std::vector<TriangleRef> triangle_refs(const geometry::Mesh& mesh, int object);

// One admissible path drawn by sample_paths.
struct PathSample {
    int object = 0;
    int triangle = 0;
    Real u = 0.0;  // barycentrics on the specular triangle
    Real v = 0.0;
    Real u2 = 0.0;  // receiver coordinates of the hit
    Real v2 = 0.0;
    geometry::CellIndex cell;  // i = floor(u2 res), j = floor(v2 res), clamped
    IrradianceEstimate irradiance;
    ForwardHit hit;
};

struct SampleStats {
    std::size_t drawn = 0;       // samples drawn (= n)
    std::size_t admissible = 0;  // kept
    std::size_t unreliable = 0;  // kept but irradiance.reliable == false
};

// Draws n samples (triangle uniformly from `triangles`, barycentrics uniformly on it)
// with a std::mt19937_64 seeded by `seed` and keeps the admissible ones
// (trace_one_bounce) with their FD irradiance. Deterministic for a seed on every platform
// (integer-only draws).
std::vector<PathSample> sample_paths(const std::vector<TriangleRef>& triangles,
                                     const OracleSetup& setup, std::size_t n,
                                     std::uint64_t seed, const FdOptions& fd = {},
                                     SampleStats* stats = nullptr);

// Newton parameters for the inverse map (receiver point -> barycentrics).
struct SolveOptions {
    int grid = 48;  // seeds at cell centres of a grid x grid over [0,1]^2
    int max_iterations = 60;
    Real tolerance = 1e-11;      // |(u2, v2) - target|_inf at convergence
    Real jacobian_step = 1e-7;   // barycentric FD step of the Jacobian
    Real dedup_distance = 1e-7;  // solutions closer than this (barycentric) are one
    Real inside_slack =
        1e-10;  // accepted outside the triangle by this much, then clamped
};

// Returns (u, v) with (u2, v2)(u, v) = target from `seed` by damped Newton on the
// extended map (no admissibility test), or nullopt if it does not converge.
std::optional<Vec2> solve_path(const SpecularTriangle& tri, const OracleSetup& setup,
                               const Vec2& target, const Vec2& seed,
                               const SolveOptions& options = {});

struct PathSolution {
    Real u = 0.0;
    Real v = 0.0;
    ForwardHit hit;
    IrradianceEstimate irradiance;
};

struct PathSum {
    std::vector<PathSolution> solutions;  // sorted by u, then v
    Real irradiance = 0.0;                // sum of the solutions' E
    Real error = 0.0;                     // sum of their FD error estimates
    bool reliable = true;                 // every solution's E is reliable
};

// Returns every admissible path of `tri` reaching receiver point (u2, v2) = target:
// Newton from a dense seed grid, kept if inside the triangle and admissible,
// deduplicated.
PathSum sum_of_paths(const SpecularTriangle& tri, const OracleSetup& setup,
                     const Vec2& target, const SolveOptions& options = {},
                     const FdOptions& fd = {});

}  // namespace caustics::testing
