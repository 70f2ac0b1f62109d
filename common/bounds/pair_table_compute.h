// SPDX-License-Identifier: Apache-2.0
// The table of a two-bounce chain (RR, RT, TR, TT; ALGORITHM-two-bounce §4, §5): the
// triangles each vertex may use (by the chain's letters, counted from the light), the
// candidate ordered pairs (pair_candidates.h, sound pruning), and bound_pair per pair in
// parallel (pair_bounder.h), splatted into entries (tuple = vertex-1 id, tuple2 = vertex-2
// id, both in the plan's tuple space: every object of plan.objects, all triangle ids).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/bounds/table_compute.h"

namespace caustics::bounds {

// One side of a chain: the triangles a vertex may lie on, with their tuple ids and the
// IOR of their object (dielectric; 1.5 unused for conductors).
struct ChainSide {
    std::vector<SpecularTriangle> triangles;
    std::vector<double> ior;
    std::vector<std::uint32_t> tuple;  // id in the plan's tuple space
};

// Returns the triangles allowed at vertex `vertex` (0: light side, 1: receiver side) of
// two-bounce plan `plan`: the non-degenerate triangles of the objects whose material is
// the kind of that letter of the chain name (R: conductor, T: dielectric), in tuple id
// order. meshes[k] is the mesh of plan.objects[k].
ChainSide chain_side(const TablePlan& plan, std::span<const geometry::Mesh* const> meshes,
                     int vertex);

// Computes the table of two-bounce `plan` (compute_table calls it for RR, RT, TR, TT).
// options.on_progress reports in triangle units (pairs done scaled to the plan's
// non-degenerate triangle count), so a job's progress keeps its meaning.
table::Table compute_pair_table(const TablePlan& plan,
                                std::span<const geometry::Mesh* const> meshes,
                                const ComputeOptions& options, TableReport* report);

}  // namespace caustics::bounds
