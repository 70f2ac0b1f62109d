// SPDX-License-Identifier: Apache-2.0
#include "client/net/table_spec.h"

#include <algorithm>

#include "common/util/check.h"

namespace caustics::net {

std::size_t SceneRequests::mesh_index(const scene::MeshHash& hash) const {
    const auto it = std::find_if(meshes.begin(), meshes.end(),
                                 [&](const MeshToSend& m) { return m.hash == hash; });
    CAUSTICS_CHECK(it != meshes.end());
    return static_cast<std::size_t>(it - meshes.begin());
}

SceneRequests scene_requests(const scene::Scene& scene) {
    bounds::ScenePlan plan = bounds::plan_tables(scene);
    SceneRequests out;
    out.tables = std::move(plan.tables);
    out.skipped = std::move(plan.skipped);
    for (const bounds::TablePlan& table : out.tables)
        for (const bounds::PlanObject& o : table.objects) {
            const bool known = std::any_of(out.meshes.begin(), out.meshes.end(),
                                           [&](const MeshToSend& m) { return m.hash == o.mesh_hash; });
            if (known)
                continue;
            const geometry::Mesh& mesh = scene.mesh_of(o.object_id);
            out.meshes.push_back(
                MeshToSend{o.mesh_hash, &mesh, scene::canonical_mesh_bytes(mesh).size()});
        }
    return out;
}

}  // namespace caustics::net
