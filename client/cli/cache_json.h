// SPDX-License-Identifier: Apache-2.0
// JSON forms of the cache records for `caustics-cache --json` (field names are an
// interface: scripts read them; add fields, never rename).
#pragma once

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "client/cli/cache_backend.h"

namespace caustics::cli {

using Json = nlohmann::ordered_json;

// {"key", "meshes": [hex...], "chain", "light", "receiver", "res", "entries",
//  "payload_bytes", "format_version", "checksum" (16 hex digits), "compute_seconds",
//  "created_at", "last_access", "age_seconds" (now - last_access), "producer", "params"}
Json table_json(const TableRow& row, std::int64_t now);

// {"hash", "triangles", "bytes", "created_at"}
Json mesh_json(const MeshRow& mesh);

// {"key", "status", "message"}
Json verify_json(const VerifyRow& result);

// One mesh of `ls --json`: {"hash", "stored", "triangles", "bytes" (both null when the
// mesh is not stored), "tables": [key hex...]}; `stored` may be null, `tables` are the
// tables that use the mesh.
Json listed_mesh_json(const scene::MeshHash& hash, const MeshRow* stored,
                      const std::vector<const TableRow*>& tables);

// {"counters": {name: value, ...} (every statistic not retired, in id order),
//  "store": {"tables", "table_entries", "table_bytes", "meshes", "mesh_bytes",
//            "jobs_unfinished", "file_bytes", "schema_version"}}
Json stats_json(const CacheStats& stats);

// Returns the 16 lowercase hex digits of a 64-bit checksum.
std::string checksum_hex(std::uint64_t checksum);

} // namespace caustics::cli
