// SPDX-License-Identifier: Apache-2.0
// What `caustics-cache` shows, in its own types: a backend converts into them from the
// store's records (offline, --db: cache_db_backend.cpp) or from the caustics.v1 replies
// (--server: cache_server_meshes.cpp), so the commands depend on neither.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/scene/effects.h"
#include "common/scene/mesh_hash.h"
#include "common/table/table.h"

namespace caustics::cli {

// One stored table (its row; the payload is fetched separately).
struct TableRow {
    table::TableKey key{};
    std::vector<scene::MeshHash> mesh_hashes;  // the chain's specular meshes, object order
    scene::Chain chain = scene::Chain::R;
    std::uint32_t light = 0;     // light index in the scene of the first requester
    std::uint32_t receiver = 0;  // receiver index likewise
    std::uint32_t res = 0;       // res x res cells
    std::string params;          // the table header's parameters text
    std::string producer;        // who computed it
    std::uint32_t format_version = 0;
    std::uint64_t entries = 0;
    std::uint64_t payload_bytes = 0;  // serialized size
    std::uint64_t checksum = 0;       // XXH3-64 of the payload
    std::int64_t created_at = 0;      // unix seconds
    std::int64_t last_access = 0;     // unix seconds of the last use by a worker
    double compute_seconds = 0.0;     // wall time of the precompute
};

// One stored mesh.
struct MeshRow {
    scene::MeshHash hash;
    std::uint64_t triangles = 0;
    std::uint64_t bytes = 0;      // canonical byte count
    std::int64_t created_at = 0;  // unix seconds
};

// One persistent counter, in the store's order (retired counters left out).
struct CounterRow {
    std::string name;  // snake_case, as in --json
    std::int64_t value = 0;
    std::string description;
};

// Totals over the whole store.
struct StoreTotals {
    std::uint64_t tables = 0;
    std::uint64_t table_entries = 0;
    std::uint64_t table_bytes = 0;
    std::uint64_t meshes = 0;
    std::uint64_t mesh_bytes = 0;
    std::uint64_t jobs_unfinished = 0;
    std::uint64_t file_bytes = 0;
    int schema_version = 0;
};

// Counters and totals, as `caustics-cache stats` prints them.
struct CacheStats {
    std::vector<CounterRow> counters;
    StoreTotals summary;
};

// The outcome of checking one stored table (names as the store and VerifyTable spell
// them).
enum class VerifyStatus {
    ok,
    missing,
    size_mismatch,
    checksum_mismatch,
    format_newer,
    undecodable,
    header_mismatch,
};

// Returns "ok", "missing", "size_mismatch", ... for `status`.
std::string_view verify_status_name(VerifyStatus status);

struct VerifyRow {
    table::TableKey key{};
    VerifyStatus status = VerifyStatus::ok;
    std::string message;  // empty when ok, else what differs
};

// What an age-based eviction removed (or, with --dry-run, would remove).
struct EvictReport {
    std::vector<TableRow> tables;
    std::vector<MeshRow> meshes;
    std::uint64_t bytes = 0;  // payload + mesh bytes freed
};

}  // namespace caustics::cli
