// SPDX-License-Identifier: Apache-2.0
#include "client/net/cache_client.h"

#include <atomic>
#include <mutex>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "caustics/v1/cache_service.grpc.pb.h"
#include "client/net/client_impl.h"
#include "client/net/grpc_channel.h"
#include "client/net/proto_convert.h"
#include "common/table/key_text.h"

namespace caustics::net {

CacheClient::CacheClient(std::shared_ptr<grpc::Channel> channel, std::string target,
                         ClientOptions options, Transport transport)
    : m_impl(std::make_unique<Impl>(std::move(channel), std::move(target),
                                    std::move(options))) {
    m_impl->m_in_process = transport == Transport::in_process;
}

CacheClient::~CacheClient() = default;

std::unique_ptr<CacheClient> CacheClient::connect(const std::string& target,
                                                  ClientOptions options) {
    grpc::ChannelArguments args;
    // One connection per client (workers and the load test's clients do not share one).
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    args.SetMaxReceiveMessageSize(8 << 20);
    auto channel = insecure_channel(target, args);
    return std::make_unique<CacheClient>(std::move(channel), target, std::move(options));
}

Result<void> CacheClient::wait_connected() { return m_impl->wait_connected(); }

bool CacheClient::failed() const { return m_impl->m_failed.load(); }

ClientStats CacheClient::stats() const {
    std::lock_guard lock(m_impl->m_mutex);
    return m_impl->m_stats;
}

const std::string& CacheClient::target() const { return m_impl->m_target; }

Result<RemoteTableInfo> CacheClient::table_info(const table::TableKey& key) {
    v1::GetTableInfoRequest request;
    request.set_table_key(codec::key_bytes(key));
    v1::TableInfo reply;
    CAUSTICS_TRY(
        m_impl->unary("GetTableInfo", &CacheStub::GetTableInfo, request, &reply));
    RemoteTableInfo info;
    info.key = key;
    info.state = state_from_proto(reply.state());
    info.entry_count = reply.entry_count();
    info.serialized_bytes = reply.serialized_bytes();
    info.band_count = reply.band_count();
    info.job_id = reply.job_id();
    info.error = reply.error_message();
    return info;
}

Result<std::vector<scene::MeshHash>> CacheClient::missing_meshes(
    std::span<const scene::MeshHash> hashes) {
    v1::HasMeshesRequest request;
    for (const scene::MeshHash& h : hashes)
        request.add_mesh_hashes(codec::mesh_hash_bytes(h));
    v1::HasMeshesResponse reply;
    CAUSTICS_TRY(m_impl->unary("HasMeshes", &CacheStub::HasMeshes, request, &reply));
    std::vector<scene::MeshHash> missing;
    for (const std::string& bytes : reply.missing()) {
        auto hash = codec::mesh_hash_from_bytes(bytes, "mesh_hash");
        if (!hash)
            return fail(ErrorCode::io_error, m_impl->prefix("HasMeshes") +
                                                 "a missing hash is not 16 bytes");
        missing.push_back(*hash);
    }
    return missing;
}

Result<bool> CacheClient::upload_mesh(const scene::MeshHash& hash,
                                      const geometry::Mesh& mesh) {
    const std::vector<std::uint8_t> bytes = scene::canonical_mesh_bytes(mesh);
    const std::size_t chunk = std::max<std::size_t>(1, m_impl->m_options.upload_chunk_bytes);
    v1::UploadMeshResponse reply;
    std::uint64_t sent = 0;
    CAUSTICS_TRY(m_impl->with_retries(
        "UploadMesh", m_impl->m_options.call_timeout, [&](grpc::ClientContext& ctx, bool&) {
            reply.Clear();
            sent = 0;
            auto writer = m_impl->m_stub->UploadMesh(&ctx, &reply);
            std::size_t offset = 0;
            do {
                v1::UploadMeshRequest message;
                if (offset == 0) {
                    message.set_mesh_hash(codec::mesh_hash_bytes(hash));
                    message.set_total_bytes(bytes.size());
                    message.set_triangle_count(mesh.triangle_count());
                }
                const std::size_t n = std::min(chunk, bytes.size() - offset);
                message.set_data(bytes.data() + offset, n);
                // false: the server ended the call (it has the mesh, or refused it).
                if (!writer->Write(message))
                    break;
                offset += n;
                sent += n;
            } while (offset < bytes.size());
            writer->WritesDone();
            return writer->Finish();
        }));
    {
        std::lock_guard lock(m_impl->m_mutex);
        ++m_impl->m_stats.meshes_uploaded;
        m_impl->m_stats.upload_bytes += sent;
    }
    return reply.already_present();
}

Result<PrecomputeTicket> CacheClient::request_precompute(const bounds::TablePlan& table) {
    v1::RequestPrecomputeRequest request;
    codec::plan_to_proto(table, request.mutable_spec());
    request.set_expected_table_key(codec::key_bytes(table.key));
    v1::RequestPrecomputeResponse reply;
    CAUSTICS_TRY(
        m_impl->unary("RequestPrecompute", &CacheStub::RequestPrecompute, request, &reply));
    PrecomputeTicket ticket;
    const auto key = codec::key_from_bytes(reply.table_key(), "table_key");
    if (!key || *key != table.key)
        return fail(ErrorCode::io_error,
                    m_impl->prefix("RequestPrecompute") + "the server's key " +
                        (key ? table::key_to_hex(*key) : std::string("(malformed)")) +
                        " differs from the local key " + table::key_to_hex(table.key));
    ticket.key = *key;
    ticket.complete = reply.state() == v1::TABLE_STATE_COMPLETE;
    ticket.job_id = reply.job_id();
    ticket.coalesced = reply.coalesced();
    return ticket;
}

Result<ServerStats> CacheClient::server_stats() {
    v1::GetStatsRequest request;
    v1::GetStatsResponse reply;
    CAUSTICS_TRY(m_impl->unary("GetStats", &CacheStub::GetStats, request, &reply));
    return server_stats_from_proto(reply);
}

}  // namespace caustics::net
