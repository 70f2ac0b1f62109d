// SPDX-License-Identifier: Apache-2.0
#include "client/cli/cache_server_meshes.h"

#include <algorithm>
#include <map>
#include <set>

#include "common/scene/mesh_hash.h"

namespace caustics::cli {

std::uint64_t canonical_mesh_size(std::uint64_t triangles) {
    // tag + NUL, u64 count, then 6 vectors of 3 f64 per triangle (mesh_hash.h grammar).
    constexpr std::uint64_t k_head = scene::k_mesh_hash_tag.size() + 1 + 8;
    constexpr std::uint64_t k_triangle = 6 * 3 * 8;
    return k_head + k_triangle * triangles;
}

Result<std::vector<store::MeshRecord>> describe_meshes(
    MeshSource& source, const std::vector<scene::MeshHash>& present,
    const std::vector<store::TableRecord>& tables) {
    std::vector<scene::MeshHash> hashes = present;
    std::sort(hashes.begin(), hashes.end());
    // Tuple spaces read so far (nullopt: that table cannot be read), one call per table.
    std::map<table::TableKey, std::optional<std::vector<std::uint32_t>>> counts;
    std::vector<store::MeshRecord> out;
    for (const scene::MeshHash& hash : hashes) {
        store::MeshRecord record;
        record.hash = hash;
        for (const store::TableRecord& t : tables) {
            const auto at = std::find(t.mesh_hashes.begin(), t.mesh_hashes.end(), hash);
            if (at == t.mesh_hashes.end())
                continue;
            auto it = counts.find(t.key);
            if (it == counts.end()) {
                CAUSTICS_TRY_ASSIGN(auto read, source.object_triangles(t.key));
                it = counts.emplace(t.key, std::move(read)).first;
            }
            const auto& objects = it->second;
            if (!objects || objects->size() != t.mesh_hashes.size())
                continue;  // unreadable, or not one object per mesh hash
            record.triangles = (*objects)[static_cast<std::size_t>(at - t.mesh_hashes.begin())];
            record.bytes = canonical_mesh_size(record.triangles);
            break;
        }
        out.push_back(record);
    }
    return out;
}

std::vector<store::MeshRecord> evicted_meshes(
    const std::vector<store::MeshRecord>& sizes, const std::vector<store::TableRecord>& before,
    const std::vector<store::TableRecord>& evicted,
    const std::optional<std::vector<scene::MeshHash>>& present_after, std::uint64_t bytes_freed) {
    std::vector<store::MeshRecord> out;
    if (present_after) {
        const std::set<scene::MeshHash> still(present_after->begin(), present_after->end());
        for (const store::MeshRecord& m : sizes)
            if (!still.contains(m.hash))
                out.push_back(m);
        return out;
    }
    std::set<table::TableKey> gone;
    std::uint64_t bytes = 0;
    for (const store::TableRecord& t : evicted) {
        gone.insert(t.key);
        bytes += t.payload_bytes;
    }
    for (const store::MeshRecord& m : sizes) {
        bool used = false;  // by a table that stays
        for (const store::TableRecord& t : before)
            if (!gone.contains(t.key) &&
                std::find(t.mesh_hashes.begin(), t.mesh_hashes.end(), m.hash) !=
                    t.mesh_hashes.end())
                used = true;
        if (used)
            continue;
        if (m.bytes == 0)
            return {};  // a size is unknown: the total cannot be checked
        out.push_back(m);
        bytes += m.bytes;
    }
    if (bytes != bytes_freed)
        return {};
    return out;
}

} // namespace caustics::cli
