// SPDX-License-Identifier: Apache-2.0
// Mesh records for `caustics-cache --server`, which caustics.v1 has no call to list: a
// mesh is seen through the tables that name it. Presence comes from HasMeshes; the
// triangle count from a verified table's tuple space (InspectTable: object k of the
// tuple space is the table's mesh_hashes[k], both in specular-object order), the byte
// count from the canonical grammar (common/scene/mesh_hash.h): 24 + 144 * triangles.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "common/util/result.h"
#include "server/store/store.h"

namespace caustics::cli {

// What the mesh helpers ask of the server.
class MeshSource {
  public:
    virtual ~MeshSource() = default;
    // Returns the subset of `hashes` the server has, in the given order.
    virtual Result<std::vector<scene::MeshHash>> present_meshes(
        const std::vector<scene::MeshHash>& hashes) = 0;
    // Returns the triangle count of each object of table `key`'s tuple space (object
    // order), or nullopt when the table is gone or fails verification.
    virtual Result<std::optional<std::vector<std::uint32_t>>> object_triangles(
        const table::TableKey& key) = 0;
};

// Returns the canonical byte count of a mesh of `triangles` triangles.
std::uint64_t canonical_mesh_size(std::uint64_t triangles);

// Returns a record for each hash of `present` (ordered by hash) with triangles and bytes
// from the first table of `tables` using it whose tuple space can be read; both stay 0
// (bytes 0 = unknown) when none can. created_at is 0 (not sent by the server). Fails
// when a call fails.
Result<std::vector<store::MeshRecord>> describe_meshes(
    MeshSource& source, const std::vector<scene::MeshHash>& present,
    const std::vector<store::TableRecord>& tables);

// Returns the meshes an evict --older-than removed, among `sizes` (present before, with
// sizes): with `present_after` (a real eviction) those no longer present; without (a dry
// run) the ones every user table of which (in `before`) is in `evicted`, but only when
// their bytes and the evicted tables' make up `bytes_freed` exactly (else none: the
// server also removes meshes no table names, which cannot be seen).
std::vector<store::MeshRecord> evicted_meshes(
    const std::vector<store::MeshRecord>& sizes, const std::vector<store::TableRecord>& before,
    const std::vector<store::TableRecord>& evicted,
    const std::optional<std::vector<scene::MeshHash>>& present_after, std::uint64_t bytes_freed);

} // namespace caustics::cli
