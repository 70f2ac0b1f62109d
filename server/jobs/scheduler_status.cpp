// SPDX-License-Identifier: Apache-2.0
// Scheduler: job snapshots, waiting for changes, and the progress of running jobs (the
// bounder's per-triangle hook: live counts, throttled wake-ups and store writes).
#include <algorithm>

#include <fmt/format.h>

#include "common/util/log.h"
#include "server/jobs/scheduler_job.h"
#include "server/jobs/slice_scene.h"

namespace caustics::jobs {
namespace {

using Clock = SchedulerClock;

// Progress ticks wake the job's watchers at most this often.
constexpr std::chrono::milliseconds k_progress_notify_interval{100};

}  // namespace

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
    if (m_options.heartbeat && job.total > 0 &&
        claim(job.next_heartbeat, m_options.heartbeat_interval)) {
        const std::uint64_t now_done = job.done.load(std::memory_order_relaxed);
        m_options.heartbeat(fmt::format(
            "job {} table {}: {:.0f}% ({}/{} triangles), {:.1f} min", job.id,
            short_key(job.key), 100.0 * static_cast<double>(now_done) /
                                    static_cast<double>(job.total),
            now_done, job.total, ms_since(job.started) / 60'000.0));
    }
}

void Scheduler::write_progress(Job& job) {
    const std::uint64_t done = job.done.load(std::memory_order_relaxed);
    if (job.total == 0 || !job.owns_row)
        return;  // no row of ours to record it in
    std::lock_guard<std::mutex> lock(m_write_mutex);
    if (m_abandoned)
        return;  // shutting down past the grace period: the store is not ours any more
    const double fraction = static_cast<double>(done) / static_cast<double>(job.total);
    if (auto r = m_store.set_job_progress(job.key, fraction); !r)
        log::debug(fmt::format("job {}: progress not recorded: {}", job.id, r.error().message));
}

}  // namespace caustics::jobs
