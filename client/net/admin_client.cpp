// SPDX-License-Identifier: Apache-2.0
#include "client/net/admin_client.h"

#include <grpcpp/grpcpp.h>

#include "caustics/v1/cache_service.grpc.pb.h"
#include "client/net/client_impl.h"
#include "client/net/grpc_channel.h"
#include "client/net/proto_convert.h"

namespace caustics::net {
namespace {

tl::unexpected<Error> malformed(const CacheClient::Impl& impl, const char* what,
                                const std::string& detail) {
    return fail(ErrorCode::io_error, impl.prefix(what) + "malformed reply: " + detail);
}

// Returns the record of `info`, or the reason it is malformed.
Result<RemoteTableRecord> record_of(const v1::TableInfo& info) {
    RemoteTableRecord r;
    const auto key = codec::key_from_bytes(info.table_key(), "table_key");
    if (!key)
        return fail(ErrorCode::io_error, "a table key is not 16 bytes");
    r.key = *key;
    r.state = state_from_proto(info.state());
    r.format_version = info.table_format_version();
    if (r.state == RemoteTableState::complete) {
        // caustics.v1.Chain numbers the canonical order from 1 (CHAIN_R = 1 ... TT = 6).
        const int chain = static_cast<int>(info.chain());
        if (chain < 1 || chain > 6)
            return fail(ErrorCode::io_error, "unknown chain " + std::to_string(chain));
        r.chain = static_cast<scene::Chain>(chain - 1);
    }
    r.light = info.light_index();
    r.receiver = info.receiver_index();
    r.res = info.grid_resolution();
    r.entries = info.entry_count();
    r.serialized_bytes = info.serialized_bytes();
    r.checksum = info.checksum();
    for (const std::string& bytes : info.mesh_hashes()) {
        const auto hash = codec::mesh_hash_from_bytes(bytes, "mesh_hash");
        if (!hash)
            return fail(ErrorCode::io_error, "a mesh hash is not 16 bytes");
        r.mesh_hashes.push_back(*hash);
    }
    r.created_unix_ms = info.created_unix_ms();
    r.last_access_unix_ms = info.last_access_unix_ms();
    r.compute_ms = info.compute_ms();
    r.parameters = info.parameters();
    r.producer = info.producer();
    r.job_id = info.job_id();
    r.error = info.error_message();
    return r;
}

Result<std::vector<table::TableKey>> keys_of(
    const google::protobuf::RepeatedPtrField<std::string>& list) {
    std::vector<table::TableKey> keys;
    for (const std::string& bytes : list) {
        const auto key = codec::key_from_bytes(bytes, "table_key");
        if (!key)
            return fail(ErrorCode::io_error, "a table key is not 16 bytes");
        keys.push_back(*key);
    }
    return keys;
}

// Returns the records of `list`, or the reason one is malformed.
Result<std::vector<RemoteMeshRecord>> meshes_of(
    const google::protobuf::RepeatedPtrField<v1::MeshInfo>& list) {
    std::vector<RemoteMeshRecord> out;
    for (const v1::MeshInfo& m : list) {
        const auto hash = codec::mesh_hash_from_bytes(m.mesh_hash(), "mesh_hash");
        if (!hash)
            return fail(ErrorCode::io_error, "a mesh hash is not 16 bytes");
        CAUSTICS_TRY_ASSIGN(auto tables, keys_of(m.table_keys()));
        out.push_back(RemoteMeshRecord{*hash, m.triangles(), m.bytes(), m.created_unix_ms(),
                                       std::move(tables)});
    }
    return out;
}

// Runs EvictTables (by keys or by age) and returns its answer; io_error for a reply
// with a malformed key or hash, otherwise fails as the call does.
Result<RemoteEvictResult> evict_tables(CacheClient::Impl& impl,
                                       const v1::EvictTablesRequest& request) {
    v1::EvictTablesResponse reply;
    CAUSTICS_TRY(impl.unary("EvictTables", &CacheStub::EvictTables, request, &reply));
    auto evicted = keys_of(reply.evicted_keys());
    auto skipped = keys_of(reply.skipped_keys());  // empty when evicting by age
    auto meshes = meshes_of(reply.evicted_meshes());  // empty when evicting by keys
    if (!evicted || !skipped)
        return malformed(impl, "EvictTables", "a table key is not 16 bytes");
    if (!meshes)
        return malformed(impl, "EvictTables", meshes.error().message);
    return RemoteEvictResult{std::move(*evicted), std::move(*skipped), reply.bytes_freed(),
                             std::move(*meshes)};
}

}  // namespace

AdminClient::AdminClient(std::shared_ptr<grpc::Channel> channel, std::string target,
                         ClientOptions options)
    : m_impl(std::make_unique<CacheClient::Impl>(std::move(channel), std::move(target),
                                                 std::move(options))) {}

AdminClient::~AdminClient() = default;

std::unique_ptr<AdminClient> AdminClient::connect(const std::string& target,
                                                  ClientOptions options) {
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(256 << 20);
    auto channel = insecure_channel(target, args);
    return std::make_unique<AdminClient>(std::move(channel), target, std::move(options));
}

std::shared_ptr<grpc::Channel> AdminClient::channel() const { return m_impl->m_channel; }

Result<void> AdminClient::wait_connected() { return m_impl->wait_connected(); }

bool AdminClient::failed() const { return m_impl->m_failed.load(); }

Result<std::vector<RemoteTableRecord>> AdminClient::list_tables(
    std::optional<scene::MeshHash> mesh) {
    v1::ListTablesRequest request;
    if (mesh)
        request.set_mesh_hash(codec::mesh_hash_bytes(*mesh));
    v1::ListTablesResponse reply;
    CAUSTICS_TRY(m_impl->unary("ListTables", &CacheStub::ListTables, request, &reply));
    std::vector<RemoteTableRecord> out;
    out.reserve(static_cast<std::size_t>(reply.tables_size()));
    for (const v1::TableInfo& info : reply.tables()) {
        auto record = record_of(info);
        if (!record)
            return malformed(*m_impl, "ListTables", record.error().message);
        out.push_back(std::move(*record));
    }
    return out;
}

Result<std::vector<RemoteMeshRecord>> AdminClient::list_meshes() {
    v1::ListMeshesResponse reply;
    CAUSTICS_TRY(
        m_impl->unary("ListMeshes", &CacheStub::ListMeshes, v1::ListMeshesRequest{}, &reply));
    auto meshes = meshes_of(reply.meshes());
    if (!meshes)
        return malformed(*m_impl, "ListMeshes", meshes.error().message);
    return meshes;
}

Result<RemoteTableRecord> AdminClient::table_record(const table::TableKey& key) {
    v1::GetTableInfoRequest request;
    request.set_table_key(codec::key_bytes(key));
    v1::TableInfo reply;
    CAUSTICS_TRY(
        m_impl->unary("GetTableInfo", &CacheStub::GetTableInfo, request, &reply));
    auto record = record_of(reply);
    if (!record)
        return malformed(*m_impl, "GetTableInfo", record.error().message);
    if (record->key != key)
        return malformed(*m_impl, "GetTableInfo", "the reply is about another key");
    return record;
}

Result<std::optional<RemoteInspection>> AdminClient::inspect_table(const table::TableKey& key) {
    v1::InspectTableRequest request;
    request.set_table_key(codec::key_bytes(key));
    v1::InspectTableResponse reply;
    auto called = m_impl->unary("InspectTable", &CacheStub::InspectTable, request, &reply);
    if (!called && called.error().code == ErrorCode::not_found)
        return std::optional<RemoteInspection>();
    CAUSTICS_TRY(called);
    RemoteInspection out;
    auto record = record_of(reply.info());
    if (!record)
        return malformed(*m_impl, "InspectTable", record.error().message);
    out.record = std::move(*record);
    out.object_ids.assign(reply.object_ids().begin(), reply.object_ids().end());
    out.triangle_counts.assign(reply.triangle_counts().begin(), reply.triangle_counts().end());
    if (out.object_ids.size() != out.triangle_counts.size())
        return malformed(*m_impl, "InspectTable", "object_ids and triangle_counts differ in size");
    out.max_entries_per_cell = reply.max_entries_per_cell();
    out.nonempty_cells = reply.nonempty_cells();
    out.unbounded_entries = reply.unbounded_entries();
    out.max_bound = reply.max_bound();
    out.spec_json = reply.spec_json();
    return std::optional<RemoteInspection>(std::move(out));
}

Result<RemoteStats> AdminClient::stats() {
    v1::GetStatsRequest request;
    v1::GetStatsResponse reply;
    CAUSTICS_TRY(m_impl->unary("GetStats", &CacheStub::GetStats, request, &reply));
    RemoteStats s;
    s.totals = server_stats_from_proto(reply);
    s.mesh_bytes = reply.mesh_bytes();
    s.jobs_running = reply.jobs_running();
    s.jobs_queued = reply.jobs_queued();
    for (const v1::Counter& c : reply.counters())
        s.counters.push_back(RemoteCounter{c.name(), c.value(), c.description()});
    s.table_entries = reply.table_entries();
    s.jobs_unfinished = reply.jobs_unfinished();
    s.file_bytes = reply.file_bytes();
    s.schema_version = reply.schema_version();
    return s;
}

Result<std::vector<RemoteVerifyResult>> AdminClient::verify(std::optional<table::TableKey> key,
                                                            bool evict_corrupt) {
    v1::VerifyTableRequest request;
    if (key)
        request.set_table_key(codec::key_bytes(*key));
    request.set_evict_corrupt(evict_corrupt);
    v1::VerifyTableResponse reply;
    CAUSTICS_TRY(m_impl->unary("VerifyTable", &CacheStub::VerifyTable, request, &reply));
    std::vector<RemoteVerifyResult> out;
    for (const v1::VerifyResult& r : reply.results()) {
        const auto k = codec::key_from_bytes(r.table_key(), "table_key");
        if (!k)
            return malformed(*m_impl, "VerifyTable", "a table key is not 16 bytes");
        out.push_back(RemoteVerifyResult{*k, r.ok(), r.problem(), r.evicted()});
    }
    return out;
}

Result<RemoteEvictResult> AdminClient::evict_keys(std::span<const table::TableKey> keys,
                                                  bool dry_run) {
    if (keys.empty())
        return fail(ErrorCode::invalid_argument, m_impl->prefix("EvictTables") + "no keys");
    v1::EvictTablesRequest request;
    for (const table::TableKey& k : keys)
        request.add_table_keys(codec::key_bytes(k));
    request.set_dry_run(dry_run);
    return evict_tables(*m_impl, request);
}

Result<RemoteEvictResult> AdminClient::evict_older_than(std::int64_t age_seconds,
                                                        bool dry_run) {
    if (age_seconds <= 0)
        return fail(ErrorCode::invalid_argument,
                    m_impl->prefix("EvictTables") + "the age must be > 0 seconds");
    v1::EvictTablesRequest request;
    request.set_older_than_seconds(age_seconds);
    request.set_dry_run(dry_run);
    return evict_tables(*m_impl, request);
}

Result<table::Table> AdminClient::inspect_fetch(const table::TableKey& key) {
    return stream_table(*m_impl, key, true, {});
}

}  // namespace caustics::net
