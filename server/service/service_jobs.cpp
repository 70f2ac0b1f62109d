// SPDX-License-Identifier: Apache-2.0
// CacheServiceImpl: mesh ingest and precompute handlers (UploadMesh, HasMeshes,
// RequestPrecompute, WatchJob).
#include <chrono>

#include <fmt/format.h>

#include "common/table/key_text.h"
#include "common/table/table.h"
#include "server/service/cache_service.h"
#include "server/service/convert.h"
#include "server/service/status.h"

namespace caustics::service {
namespace {

using grpc::Status;
using grpc::StatusCode;

// Header and per-triangle sizes of canonical mesh bytes (common/scene/mesh_hash.h).
constexpr std::uint64_t k_mesh_header_bytes = 24;
constexpr std::uint64_t k_mesh_triangle_bytes = 144;
constexpr int k_max_hashes_per_call = 65536;

}  // namespace

CacheServiceImpl::CacheServiceImpl(CacheCore& core, ServiceLimits limits)
    : m_core(core), m_limits(std::move(limits)) {}

Status CacheServiceImpl::UploadMesh(grpc::ServerContext* context,
                                    grpc::ServerReader<v1::UploadMeshRequest>* reader,
                                    v1::UploadMeshResponse* response) {
    return guarded("UploadMesh", [&]() -> Status {
        if (Status s = check_token(*context, m_limits.token); !s.ok())
            return s;
        v1::UploadMeshRequest msg;
        if (!reader->Read(&msg))
            return Status(StatusCode::INVALID_ARGUMENT, "upload: empty stream");
        const auto hash = mesh_hash_from_bytes(msg.mesh_hash(), "upload: mesh_hash");
        if (!hash)
            return to_status(hash.error());
        const std::uint64_t total = msg.total_bytes();
        const std::uint64_t triangles = msg.triangle_count();
        if (total > m_limits.max_mesh_bytes)
            return Status(StatusCode::RESOURCE_EXHAUSTED,
                          fmt::format("upload: mesh of {} bytes exceeds the server's limit of "
                                      "{} bytes (--max-mesh-bytes)",
                                      total, m_limits.max_mesh_bytes));
        if (total < k_mesh_header_bytes ||
            triangles > (total - k_mesh_header_bytes) / k_mesh_triangle_bytes ||
            total != k_mesh_header_bytes + k_mesh_triangle_bytes * triangles)
            return Status(StatusCode::INVALID_ARGUMENT,
                          fmt::format("upload: total_bytes {} does not match triangle_count {} "
                                      "(expected 24 + 144 * count)",
                                      total, triangles));
        const auto present = m_core.has_mesh(*hash);
        if (!present)
            return to_status(present.error());
        response->set_mesh_hash(msg.mesh_hash());
        if (*present) {
            // Idempotent: end the call now; the client's remaining writes are dropped.
            response->set_already_present(true);
            response->set_bytes_received(msg.data().size());
            return Status::OK;
        }
        std::vector<std::uint8_t> bytes;
        const auto append = [&](const std::string& data) {
            if (data.size() > total - bytes.size())
                return false;
            bytes.insert(bytes.end(), data.begin(), data.end());
            return true;
        };
        bool ok = append(msg.data());
        while (ok && reader->Read(&msg))
            ok = append(msg.data());
        if (!ok)
            return Status(StatusCode::INVALID_ARGUMENT,
                          fmt::format("upload: more than the declared {} bytes", total));
        if (bytes.size() < total)
            return Status(StatusCode::INVALID_ARGUMENT,
                          fmt::format("upload: stream ended after {} of {} bytes (truncated)",
                                      bytes.size(), total));
        const auto stored = m_core.put_mesh(*hash, bytes);
        if (!stored)
            return to_status(stored.error());
        log::info(fmt::format("mesh {} {} ({} triangles, {} bytes)",
                              hash->to_hex().substr(0, table::k_log_key_digits),
                              *stored ? "stored" : "already present", triangles, total));
        response->set_already_present(!*stored);
        response->set_bytes_received(bytes.size());
        return Status::OK;
    });
}

Status CacheServiceImpl::HasMeshes(grpc::ServerContext* context,
                                   const v1::HasMeshesRequest* request,
                                   v1::HasMeshesResponse* response) {
    return guarded("HasMeshes", [&]() -> Status {
        if (Status s = check_token(*context, m_limits.token); !s.ok())
            return s;
        if (request->mesh_hashes_size() > k_max_hashes_per_call)
            return Status(StatusCode::RESOURCE_EXHAUSTED,
                          fmt::format("HasMeshes: at most {} hashes per call",
                                      k_max_hashes_per_call));
        std::vector<scene::MeshHash> hashes;
        for (int k = 0; k < request->mesh_hashes_size(); ++k) {
            auto h = mesh_hash_from_bytes(request->mesh_hashes(k),
                                          fmt::format("mesh_hashes[{}]", k));
            if (!h)
                return to_status(h.error());
            hashes.push_back(*h);
        }
        const auto missing = m_core.missing_meshes(hashes);
        if (!missing)
            return to_status(missing.error());
        for (const scene::MeshHash& h : *missing)
            response->add_missing(mesh_hash_bytes(h));
        return Status::OK;
    });
}

Status CacheServiceImpl::RequestPrecompute(grpc::ServerContext* context,
                                           const v1::RequestPrecomputeRequest* request,
                                           v1::RequestPrecomputeResponse* response) {
    return guarded("RequestPrecompute", [&]() -> Status {
        if (Status s = check_token(*context, m_limits.token); !s.ok())
            return s;
        if (!request->has_spec())
            return Status(StatusCode::INVALID_ARGUMENT, "RequestPrecompute: spec not set");
        auto plan = codec::plan_from_proto(request->spec());
        if (!plan)
            return to_status(plan.error());
        std::optional<table::TableKey> expected;
        if (!request->expected_table_key().empty()) {
            auto k = key_from_bytes(request->expected_table_key(), "expected_table_key");
            if (!k)
                return to_status(k.error());
            expected = *k;
        }
        const auto out = m_core.request_table(std::move(*plan), expected);
        if (!out)
            return to_status(out.error());
        using K = RequestOutcome::Kind;
        if (out->kind == K::queue_full)
            return Status(StatusCode::RESOURCE_EXHAUSTED,
                          "RequestPrecompute: the job queue is full (--max-queued); retry later");
        if (out->kind == K::stopping)
            return Status(StatusCode::UNAVAILABLE, "RequestPrecompute: the server is stopping");
        response->set_table_key(key_bytes(out->key));
        response->set_state(out->kind == K::complete ? v1::TABLE_STATE_COMPLETE
                                                     : v1::TABLE_STATE_PENDING);
        response->set_job_id(out->job_id);
        response->set_coalesced(out->coalesced);
        response->set_table_format_version(table::k_table_format_version);
        response->set_key_description(out->key_description);
        log::debug(fmt::format("request table {}: {}", table::short_key(out->key),
                               out->kind == K::complete ? "hit" : "miss"));
        return Status::OK;
    });
}

Status CacheServiceImpl::report_stored_state(const table::TableKey& key,
                                             grpc::ServerWriter<v1::JobProgress>* writer) {
    const auto st = m_core.table_status(key);
    if (!st)
        return to_status(st.error());
    v1::JobProgress msg;
    msg.set_table_key(key_bytes(key));
    msg.set_table_format_version(table::k_table_format_version);
    switch (st->state) {
    case TableState::complete: msg.set_state(v1::JOB_STATE_SUCCEEDED); break;
    case TableState::failed:
        msg.set_state(v1::JOB_STATE_FAILED);
        msg.set_error_message(st->error);
        break;
    case TableState::pending:  // a stored job this server will not run before restarting
        msg.set_state(v1::JOB_STATE_INTERRUPTED);
        break;
    case TableState::absent:
        return Status(StatusCode::NOT_FOUND,
                      "WatchJob: no job or table for key " + store::key_to_hex(key));
    }
    writer->Write(msg);
    return Status::OK;
}

Status CacheServiceImpl::WatchJob(grpc::ServerContext* context,
                                  const v1::WatchJobRequest* request,
                                  grpc::ServerWriter<v1::JobProgress>* writer) {
    return guarded("WatchJob", [&]() -> Status {
        if (Status s = check_token(*context, m_limits.token); !s.ok())
            return s;
        jobs::Scheduler& scheduler = m_core.scheduler();
        std::optional<jobs::JobStatus> st;
        if (request->target_case() == v1::WatchJobRequest::kJobId) {
            st = scheduler.status(request->job_id());
            if (!st)
                return Status(StatusCode::NOT_FOUND,
                              fmt::format("WatchJob: no job {} (ids do not survive a restart: "
                                          "watch by table_key)",
                                          request->job_id()));
        } else if (request->target_case() == v1::WatchJobRequest::kTableKey) {
            auto k = key_from_bytes(request->table_key(), "WatchJob: table_key");
            if (!k)
                return to_status(k.error());
            st = scheduler.status_of_key(*k);
            if (!st)
                return report_stored_state(*k, writer);
        } else {
            return Status(StatusCode::INVALID_ARGUMENT, "WatchJob: set job_id or table_key");
        }
        const table::TableKey watched = st->key;
        for (;;) {
            v1::JobProgress msg;
            status_to_progress(*st, &msg);
            if (!writer->Write(msg))
                return Status(StatusCode::CANCELLED, "WatchJob: client went away");
            if (jobs::is_terminal(st->phase))
                return Status::OK;
            const std::uint64_t seen = st->version;
            const std::uint64_t id = st->id;
            do {
                if (context->IsCancelled())
                    return Status(StatusCode::CANCELLED, "WatchJob: cancelled");
                st = scheduler.wait_for_change(id, seen, std::chrono::milliseconds(250));
                if (!st)  // forgotten (many newer jobs finished): report what is stored
                    return report_stored_state(watched, writer);
            } while (st->version == seen);
        }
    });
}

}  // namespace caustics::service
