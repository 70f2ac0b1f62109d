// SPDX-License-Identifier: Apache-2.0
// CacheCore's maintenance operations: listing tables and meshes, inspection,
// verification, eviction and the stats snapshot (the lookups, submissions and the payload
// cache are in cache_core.cpp).
#include <algorithm>
#include <map>

#include <fmt/format.h>

#include "common/util/log.h"
#include "server/service/cache_core.h"

namespace caustics::service {

Result<std::vector<store::TableRecord>> CacheCore::list_tables(
    std::optional<scene::MeshHash> mesh, std::size_t limit) {
    CAUSTICS_TRY_ASSIGN(std::vector<store::TableRecord> rows, m_store.list_tables(mesh));
    std::stable_sort(rows.begin(), rows.end(),
                     [](const auto& a, const auto& b) { return a.created_at > b.created_at; });
    if (limit > 0 && rows.size() > limit)
        rows.resize(limit);
    return rows;
}

Result<std::vector<MeshUse>> CacheCore::list_meshes() {
    CAUSTICS_TRY_ASSIGN(const std::vector<store::MeshRecord> meshes, m_store.list_meshes());
    CAUSTICS_TRY_ASSIGN(const std::vector<store::TableRecord> tables,
                        m_store.list_tables(std::nullopt));  // ordered by key
    std::map<scene::MeshHash, std::vector<TableKey>> users;
    for (const store::TableRecord& t : tables) {
        for (const scene::MeshHash& h : t.mesh_hashes) {
            std::vector<TableKey>& keys = users[h];
            if (keys.empty() || keys.back() != t.key)  // a mesh used twice by one table
                keys.push_back(t.key);
        }
    }
    std::vector<MeshUse> out;
    out.reserve(meshes.size());
    for (const store::MeshRecord& m : meshes) {
        MeshUse use{m, {}};
        if (const auto it = users.find(m.hash); it != users.end())
            use.tables = it->second;
        out.push_back(std::move(use));
    }
    return out;
}

Result<std::optional<Inspection>> CacheCore::inspect(const TableKey& key) {
    CAUSTICS_TRY_ASSIGN(const std::optional<store::TableRecord> record, m_store.find_table(key));
    if (!record)
        return std::optional<Inspection>();
    CAUSTICS_TRY_ASSIGN(const std::optional<table::Table> table,
                        m_store.get_table(key, store::ReadMode::inspect));
    if (!table)
        return std::optional<Inspection>();
    Inspection out;
    out.record = *record;
    out.summary = summarize_table(*table);
    CAUSTICS_TRY_ASSIGN(const std::optional<store::JobRecord> job, m_store.find_job(key));
    if (job)
        out.spec_json.assign(job->spec.begin(), job->spec.end());
    return std::optional<Inspection>(std::move(out));
}

Result<std::vector<std::pair<store::VerifyResult, bool>>> CacheCore::verify(
    std::optional<TableKey> key, bool evict_corrupt) {
    std::vector<TableKey> keys;
    if (key) {
        CAUSTICS_TRY_ASSIGN(const auto record, m_store.find_table(*key));
        if (!record)
            return fail(ErrorCode::not_found, "no table " + store::key_to_hex(*key));
        keys.push_back(*key);
    } else {
        CAUSTICS_TRY_ASSIGN(const auto rows, m_store.list_tables(std::nullopt));
        for (const auto& r : rows)
            keys.push_back(r.key);
    }
    std::vector<std::pair<store::VerifyResult, bool>> out;
    for (const TableKey& k : keys) {
        CAUSTICS_TRY_ASSIGN(store::VerifyResult r, m_store.verify_table(k));
        bool evicted = false;
        if (r.status != store::VerifyStatus::ok && r.status != store::VerifyStatus::missing) {
            log::warn(fmt::format("table {} failed verification: {}", table::short_key(k),
                                  r.message));
            if (evict_corrupt) {
                CAUSTICS_TRY_ASSIGN(evicted, m_store.evict_table(k));
                (void)m_store.add_stat(store::Statistic::store_corrupt_entry, 1);
                std::lock_guard<std::mutex> lock(m_cache_mutex);
                drop_cached(k);
            }
        }
        out.emplace_back(std::move(r), evicted);
    }
    return out;
}

Result<EvictOutcome> CacheCore::evict_keys(std::span<const TableKey> keys, bool dry_run) {
    EvictOutcome out;
    for (const TableKey& k : keys) {
        CAUSTICS_TRY_ASSIGN(const auto record, m_store.find_table(k));
        if (!record) {
            out.skipped.push_back(k);
            continue;
        }
        if (!dry_run) {
            CAUSTICS_TRY_ASSIGN(const bool removed, m_store.evict_table(k));
            if (!removed) {
                out.skipped.push_back(k);
                continue;
            }
            std::lock_guard<std::mutex> lock(m_cache_mutex);
            drop_cached(k);
        }
        out.evicted.push_back(k);
        out.bytes += record->payload_bytes;
    }
    return out;
}

Result<EvictOutcome> CacheCore::evict_older_than(std::int64_t age_seconds, bool dry_run) {
    CAUSTICS_TRY_ASSIGN(const store::EvictReport report,
                        m_store.evict_older_than(age_seconds, dry_run));
    EvictOutcome out;
    out.bytes = report.bytes;
    out.meshes = report.meshes;
    std::lock_guard<std::mutex> lock(m_cache_mutex);
    for (const store::TableRecord& r : report.tables) {
        out.evicted.push_back(r.key);
        if (!dry_run)
            drop_cached(r.key);
    }
    return out;
}

Result<StatsSnapshot> CacheCore::stats() {
    StatsSnapshot s;
    CAUSTICS_TRY_ASSIGN(s.counters, m_store.read_stats());
    CAUSTICS_TRY_ASSIGN(s.summary, m_store.summarize());
    s.jobs_running = m_scheduler.running();
    s.jobs_queued = m_scheduler.queued();
    return s;
}

}  // namespace caustics::service
