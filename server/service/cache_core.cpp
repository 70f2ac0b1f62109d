// SPDX-License-Identifier: Apache-2.0
// CacheCore: mesh ingest, table lookups with hit/miss counting, precompute submission and
// the verified payload cache (the maintenance operations are in cache_core_admin.cpp).
#include "server/service/cache_core.h"

#include <algorithm>

#include "common/bounds/table_key.h"
#include "common/util/log.h"
#include "server/jobs/mesh_codec.h"
#include "server/jobs/plan_meshes.h"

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

Result<RequestOutcome> CacheCore::request_table(bounds::TablePlan plan,
                                                std::optional<TableKey> expected_key) {
    CAUSTICS_TRY(bounds::validate_plan(plan));
    CAUSTICS_TRY(bounds::check_computable(plan));  // two-bounce: not computed yet
    const std::vector<scene::MeshHash> hashes = bounds::mesh_hashes_of(plan);
    CAUSTICS_TRY_ASSIGN(const std::vector<scene::MeshHash> missing,
                        m_store.missing_meshes(hashes));
    if (!missing.empty()) {
        std::string list;
        for (const auto& h : missing)
            list += (list.empty() ? "" : ", ") + h.to_hex();
        return fail(ErrorCode::not_found, "meshes not on the server (upload them): " + list);
    }
    CAUSTICS_TRY_ASSIGN(std::vector<geometry::Mesh> meshes, jobs::load_plan_meshes(m_store, plan));
    plan.key = bounds::table_key(plan);
    RequestOutcome out;
    out.key = plan.key;
    out.key_description = bounds::describe_table_key(plan);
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
                        m_scheduler.submit(plan, std::make_shared<const std::vector<geometry::Mesh>>(
                                                     std::move(meshes))));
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
            const auto now = Clock::now();
            if (mode != store::ReadMode::serve ||
                now - it->second.touch_checked < m_options.touch_check_interval)
                return std::optional<Payload>(std::move(cached));
            // A hit from memory reads no row: record the use as a store read would (the
            // store writes at most once a minute per table).
            it->second.touch_checked = now;
            lock.unlock();
            const auto touched = m_store.touch_table(key);
            if (!touched)  // the payload is good either way; it only looks older
                log::warn("table " + table::short_key(key) + ": " + touched.error().message);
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
        const auto now = Clock::now();
        m_cache[key] = CacheEntry{payload, now, now};  // the read just touched it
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

}  // namespace caustics::service
