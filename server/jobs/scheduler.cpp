// SPDX-License-Identifier: Apache-2.0
#include "server/jobs/scheduler.h"

#include <algorithm>
#include <atomic>
#include <exception>

#include <fmt/format.h>

#include "common/bounds/table_compute.h"
#include "common/table/table_io.h"
#include "common/util/log.h"
#include "server/jobs/slice_scene.h"

namespace caustics::jobs {
namespace {

using Clock = std::chrono::steady_clock;

// Progress ticks wake the job's watchers at most this often.
constexpr std::chrono::milliseconds k_progress_notify_interval{100};

double ms_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

struct Scheduler::Job {
    std::uint64_t id = 0;
    TableKey key{};
    SliceSpec slice;
    std::shared_ptr<const scene::Scene> scene;  // null for recovered jobs until they run
    JobPhase phase = JobPhase::queued;
    std::atomic<std::uint64_t> done{0};
    std::uint64_t total = 0;
    // Steady-clock ticks after which the next progress write to the store is due; a
    // bounder thread claims a write by advancing it (compare-exchange).
    std::atomic<Clock::rep> next_progress_write{0};
    // The same for the next wake-up of the watchers (WatchJob) on a progress tick.
    std::atomic<Clock::rep> next_progress_notify{0};
    std::string error;
    Clock::time_point started{};
    double final_ms = 0.0;  // elapsed when it ended
    std::uint64_t version = 0;
};

std::string_view job_phase_name(JobPhase phase) {
    switch (phase) {
    case JobPhase::queued: return "queued";
    case JobPhase::running: return "running";
    case JobPhase::succeeded: return "succeeded";
    case JobPhase::failed: return "failed";
    case JobPhase::interrupted: return "interrupted";
    }
    return "unknown";
}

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
        auto slice = slice_from_json(std::string(row.spec.begin(), row.spec.end()));
        if (!slice) {
            log::error(fmt::format("job for table {} not restarted: {}", short_key(row.key),
                                   slice.error().message));
            CAUSTICS_TRY(m_store.fail_job(row.key, slice.error().message));
            continue;
        }
        std::lock_guard<std::mutex> lock(m_mutex);
        auto job = std::make_shared<Job>();
        job->id = m_next_id++;
        job->key = row.key;
        job->slice = std::move(*slice);
        m_jobs[job->id] = job;
        m_by_key[job->key] = job;
        m_queue.push_back(job);
        ++requeued;
        log::info(fmt::format("job {} table {} restarted (attempt {})", job->id,
                              short_key(job->key), row.attempts + 1));
    }
    m_changed.notify_all();
    return requeued;
}

Result<Submission> Scheduler::submit(const TableKey& key, const SliceSpec& slice,
                                     std::shared_ptr<const scene::Scene> scene) {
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
    const std::string spec = slice_to_json(slice);
    row.spec.assign(spec.begin(), spec.end());
    row.mesh_hashes = slice_mesh_hashes(slice);
    CAUSTICS_TRY(m_store.enqueue_job(row));
    auto job = std::make_shared<Job>();
    job->id = m_next_id++;
    job->key = key;
    job->slice = slice;
    job->scene = std::move(scene);
    m_jobs[job->id] = job;
    m_by_key[key] = job;
    m_queue.push_back(job);
    log::info(fmt::format("job {} table {} queued ({} ahead)", job->id, short_key(key),
                          m_queue.size() - 1));
    m_changed.notify_all();
    return Submission{Submission::Kind::queued, job->id};
}

JobStatus Scheduler::snapshot(const Job& job) const {
    JobStatus s;
    s.id = job.id;
    s.key = job.key;
    s.phase = job.phase;
    s.triangles_done = job.done.load(std::memory_order_relaxed);
    s.triangles_total = job.total;
    s.error = job.error;
    if (job.phase == JobPhase::running)
        s.elapsed_ms = ms_since(job.started);
    else if (is_terminal(job.phase))
        s.elapsed_ms = job.final_ms;
    if (job.phase == JobPhase::queued) {
        const auto it = std::find_if(m_queue.begin(), m_queue.end(),
                                     [&](const auto& q) { return q.get() == &job; });
        s.queue_position = static_cast<std::uint32_t>(it - m_queue.begin());
    }
    // Both terms only grow, so the sum changes whenever either does.
    s.version = job.version + s.triangles_done;
    return s;
}

std::optional<JobStatus> Scheduler::status(std::uint64_t id) const {
    std::lock_guard<std::mutex> lock(m_mutex);
    const auto it = m_jobs.find(id);
    if (it == m_jobs.end())
        return std::nullopt;
    return snapshot(*it->second);
}

std::optional<JobStatus> Scheduler::status_of_key(const TableKey& key) const {
    std::lock_guard<std::mutex> lock(m_mutex);
    const auto it = m_by_key.find(key);
    if (it == m_by_key.end())
        return std::nullopt;
    return snapshot(*it->second);
}

std::optional<JobStatus> Scheduler::wait_for_change(std::uint64_t id,
                                                    std::uint64_t seen_version,
                                                    std::chrono::milliseconds timeout) const {
    std::unique_lock<std::mutex> lock(m_mutex);
    const auto it = m_jobs.find(id);
    if (it == m_jobs.end())
        return std::nullopt;
    const std::shared_ptr<Job> job = it->second;
    // Progress ticks notify at most every k_progress_notify_interval, without the mutex:
    // a wake-up lost that way is made up for by the timeout.
    m_changed.wait_for(lock, timeout, [&] { return snapshot(*job).version != seen_version; });
    return snapshot(*job);
}

std::size_t Scheduler::running() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_running;
}

std::size_t Scheduler::queued() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_queue.size();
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
        job->phase = JobPhase::running;
        job->started = Clock::now();
        ++job->version;
        ++m_running;
        m_changed.notify_all();
        lock.unlock();
        run(job);
        lock.lock();
        --m_running;
        m_changed.notify_all();
    }
}

void Scheduler::run(const std::shared_ptr<Job>& job) {
    const std::string key = short_key(job->key);
    {
        std::lock_guard<std::mutex> lock(m_write_mutex);
        if (m_abandoned)
            return;
        if (auto started = m_store.start_job(job->key); !started)
            log::warn(fmt::format("job {} table {}: {}", job->id, key,
                                  started.error().message));
    }
    std::shared_ptr<const scene::Scene> scene = job->scene;
    if (!scene) {
        auto rebuilt = load_slice_scene(m_store, job->slice);
        if (!rebuilt)
            return finish(job, JobPhase::failed, rebuilt.error().message);
        scene = std::make_shared<const scene::Scene>(std::move(*rebuilt));
    }
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        job->total = bounded_triangles(*scene, job->slice.chain);
        ++job->version;
    }
    m_changed.notify_all();
    log::info(fmt::format("job {} table {} started ({} {} triangles, res {})", job->id, key,
                          job->total, scene::chain_name(job->slice.chain),
                          job->slice.grid_resolution));
    bounds::ComputeOptions options;
    options.threads = m_options.threads;
    options.progress = false;
    job->next_progress_write.store((Clock::now() + m_options.progress_write_interval)
                                       .time_since_epoch()
                                       .count());
    Job* raw = job.get();
    options.on_progress = [this, raw](std::size_t done, std::size_t) {
        on_triangles_done(*raw, done);
    };
    std::optional<table::Table> table;
    bounds::TableReport report;
    try {
        table.emplace(bounds::compute_table(*scene, table_spec_of(job->slice),
                                            job->slice.params, options, &report));
    } catch (const std::exception& e) {
        return finish(job, JobPhase::failed, std::string("bounder failed: ") + e.what());
    }
    if (table->header().key != job->key)
        return finish(job, JobPhase::failed,
                      "internal: the computed table's key differs from the job's");
    const std::vector<std::uint8_t> payload = table::serialize(*table);
    const store::TableRecord record = store::make_table_record(
        *table, slice_mesh_hashes(job->slice), m_options.producer, report.seconds);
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
    if (!put_error.empty())
        return finish(job, JobPhase::failed, std::move(put_error));
    job->done.store(job->total, std::memory_order_relaxed);
    log::info(fmt::format("table {} computed ({} entries, {} bytes, {:.1f} ms)", key,
                          table->entry_count(), payload.size(), report.seconds * 1000.0));
    finish(job, JobPhase::succeeded, "");
}

void Scheduler::on_triangles_done(Job& job, std::uint64_t done) {
    // Triangles done, kept monotone (`done` values may arrive out of order).
    std::uint64_t seen = job.done.load(std::memory_order_relaxed);
    while (done > seen && !job.done.compare_exchange_weak(seen, done)) {
    }
    const Clock::rep now = Clock::now().time_since_epoch().count();
    // Returns true for the one thread that finds `due` passed and moves it `interval` on.
    const auto claim = [now](std::atomic<Clock::rep>& due, Clock::duration interval) {
        Clock::rep at = due.load(std::memory_order_relaxed);
        return now >= at && due.compare_exchange_strong(at, now + interval.count());
    };
    if (claim(job.next_progress_notify, k_progress_notify_interval))
        m_changed.notify_all();
    if (claim(job.next_progress_write, m_options.progress_write_interval))
        write_progress(job);  // this thread won the write; the others go on bounding
}

void Scheduler::write_progress(Job& job) {
    const std::uint64_t done = job.done.load(std::memory_order_relaxed);
    if (job.total == 0)
        return;
    std::lock_guard<std::mutex> lock(m_write_mutex);
    if (m_abandoned)
        return;  // shutting down past the grace period: the store is not ours any more
    const double fraction = static_cast<double>(done) / static_cast<double>(job.total);
    if (auto r = m_store.set_job_progress(job.key, fraction); !r)
        log::debug(fmt::format("job {}: progress not recorded: {}", job.id, r.error().message));
}

void Scheduler::finish(const std::shared_ptr<Job>& job, JobPhase phase, std::string error) {
    if (phase == JobPhase::failed) {
        log::error(fmt::format("job {} table {} failed: {}", job->id, short_key(job->key),
                               error));
        std::lock_guard<std::mutex> lock(m_write_mutex);
        if (m_abandoned)
            return;
        if (auto r = m_store.fail_job(job->key, error); !r)
            log::error(fmt::format("job {}: {}", job->id, r.error().message));
    }
    std::lock_guard<std::mutex> lock(m_mutex);
    job->final_ms = ms_since(job->started);
    job->phase = phase;
    job->error = std::move(error);
    job->scene.reset();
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
