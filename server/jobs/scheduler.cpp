// SPDX-License-Identifier: Apache-2.0
// Scheduler: the queue (recover, submit, stop), the dispatcher threads and a job's run;
// snapshots, waiting and progress are in scheduler_status.cpp.
#include "server/jobs/scheduler.h"

#include <algorithm>
#include <atomic>
#include <exception>

#include <fmt/format.h>

#include "common/bounds/table_compute.h"
#include "common/table/key_text.h"
#include "common/table/table_io.h"
#include "common/util/log.h"
#include "server/jobs/plan_json.h"
#include "server/jobs/plan_meshes.h"
#include "server/jobs/scheduler_job.h"

namespace caustics::jobs {
namespace {

using Clock = SchedulerClock;

}  // namespace

Scheduler::Scheduler(store::Store& store, SchedulerOptions options)
    : m_store(store), m_options(std::move(options)) {
    m_options.max_jobs = std::max(1, m_options.max_jobs);
    for (int t = 0; t < m_options.max_jobs; ++t)
        m_threads.emplace_back([this] { dispatch_loop(); });
}

Scheduler::~Scheduler() {
    stop_dispatch();
    bool abandoned;
    {
        std::lock_guard<std::mutex> lock(m_write_mutex);
        abandoned = m_abandoned;
    }
    for (std::thread& t : m_threads) {
        if (abandoned)
            t.detach();
        else
            t.join();
    }
}

Result<std::size_t> Scheduler::recover() {
    CAUSTICS_TRY_ASSIGN(std::vector<store::JobRecord> rows, m_store.recover_jobs());
    std::size_t requeued = 0;
    for (const store::JobRecord& row : rows) {
        auto plan = plan_from_json(std::string(row.spec.begin(), row.spec.end()));
        if (!plan) {
            log::error(fmt::format("job for table {} not restarted: {}", table::short_key(row.key),
                                   plan.error().message));
            CAUSTICS_TRY(m_store.fail_job(row.key, plan.error().message));
            continue;
        }
        std::lock_guard<std::mutex> lock(m_mutex);
        auto job = std::make_shared<Job>();
        job->id = m_next_id++;
        job->key = row.key;
        job->plan = std::move(*plan);  // its key is checked against row.key when it runs
        m_jobs[job->id] = job;
        m_by_key[job->key] = job;
        m_queue.push_back(job);
        ++requeued;
        log::info(fmt::format("job {} table {} restarted (attempt {})", job->id,
                              table::short_key(job->key), row.attempts + 1));
    }
    m_changed.notify_all();
    return requeued;
}

Result<Submission> Scheduler::submit(const bounds::TablePlan& plan,
                                     std::shared_ptr<const std::vector<geometry::Mesh>> meshes) {
    const TableKey& key = plan.key;
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_stopping)
        return Submission{Submission::Kind::stopping, 0};
    if (auto it = m_by_key.find(key); it != m_by_key.end() && !is_terminal(it->second->phase))
        return Submission{Submission::Kind::coalesced, it->second->id};
    CAUSTICS_TRY_ASSIGN(auto stored, m_store.find_table(key));
    if (stored)
        return Submission{Submission::Kind::complete, 0};
    if (m_queue.size() >= m_options.max_queued)
        return Submission{Submission::Kind::queue_full, 0};
    store::JobRecord row;
    row.key = key;
    const std::string spec = plan_to_json(plan);
    row.spec.assign(spec.begin(), spec.end());
    row.mesh_hashes = bounds::mesh_hashes_of(plan);
    CAUSTICS_TRY_ASSIGN(const store::EnqueueResult enqueued, m_store.enqueue_job(row));
    auto job = std::make_shared<Job>();
    job->owns_row = enqueued.created;
    job->id = m_next_id++;
    job->key = key;
    job->plan = plan;
    job->meshes = std::move(meshes);
    m_jobs[job->id] = job;
    m_by_key[key] = job;
    m_queue.push_back(job);
    log::info(fmt::format("job {} table {} queued ({} ahead)", job->id, table::short_key(key),
                          m_queue.size() - 1));
    m_changed.notify_all();
    return Submission{Submission::Kind::queued, job->id};
}

void Scheduler::stop_dispatch() {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_stopping)
        return;
    m_stopping = true;
    for (const auto& job : m_queue) {
        job->phase = JobPhase::interrupted;
        job->error = "server shut down before the job started; it restarts on the next start";
        ++job->version;
    }
    m_queue.clear();
    m_changed.notify_all();
}

bool Scheduler::wait_idle(Clock::time_point deadline) const {
    std::unique_lock<std::mutex> lock(m_mutex);
    return m_changed.wait_until(lock, deadline, [&] { return m_running == 0; });
}

void Scheduler::abandon() {
    std::lock_guard<std::mutex> lock(m_write_mutex);
    m_abandoned = true;
}

void Scheduler::dispatch_loop() {
    std::unique_lock<std::mutex> lock(m_mutex);
    for (;;) {
        m_changed.wait(lock, [&] { return m_stopping || !m_queue.empty(); });
        if (m_stopping)
            return;
        std::shared_ptr<Job> job = m_queue.front();
        m_queue.pop_front();
        ++m_running;
        lock.unlock();
        // The store's row says running (attempts + 1) before any watcher sees the running
        // phase, so whoever saw it can rely on the row (a kill right after leaves the job
        // for the next start).
        const bool go = record_start(*job);
        lock.lock();
        job->phase = JobPhase::running;
        job->started = Clock::now();
        ++job->version;
        m_changed.notify_all();
        lock.unlock();
        if (go)
            run(job);
        lock.lock();
        --m_running;
        m_changed.notify_all();
    }
}

bool Scheduler::record_start(const Job& job) {
    std::lock_guard<std::mutex> lock(m_write_mutex);
    if (m_abandoned)
        return false;
    // A row this scheduler did not create (another process's job for the same key, live
    // or dead) is left alone: this job computes the table itself, and storing it
    // completes that row too (put_table).
    if (job.owns_row) {
        if (auto started = m_store.start_job(job.key); !started)
            log::warn(fmt::format("job {} table {}: {}", job.id, table::short_key(job.key),
                                  started.error().message));
    }
    return true;
}

void Scheduler::run(const std::shared_ptr<Job>& job) {
    const std::string key = table::short_key(job->key);
    std::shared_ptr<const std::vector<geometry::Mesh>> meshes = job->meshes;
    if (!meshes) {
        auto loaded = load_plan_meshes(m_store, job->plan);
        if (!loaded)
            return finish(job, JobPhase::failed, loaded.error().message);
        meshes = std::make_shared<const std::vector<geometry::Mesh>>(std::move(*loaded));
    }
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        job->total = bounded_triangles(*meshes);
        ++job->version;
    }
    m_changed.notify_all();
    log::info(fmt::format("job {} table {} started ({} {} triangles, res {})", job->id, key,
                          job->total, scene::chain_name(job->plan.chain),
                          job->plan.grid_resolution));
    bounds::ComputeOptions options;
    options.threads = m_options.threads;
    options.progress = false;
    job->next_progress_write.store((Clock::now() + m_options.progress_write_interval)
                                       .time_since_epoch()
                                       .count());
    job->next_heartbeat.store(
        (Clock::now() + m_options.heartbeat_interval).time_since_epoch().count());
    Job* raw = job.get();
    options.on_progress = [this, raw](std::size_t done, std::size_t) {
        on_triangles_done(*raw, done);
    };
    std::optional<table::Table> table;
    bounds::TableReport report;
    try {
        table.emplace(
            bounds::compute_table(job->plan, mesh_pointers(*meshes), options, &report));
    } catch (const std::exception& e) {
        return finish(job, JobPhase::failed, std::string("bounder failed: ") + e.what());
    }
    if (table->header().key != job->key)
        return finish(job, JobPhase::failed,
                      "internal: the computed table's key differs from the job's");
    const auto store_start = Clock::now();
    std::vector<std::uint8_t> payload = table::serialize(*table);
    const std::size_t payload_bytes = payload.size();
    const std::size_t entries = table->entry_count();
    const store::TableRecord record = store::make_table_record(
        *table, bounds::mesh_hashes_of(job->plan), m_options.producer, report.seconds);
    const double encode_ms = ms_since(store_start);
    if (m_options.on_encoded) {
        // Handed over before the (seconds long) store: the render goes on meanwhile.
        m_options.on_encoded(std::move(*table));
        table.reset();
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            ++job->version;  // a watcher looks for the hand-over again
        }
        m_changed.notify_all();
    }
    const auto put_start = Clock::now();
    std::string put_error;
    {
        std::lock_guard<std::mutex> lock(m_write_mutex);
        if (m_abandoned)
            return;  // shutting down past the grace period: leave the job row running
        if (auto put = m_store.put_table(record, payload); !put) {
            put_error = "storing the table failed: " + put.error().message;
        } else {
            (void)m_store.add_stat(store::Statistic::table_computed, 1);
            (void)m_store.add_stat(store::Statistic::compute_milliseconds,
                                   static_cast<std::int64_t>(report.seconds * 1000.0 + 0.5));
        }
    }
    std::vector<std::uint8_t>().swap(payload);
    if (!put_error.empty())
        return finish(job, JobPhase::failed, std::move(put_error));
    job->done.store(job->total, std::memory_order_relaxed);
    log::info(fmt::format("table {} computed ({} entries, {} bytes, {:.1f} ms; encoded in "
                          "{:.1f} ms, stored in {:.1f} ms)",
                          key, entries, payload_bytes, report.seconds * 1000.0, encode_ms,
                          ms_since(put_start)));
    finish(job, JobPhase::succeeded, "");
}

void Scheduler::finish(const std::shared_ptr<Job>& job, JobPhase phase, std::string error) {
    if (phase == JobPhase::failed) {
        log::error(fmt::format("job {} table {} failed: {}", job->id, table::short_key(job->key),
                               error));
        std::lock_guard<std::mutex> lock(m_write_mutex);
        if (m_abandoned)
            return;
        if (!job->owns_row) {
            // Another process's row for this key: not ours to mark failed.
        } else if (auto r = m_store.fail_job(job->key, error); !r) {
            log::error(fmt::format("job {}: {}", job->id, r.error().message));
        }
    }
    std::lock_guard<std::mutex> lock(m_mutex);
    job->final_ms = ms_since(job->started);
    job->phase = phase;
    job->error = std::move(error);
    job->meshes.reset();
    ++job->version;
    m_finished.push_back(job->id);
    forget_old_jobs();
    m_changed.notify_all();
}

void Scheduler::forget_old_jobs() {
    while (m_finished.size() > m_options.finished_kept) {
        const std::uint64_t id = m_finished.front();
        m_finished.pop_front();
        const auto it = m_jobs.find(id);
        if (it == m_jobs.end())
            continue;
        const auto by_key = m_by_key.find(it->second->key);
        if (by_key != m_by_key.end() && by_key->second == it->second)
            m_by_key.erase(by_key);
        m_jobs.erase(it);
    }
}

}  // namespace caustics::jobs
