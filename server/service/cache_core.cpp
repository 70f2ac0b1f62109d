// SPDX-License-Identifier: Apache-2.0
#include "server/service/cache_core.h"

#include <algorithm>

#include <fmt/format.h>

#include "common/bounds/table_key.h"
#include "common/util/log.h"
#include "server/jobs/mesh_codec.h"
#include "server/jobs/slice_scene.h"

namespace caustics::service {
namespace {

using Clock = std::chrono::steady_clock;

// Erases `key` from a map on scope exit (single-flight bookkeeping that must not leak
// when a read fails or throws).
// `lock` is the caller's lock on the cache mutex, held or not at exit.
struct LoadingGuard {
    std::unique_lock<std::mutex>& lock;
    std::condition_variable& cv;
    std::map<TableKey, int>& loading;
    const TableKey& key;
    ~LoadingGuard() {
        if (!lock.owns_lock())
            lock.lock();
        loading.erase(key);
        cv.notify_all();
    }
};

}  // namespace

CacheCore::CacheCore(store::Store& store, CoreOptions options)
    : m_store(store), m_options(std::move(options)), m_scheduler(store, m_options.scheduler) {}

Result<std::size_t> CacheCore::recover() { return m_scheduler.recover(); }

Result<bool> CacheCore::put_mesh(const scene::MeshHash& hash,
                                 std::span<const std::uint8_t> bytes) {
    CAUSTICS_TRY(jobs::decode_canonical_mesh(bytes));
    return m_store.put_mesh(hash, bytes);
}

Result<bool> CacheCore::has_mesh(const scene::MeshHash& hash) { return m_store.has_mesh(hash); }

Result<std::vector<scene::MeshHash>> CacheCore::missing_meshes(
    std::span<const scene::MeshHash> hashes) {
    return m_store.missing_meshes(hashes);
}

Result<RequestOutcome> CacheCore::request_table(const jobs::SliceSpec& slice,
                                                std::optional<TableKey> expected_key) {
    CAUSTICS_TRY(jobs::validate_slice(slice));
    const std::vector<scene::MeshHash> hashes = jobs::slice_mesh_hashes(slice);
    CAUSTICS_TRY_ASSIGN(const std::vector<scene::MeshHash> missing,
                        m_store.missing_meshes(hashes));
    if (!missing.empty()) {
        std::string list;
        for (const auto& h : missing)
            list += (list.empty() ? "" : ", ") + h.to_hex();
        return fail(ErrorCode::not_found, "meshes not on the server (upload them): " + list);
    }
    CAUSTICS_TRY_ASSIGN(scene::Scene scene, jobs::load_slice_scene(m_store, slice));
    const bounds::TableSpec spec = jobs::table_spec_of(slice);
    RequestOutcome out;
    out.key = bounds::table_key(scene, spec, slice.params);
    out.key_description = bounds::describe_table_key(scene, spec, slice.params);
    if (expected_key && *expected_key != out.key)
        return fail(ErrorCode::invalid_argument,
                    "table key mismatch: the client expects " + store::key_to_hex(*expected_key) +
                        ", the server derives " + store::key_to_hex(out.key) + " from:\n" +
                        out.key_description);

    CAUSTICS_TRY_ASSIGN(const std::optional<Payload> payload, open_table(out.key));
    if (payload) {
        (void)m_store.add_stat(store::Statistic::table_hit, 1);
        out.kind = RequestOutcome::Kind::complete;
        return out;
    }
    CAUSTICS_TRY_ASSIGN(const jobs::Submission sub,
                        m_scheduler.submit(out.key, slice,
                                           std::make_shared<const scene::Scene>(std::move(scene))));
    using K = jobs::Submission::Kind;
    switch (sub.kind) {
    case K::complete:  // finished between the lookup and the submission
        (void)m_store.add_stat(store::Statistic::table_hit, 1);
        out.kind = RequestOutcome::Kind::complete;
        break;
    case K::queued:
    case K::coalesced:
        (void)m_store.add_stat(store::Statistic::table_miss, 1);
        out.kind = RequestOutcome::Kind::pending;
        out.job_id = sub.job_id;
        out.coalesced = sub.kind == K::coalesced;
        break;
    case K::queue_full:
        out.kind = RequestOutcome::Kind::queue_full;
        break;
    case K::stopping:
        out.kind = RequestOutcome::Kind::stopping;
        break;
    }
    return out;
}

Result<TableStatus> CacheCore::table_status(const TableKey& key) {
    TableStatus st;
    st.job = m_scheduler.status_of_key(key);
    CAUSTICS_TRY_ASSIGN(st.record, m_store.find_table(key));
    if (st.record) {
        st.state = TableState::complete;
        return st;
    }
    if (st.job && !jobs::is_terminal(st.job->phase)) {
        st.state = TableState::pending;
        return st;
    }
    CAUSTICS_TRY_ASSIGN(const std::optional<store::JobRecord> row, m_store.find_job(key));
    if (row && (row->state == store::JobState::queued || row->state == store::JobState::running)) {
        st.state = TableState::pending;  // interrupted here; restarts on the next start
    } else if (row && row->state == store::JobState::failed) {
        st.state = TableState::failed;
        st.error = row->error;
    }
    return st;
}

Result<std::optional<Payload>> CacheCore::open_table(const TableKey& key, store::ReadMode mode) {
    std::unique_lock<std::mutex> lock(m_cache_mutex);
    for (;;) {
        const auto it = m_cache.find(key);
        if (it != m_cache.end() &&
            Clock::now() - it->second.loaded < m_options.payload_cache_ttl) {
            Payload cached = it->second.payload;
            if (mode != store::ReadMode::serve)
                return std::optional<Payload>(std::move(cached));
            // A hit from memory reads no row: record the use as a store read would (the
            // store writes at most once a minute per table).
            lock.unlock();
            const auto touched = m_store.touch_table(key);
            if (!touched)  // the payload is good either way; it only looks older
                log::warn("table " + jobs::short_key(key) + ": " + touched.error().message);
            if (!touched || *touched)
                return std::optional<Payload>(std::move(cached));
            lock.lock();  // the row is gone (evicted by another process): a miss
            drop_cached(key);
            continue;
        }
        if (!m_loading.contains(key))
            break;
        m_cache_loaded.wait(lock);
    }
    m_loading[key] = 1;
    lock.unlock();
    LoadingGuard guard{lock, m_cache_loaded, m_loading, key};
    CAUSTICS_TRY_ASSIGN(auto bytes, m_store.get_payload(key, mode));
    lock.lock();
    drop_cached(key);
    if (!bytes)
        return std::optional<Payload>();
    auto payload = std::make_shared<const std::vector<std::uint8_t>>(std::move(*bytes));
    if (payload->size() <= m_options.payload_cache_bytes) {
        // Make room: drop the oldest loaded entries first.
        while (m_cache_bytes + payload->size() > m_options.payload_cache_bytes) {
            auto oldest = std::min_element(m_cache.begin(), m_cache.end(),
                                           [](const auto& a, const auto& b) {
                                               return a.second.loaded < b.second.loaded;
                                           });
            m_cache_bytes -= oldest->second.payload->size();
            m_cache.erase(oldest);
        }
        m_cache[key] = CacheEntry{payload, Clock::now()};
        m_cache_bytes += payload->size();
    }
    return std::optional<Payload>(payload);
}

void CacheCore::drop_cached(const TableKey& key) {
    const auto it = m_cache.find(key);
    if (it == m_cache.end())
        return;
    m_cache_bytes -= it->second.payload->size();
    m_cache.erase(it);
}

void CacheCore::count_served(std::uint64_t bytes, bool whole) {
    if (bytes > 0)
        (void)m_store.add_stat(store::Statistic::bytes_served, static_cast<std::int64_t>(bytes));
    if (whole)
        (void)m_store.add_stat(store::Statistic::tables_served, 1);
}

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
            log::warn(fmt::format("table {} failed verification: {}", jobs::short_key(k),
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
