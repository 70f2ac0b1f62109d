// SPDX-License-Identifier: Apache-2.0
// AdminClient: the cache-maintenance calls of caustics.v1.CacheService (ListTables,
// ListMeshes, GetTableInfo in full, InspectTable, GetStats with every counter and store
// total, VerifyTable, EvictTables, StreamTable as an inspection read) for
// `caustics-cache --server`. It runs every call through CacheClient's
// deadline and retry rule (client_impl.h) and returns plain structs; the worker's calls
// (HasMeshes, StreamTable) stay in CacheClient, which can share this client's channel.
// No gRPC header is included here; the channel type is only forward-declared.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "client/net/cache_client.h"
#include "common/scene/effects.h"
#include "common/scene/mesh_hash.h"
#include "common/table/table.h"
#include "common/util/result.h"

namespace grpc {
class Channel;
}

namespace caustics::net {

// A caustics.v1.TableInfo in full. The fields after `state` are set when complete.
struct RemoteTableRecord {
    table::TableKey key{};
    RemoteTableState state = RemoteTableState::absent;
    std::uint32_t format_version = 0;   // of the stored blob (complete) or the server
    scene::Chain chain = scene::Chain::R;
    std::uint32_t light = 0;
    std::uint32_t receiver = 0;
    std::uint32_t res = 0;
    std::uint64_t entries = 0;
    std::uint64_t serialized_bytes = 0;
    std::uint64_t checksum = 0;              // XXH3-64 of the serialized table
    std::vector<scene::MeshHash> mesh_hashes;  // specular meshes, in object order
    std::int64_t created_unix_ms = 0;
    std::int64_t last_access_unix_ms = 0;
    double compute_ms = 0.0;
    std::string parameters;  // the text hashed into the key (the store row's params)
    std::string producer;    // who computed it, e.g. "caustics-server 0.1.0"

    std::uint64_t job_id = 0;  // pending only
    std::string error;         // failed only
};

// A caustics.v1.MeshInfo: one stored mesh.
struct RemoteMeshRecord {
    scene::MeshHash hash;
    std::uint64_t triangles = 0;
    std::uint64_t bytes = 0;  // canonical byte count
    std::int64_t created_unix_ms = 0;
    std::vector<table::TableKey> tables;  // stored tables using it (ListMeshes only)
};

// InspectTable's answer, less the heat map rows.
struct RemoteInspection {
    RemoteTableRecord record;
    std::vector<std::uint32_t> object_ids;       // the tuple space, in order
    std::vector<std::uint32_t> triangle_counts;  // same order
    std::uint64_t max_entries_per_cell = 0;
    std::uint64_t nonempty_cells = 0;
    std::uint64_t unbounded_entries = 0;
    double max_bound = 0.0;
    std::string spec_json;
};

// One named counter of GetStats.
struct RemoteCounter {
    std::string name;  // store::StatisticInfo::name, e.g. "table_hit"
    std::uint64_t value = 0;
    std::string description;
};

// GetStats' answer in full.
struct RemoteStats {
    ServerStats totals;  // hits ... table_bytes
    std::uint64_t mesh_bytes = 0;
    std::uint32_t jobs_running = 0;
    std::uint32_t jobs_queued = 0;
    std::vector<RemoteCounter> counters;  // every counter, in the server's order
    std::uint64_t table_entries = 0;      // entries of all stored tables
    std::uint64_t jobs_unfinished = 0;    // queued or running job rows in the store
    std::uint64_t file_bytes = 0;         // the server's DB file
    std::uint32_t schema_version = 0;     // of the server's DB file
};

// One VerifyTable result.
struct RemoteVerifyResult {
    table::TableKey key{};
    bool ok = false;
    std::string problem;  // "<verify_status_name>: message" when not ok
    bool evicted = false;
};

// EvictTables' answer.
struct RemoteEvictResult {
    std::vector<table::TableKey> evicted;  // (with dry_run: would be)
    std::vector<table::TableKey> skipped;  // unknown keys, or keys with a running job
    std::uint64_t bytes_freed = 0;         // table blobs, plus meshes for older_than
    std::vector<RemoteMeshRecord> meshes;  // meshes evicted with them (older_than only)
};

class AdminClient {
  public:
    // A client over `channel`; `target` names it in messages.
    AdminClient(std::shared_ptr<grpc::Channel> channel, std::string target,
                ClientOptions options = {});
    ~AdminClient();
    AdminClient(const AdminClient&) = delete;
    AdminClient& operator=(const AdminClient&) = delete;

    // Returns a client of HOST:PORT over an insecure channel that accepts replies up to
    // 256 MiB (a ListTables of many tables); no I/O happens yet.
    static std::unique_ptr<AdminClient> connect(const std::string& target,
                                                ClientOptions options = {});

    // Returns the channel (to build a CacheClient on the same connection).
    std::shared_ptr<grpc::Channel> channel() const;

    // Returns success once connected; io_error ("cannot connect to server T...") fast
    // when the connection is refused, after connect_timeout when nothing answers.
    Result<void> wait_connected();

    // Returns the stored tables (of `mesh` only, when given), newest first. Fails
    // io_error on transport errors or a malformed reply.
    Result<std::vector<RemoteTableRecord>> list_tables(std::optional<scene::MeshHash> mesh);

    // Returns every stored mesh, ordered by hash, with the tables using it. Fails io_error
    // on transport errors or a malformed reply.
    Result<std::vector<RemoteMeshRecord>> list_meshes();

    // Returns GetTableInfo's answer in full (state absent when nothing is known).
    Result<RemoteTableRecord> table_record(const table::TableKey& key);

    // Returns InspectTable's answer, or nullopt when the server has no such table (or
    // found it corrupt: the server then evicts and counts it).
    Result<std::optional<RemoteInspection>> inspect_table(const table::TableKey& key);

    // Returns every counter and the store totals of the server.
    Result<RemoteStats> stats();

    // Verifies `key` (nullopt: every stored table); with evict_corrupt the server
    // evicts failing tables. Fails not_found for an unknown single key.
    Result<std::vector<RemoteVerifyResult>> verify(std::optional<table::TableKey> key,
                                                   bool evict_corrupt);

    // Evicts `keys` (with dry_run: reports what would go). Fails invalid_argument
    // for an empty list.
    Result<RemoteEvictResult> evict_keys(std::span<const table::TableKey> keys, bool dry_run);

    // Evicts tables not accessed for `age_seconds` (> 0) and meshes nothing uses.
    Result<RemoteEvictResult> evict_older_than(std::int64_t age_seconds, bool dry_run);

    // Returns the complete table `key` decoded (table_io checks the checksum), read
    // with StreamTable's inspect flag: the server counts nothing (bytes_served,
    // tables_served) and leaves its last_access. The bands are reassembled as
    // CacheClient::fetch_table does (stream_table: each band's key checked, a dropped
    // stream resumed at the first missing band). Fails not_found when the server has no
    // complete table, io_error when the bands are inconsistent or do not decode.
    Result<table::Table> inspect_fetch(const table::TableKey& key);

    // True once a call failed on a timeout or connection failure after its retries.
    bool failed() const;

  private:
    std::unique_ptr<CacheClient::Impl> m_impl;
};

}  // namespace caustics::net
