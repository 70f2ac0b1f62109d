// SPDX-License-Identifier: Apache-2.0
// The per-table requests a worker sends to the cache service, built from a loaded scene:
// what one (light, receiver, chain) table needs and nothing view-dependent (DESIGN.md §2).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "common/bounds/bound_params.h"
#include "common/bounds/table_key.h"
#include "common/geometry/receiver.h"
#include "common/geometry/vec.h"
#include "common/scene/mesh_hash.h"
#include "common/scene/scene.h"
#include "common/table/table.h"

namespace caustics::net {

// One specular object of a table's tuple space, as the server needs it.
struct SpecularObjectSpec {
    int object = 0;                  // object id in the scene (CONTRACT.md)
    scene::MeshHash mesh_hash;       // content hash of its world-space mesh
    std::size_t mesh = 0;            // index into SceneRequests::meshes (worker side)
    std::uint32_t triangle_count = 0;
    scene::MaterialType material = scene::MaterialType::conductor;
    Real ior = 1.5;                  // dielectric only
    Vec3 eta{1.0};                   // conductor only (not a bound input; informative)
    Vec3 k{0.0};                     // conductor only (not a bound input; informative)
    bool two_sided = false;          // the object's "two_sided" flag
};

// Everything one table depends on (the inputs of bounds::table_key and compute_table).
struct TableRequest {
    bounds::TableSpec spec;          // chain, light index, receiver index
    table::TableKey key{};           // bounds::table_key(scene, spec, params), computed here
    Vec3 light_position{0.0};
    geometry::Receiver receiver;
    bool receiver_two_sided = false;
    int grid_resolution = 0;
    bounds::BoundParams params;
    std::vector<SpecularObjectSpec> objects;  // specular_objects_for(scene, chain) order
};

// A distinct specular mesh of the scene (deduplicated by content hash).
struct MeshToSend {
    scene::MeshHash hash;
    const geometry::Mesh* mesh = nullptr;  // points into the Scene passed in
    std::size_t canonical_bytes = 0;       // size of canonical_mesh_bytes(*mesh)
};

// The tables a scene calls for and the meshes they reference.
struct SceneRequests {
    std::vector<TableRequest> tables;  // compute_tables order: chain, light, receiver
    std::vector<MeshToSend> meshes;    // unique by hash, first-use order
    std::vector<std::string> skipped;  // chains called for that have no table, with reason
};

// Returns the requests of every table compute_tables(scene) would compute (one-bounce
// chains R and T in scene.effects with a specular object, every light and receiver),
// with keys equal to bounds::table_key. Hashes every specular mesh once. The result
// points into `scene`, which must outlive it. Never fails.
SceneRequests scene_requests(const scene::Scene& scene);

// Returns the key as 32 lowercase hex digits.
std::string key_hex(const table::TableKey& key);

// Returns the first 12 hex digits of the key, for log lines.
std::string short_key(const table::TableKey& key);

}  // namespace caustics::net
