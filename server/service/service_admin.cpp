// SPDX-License-Identifier: Apache-2.0
// CacheServiceImpl: cache maintenance handlers (ListMeshes, GetStats, VerifyTable,
// EvictTables).
#include <algorithm>

#include <fmt/format.h>

#include "server/service/cache_service.h"
#include "server/service/convert.h"
#include "server/service/status.h"

namespace caustics::service {
namespace {

using grpc::Status;
using grpc::StatusCode;

void add_keys(const std::vector<table::TableKey>& keys,
              google::protobuf::RepeatedPtrField<std::string>* out) {
    for (const table::TableKey& k : keys)
        out->Add(key_bytes(k));
}

}  // namespace

Status CacheServiceImpl::ListMeshes(grpc::ServerContext* context, const v1::ListMeshesRequest*,
                                    v1::ListMeshesResponse* response) {
    return guarded("ListMeshes", [&]() -> Status {
        if (Status s = check_token(*context, m_limits.token); !s.ok())
            return s;
        const auto meshes = m_core.list_meshes();
        if (!meshes)
            return to_status(meshes.error());
        for (const MeshUse& m : *meshes)
            mesh_to_info(m.record, m.tables, response->add_meshes());
        return Status::OK;
    });
}

Status CacheServiceImpl::GetStats(grpc::ServerContext* context, const v1::GetStatsRequest*,
                                  v1::GetStatsResponse* response) {
    return guarded("GetStats", [&]() -> Status {
        if (Status s = check_token(*context, m_limits.token); !s.ok())
            return s;
        const auto st = m_core.stats();
        if (!st)
            return to_status(st.error());
        using store::Statistic;
        const auto get = [&](Statistic s) {
            return static_cast<std::uint64_t>(std::max<std::int64_t>(0, st->counters.get(s)));
        };
        response->set_hits(get(Statistic::table_hit));
        response->set_misses(get(Statistic::table_miss));
        response->set_computed(get(Statistic::table_computed));
        response->set_bytes_served(get(Statistic::bytes_served));
        response->set_corrupt_entries(get(Statistic::store_corrupt_entry));
        response->set_tables(st->summary.tables);
        response->set_meshes(st->summary.meshes);
        response->set_table_bytes(st->summary.table_bytes);
        response->set_mesh_bytes(st->summary.mesh_bytes);
        response->set_jobs_running(static_cast<std::uint32_t>(st->jobs_running));
        response->set_jobs_queued(static_cast<std::uint32_t>(st->jobs_queued));
        response->set_file_bytes(st->summary.file_bytes);
        response->set_schema_version(static_cast<std::uint32_t>(st->summary.schema_version));
        response->set_table_entries(st->summary.table_entries);
        response->set_jobs_unfinished(st->summary.jobs_unfinished);
        for (const store::StatisticInfo& info : store::statistic_infos()) {
            if (info.retired)
                continue;
            v1::Counter* c = response->add_counters();
            c->set_name(std::string(info.name));
            c->set_value(get(info.id));
            c->set_description(std::string(info.description));
        }
        return Status::OK;
    });
}

Status CacheServiceImpl::VerifyTable(grpc::ServerContext* context,
                                     const v1::VerifyTableRequest* request,
                                     v1::VerifyTableResponse* response) {
    return guarded("VerifyTable", [&]() -> Status {
        if (Status s = check_token(*context, m_limits.token); !s.ok())
            return s;
        std::optional<table::TableKey> key;
        if (!request->table_key().empty()) {
            auto k = key_from_bytes(request->table_key(), "VerifyTable: table_key");
            if (!k)
                return to_status(k.error());
            key = *k;
        }
        const auto results = m_core.verify(key, request->evict_corrupt());
        if (!results)
            return to_status(results.error());
        std::uint64_t failed = 0;
        for (const auto& [r, evicted] : *results) {
            v1::VerifyResult* out = response->add_results();
            out->set_table_key(key_bytes(r.key));
            out->set_ok(r.status == store::VerifyStatus::ok);
            if (r.status != store::VerifyStatus::ok) {
                ++failed;
                out->set_problem(std::string(store::verify_status_name(r.status)) +
                                 (r.message.empty() ? "" : ": " + r.message));
            }
            out->set_evicted(evicted);
        }
        response->set_checked(results->size());
        response->set_failed(failed);
        return Status::OK;
    });
}

Status CacheServiceImpl::EvictTables(grpc::ServerContext* context,
                                     const v1::EvictTablesRequest* request,
                                     v1::EvictTablesResponse* response) {
    return guarded("EvictTables", [&]() -> Status {
        if (Status s = check_token(*context, m_limits.token); !s.ok())
            return s;
        const bool by_keys = request->table_keys_size() > 0;
        const bool by_age = request->older_than_seconds() != 0;
        if (by_keys == by_age || request->older_than_seconds() < 0)
            return Status(StatusCode::INVALID_ARGUMENT,
                          "EvictTables: give either table_keys or older_than_seconds > 0");
        Result<EvictOutcome> out;
        if (by_keys) {
            std::vector<table::TableKey> keys;
            for (int k = 0; k < request->table_keys_size(); ++k) {
                auto key = key_from_bytes(request->table_keys(k),
                                          fmt::format("EvictTables: table_keys[{}]", k));
                if (!key)
                    return to_status(key.error());
                keys.push_back(*key);
            }
            out = m_core.evict_keys(keys, request->dry_run());
        } else {
            out = m_core.evict_older_than(request->older_than_seconds(), request->dry_run());
        }
        if (!out)
            return to_status(out.error());
        add_keys(out->evicted, response->mutable_evicted_keys());
        add_keys(out->skipped, response->mutable_skipped_keys());
        for (const store::MeshRecord& m : out->meshes)
            mesh_to_info(m, {}, response->add_evicted_meshes());
        response->set_bytes_freed(out->bytes);
        response->set_dry_run(request->dry_run());
        log::info(fmt::format("evict{}: {} tables, {} meshes, {} bytes",
                              request->dry_run() ? " (dry run)" : "", out->evicted.size(),
                              out->meshes.size(), out->bytes));
        return Status::OK;
    });
}

}  // namespace caustics::service
