// SPDX-License-Identifier: Apache-2.0
#include "client/cli/cache_json.h"

#include "common/table/key_text.h"
#include <cstdio>
#include <string>

namespace caustics::cli {

std::string checksum_hex(std::uint64_t checksum) {
    char text[24];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(checksum));
    return text;
}

Json table_json(const TableRow& row, std::int64_t now) {
    Json meshes = Json::array();
    for (const auto& hash : row.mesh_hashes)
        meshes.push_back(hash.to_hex());
    Json j;
    j["key"] = table::key_to_hex(row.key);
    j["meshes"] = std::move(meshes);
    j["chain"] = std::string(scene::chain_name(row.chain));
    j["light"] = row.light;
    j["receiver"] = row.receiver;
    j["res"] = row.res;
    j["entries"] = row.entries;
    j["payload_bytes"] = row.payload_bytes;
    j["format_version"] = row.format_version;
    j["checksum"] = checksum_hex(row.checksum);
    j["compute_seconds"] = row.compute_seconds;
    j["created_at"] = row.created_at;
    j["last_access"] = row.last_access;
    j["age_seconds"] = now - row.last_access;
    j["producer"] = row.producer;
    j["params"] = row.params;
    return j;
}

Json mesh_json(const MeshRow& mesh) {
    Json j;
    j["hash"] = mesh.hash.to_hex();
    j["triangles"] = mesh.triangles;
    j["bytes"] = mesh.bytes;
    j["created_at"] = mesh.created_at;
    return j;
}

Json verify_json(const VerifyRow& result) {
    Json j;
    j["key"] = table::key_to_hex(result.key);
    j["status"] = std::string(verify_status_name(result.status));
    j["message"] = result.message;
    return j;
}

Json listed_mesh_json(const scene::MeshHash& hash, const MeshRow* stored,
                      const std::vector<const TableRow*>& tables) {
    Json j;
    j["hash"] = hash.to_hex();
    j["stored"] = stored != nullptr;
    j["triangles"] = stored ? Json(stored->triangles) : Json(nullptr);
    j["bytes"] = stored ? Json(stored->bytes) : Json(nullptr);
    j["tables"] = Json::array();
    for (const auto* t : tables)
        j["tables"].push_back(table::key_to_hex(t->key));
    return j;
}

Json stats_json(const CacheStats& stats) {
    Json counters = Json::object();
    for (const CounterRow& c : stats.counters)
        counters[c.name] = c.value;
    const StoreTotals& s = stats.summary;
    Json totals;
    totals["tables"] = s.tables;
    totals["table_entries"] = s.table_entries;
    totals["table_bytes"] = s.table_bytes;
    totals["meshes"] = s.meshes;
    totals["mesh_bytes"] = s.mesh_bytes;
    totals["jobs_unfinished"] = s.jobs_unfinished;
    totals["file_bytes"] = s.file_bytes;
    totals["schema_version"] = s.schema_version;
    Json j;
    j["counters"] = std::move(counters);
    j["store"] = std::move(totals);
    return j;
}

} // namespace caustics::cli
