// SPDX-License-Identifier: Apache-2.0
// The meshes of a table plan, read from the store's canonical mesh bytes: what a job
// hands to bounds::compute_table.
#pragma once

#include <cstdint>
#include <vector>

#include "common/bounds/table_plan.h"
#include "common/geometry/mesh.h"
#include "common/util/result.h"
#include "server/store/store.h"

namespace caustics::jobs {

// Returns the mesh of each of the plan's objects (in object order), read from `store`
// (get_mesh, which re-verifies its hash) and decoded. Fails not_found naming the first
// mesh that is absent (or was corrupt and is now deleted: upload it again),
// invalid_argument when the plan or a stored mesh is invalid, or the store's error.
Result<std::vector<geometry::Mesh>> load_plan_meshes(store::Store& store,
                                                     const bounds::TablePlan& plan);

// Returns pointers to `meshes` (the span bounds::compute_table takes).
std::vector<const geometry::Mesh*> mesh_pointers(const std::vector<geometry::Mesh>& meshes);

// Returns the non-degenerate triangles of `meshes` (what a job bounds, i.e. its progress
// total).
std::uint64_t bounded_triangles(const std::vector<geometry::Mesh>& meshes);

}  // namespace caustics::jobs
