// SPDX-License-Identifier: Apache-2.0
// The per-table requests a worker sends to the cache service, built from a loaded scene:
// the scene's table plans (common/bounds/table_plan.h: what one (light, receiver, chain)
// table needs and nothing view-dependent, DESIGN.md §2) and the meshes they reference.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "common/bounds/table_plan.h"
#include "common/geometry/mesh.h"
#include "common/scene/mesh_hash.h"
#include "common/scene/scene.h"

namespace caustics::net {

// A distinct specular mesh of the scene (deduplicated by content hash).
struct MeshToSend {
    scene::MeshHash hash;
    const geometry::Mesh* mesh = nullptr;  // points into the Scene passed in
    std::size_t canonical_bytes = 0;       // size of canonical_mesh_bytes(*mesh)
};

// The tables a scene calls for and the meshes they reference.
struct SceneRequests {
    std::vector<bounds::TablePlan> tables;  // bounds::plan_tables(scene) order
    std::vector<MeshToSend> meshes;         // unique by hash, first-use order
    std::vector<std::string> skipped;       // chains called for that have no table

    // Returns the index into `meshes` of the mesh hashing to `hash`, which must be the
    // mesh of an object of one of the tables.
    std::size_t mesh_index(const scene::MeshHash& hash) const;
};

// Returns bounds::plan_tables(scene) with the distinct meshes its tables reference. The
// result points into `scene`, which must outlive it. Never fails.
SceneRequests scene_requests(const scene::Scene& scene);

}  // namespace caustics::net
