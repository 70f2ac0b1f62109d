// SPDX-License-Identifier: Apache-2.0
// Loading the scene of a SliceSpec from the store's meshes, and short key spellings for
// logs.
#pragma once

#include <string>

#include "common/scene/scene.h"
#include "common/table/table.h"
#include "common/util/result.h"
#include "server/jobs/plan_json.h"
#include "server/store/store.h"

namespace caustics::jobs {

// Returns build_scene(slice, meshes) with each mesh read from `store` (get_mesh, which
// re-verifies its hash) and decoded. Fails not_found naming the first mesh that is
// absent (or was corrupt and is now deleted: upload it again), invalid_argument when the
// slice or a stored mesh is invalid, or the store's error.
Result<scene::Scene> load_slice_scene(store::Store& store, const SliceSpec& slice);

// Returns the first 8 hex digits of `key` (log lines name tables by this short key).
std::string short_key(const table::TableKey& key);

// Returns the non-degenerate triangles of the slice's chain objects in `scene` (what a
// job bounds, i.e. its progress total).
std::uint64_t bounded_triangles(const scene::Scene& scene, scene::Chain chain);

}  // namespace caustics::jobs
