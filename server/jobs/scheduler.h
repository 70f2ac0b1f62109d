// SPDX-License-Identifier: Apache-2.0
// Scheduler: the precompute job queue of caustics-server (DESIGN.md §2). One job per
// table key; identical requests coalesce onto it; at most max_jobs run at once, each
// running bounds::compute_table on `threads` cores; the store's job rows make the queue
// durable (a job interrupted by a crash or shutdown restarts on the next start).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/bounds/table_plan.h"
#include "common/geometry/mesh.h"
#include "common/scene/scene.h"
#include "common/table/table.h"
#include "common/util/result.h"
#include "server/store/store.h"

namespace caustics::jobs {

using table::TableKey;

enum class JobPhase { queued, running, succeeded, failed, interrupted };

// Returns "queued", "running", "succeeded", "failed" or "interrupted".
std::string_view job_phase_name(JobPhase phase);

// True for succeeded, failed and interrupted (the job will not change any more).
inline bool is_terminal(JobPhase phase) {
    return phase == JobPhase::succeeded || phase == JobPhase::failed ||
           phase == JobPhase::interrupted;
}

// A snapshot of one job.
struct JobStatus {
    std::uint64_t id = 0;  // unique within this process run, from 1
    TableKey key{};
    JobPhase phase = JobPhase::queued;
    std::uint64_t triangles_done = 0;
    std::uint64_t triangles_total = 0;  // 0 until the job starts
    std::string error;                  // failed: why
    double elapsed_ms = 0.0;            // since it started running (0 while queued)
    std::uint32_t queue_position = 0;   // queued: jobs ahead of it
    std::uint64_t version = 0;          // changes whenever anything above changes
};

struct SchedulerOptions {
    int threads = 0;               // bounder threads per job; 0 = all cores
    int max_jobs = 1;              // jobs running at once (>= 1)
    std::size_t max_queued = 256;  // queued jobs at most; more are refused
    std::string producer = "caustics-server";  // stored with each table
    std::size_t finished_kept = 1024;          // finished jobs kept for WatchJob by id
    // A running job's store row gets its progress (triangles done / total) at most this
    // often: one small write transaction each time.
    std::chrono::milliseconds progress_write_interval{5000};
    // When set: called about once per heartbeat_interval per running job with a line
    // "job 3 table 1f2e3d4c: 41% (490/1194 triangles), 12.0 min" (caustics-server prints
    // it even under -q: a long precompute keeps a sign of life). From bounder threads.
    std::function<void(const std::string&)> heartbeat;
    std::chrono::milliseconds heartbeat_interval{60'000};
    // When set: gets each table a job computed as soon as it is encoded for the store,
    // before it is stored (the embedded server hands it to its own render, which then
    // renders while the job stores it, and needs no fetch and decode of the stored
    // copy). The job stays `running` until the table is stored (then `succeeded`) or the
    // store fails (`failed`); watchers get one more update (a new version) right after
    // the call. From the job's thread.
    std::function<void(table::Table&&)> on_encoded;
};

// The outcome of submit().
struct Submission {
    // queued: a new job; coalesced: joined the key's job; complete: the store has the
    // table; queue_full: max_queued reached; stopping: the server is shutting down.
    enum class Kind { queued, coalesced, complete, queue_full, stopping };
    Kind kind = Kind::queued;
    std::uint64_t job_id = 0;  // queued, coalesced
};

class Scheduler {
  public:
    // Starts max_jobs dispatcher threads (idle until a job arrives).
    Scheduler(store::Store& store, SchedulerOptions options);
    // Stops dispatching and waits for running jobs (unless abandon() was called).
    ~Scheduler();
    Scheduler(const Scheduler&) = delete;
    Scheduler& operator=(const Scheduler&) = delete;

    // Requeues the jobs the store holds as queued or running (store::recover_jobs) and
    // returns how many; a job whose stored spec cannot be read is marked failed. Call
    // once, before serving. Fails only on store errors.
    Result<std::size_t> recover();

    // Puts the table of `plan` (key plan.key) in the queue unless a job for it is queued
    // or running (coalesced) or the store already has it (complete: it finished
    // meanwhile). `meshes` are the plan's meshes (load_plan_meshes), kept until the job
    // runs.
    // Returns queue_full when max_queued jobs wait already, stopping after
    // stop_dispatch(). Fails only on store errors.
    Result<Submission> submit(const bounds::TablePlan& plan,
                              std::shared_ptr<const std::vector<geometry::Mesh>> meshes);

    // Returns the job `id`, or nullopt when unknown (never seen, or forgotten).
    std::optional<JobStatus> status(std::uint64_t id) const;
    // Returns the latest job of `key` in this process run, or nullopt.
    std::optional<JobStatus> status_of_key(const TableKey& key) const;
    // Waits until the job's version differs from `seen_version` or `timeout` passes;
    // returns its status then (nullopt when unknown).
    std::optional<JobStatus> wait_for_change(std::uint64_t id, std::uint64_t seen_version,
                                             std::chrono::milliseconds timeout) const;

    // Returns the number of running and queued jobs.
    std::size_t running() const;
    std::size_t queued() const;

    // Starts no further job; queued jobs become `interrupted` here and stay queued in
    // the store (they run on the next start). Idempotent.
    void stop_dispatch();
    // Waits until no job runs or `deadline` passes; returns true when none runs.
    bool wait_idle(std::chrono::steady_clock::time_point deadline) const;
    // After a failed wait_idle at shutdown: running jobs stop touching the store (their
    // rows stay `running`, so the next start restarts them; no partial table is ever
    // written) and the destructor no longer waits for them. The process must then exit
    // without destroying the store (std::_Exit).
    void abandon();

  private:
    struct Job;

    void dispatch_loop();
    // Marks the job started in the store (unless abandoned: returns false, run nothing).
    bool record_start(const Job& job);
    void run(const std::shared_ptr<Job>& job);
    void finish(const std::shared_ptr<Job>& job, JobPhase phase, std::string error);
    void on_triangles_done(Job& job, std::uint64_t done);  // bounder threads
    void write_progress(Job& job);                         // bounder threads
    JobStatus snapshot(const Job& job) const;  // m_mutex held
    void forget_old_jobs();                    // m_mutex held

    store::Store& m_store;
    SchedulerOptions m_options;
    mutable std::mutex m_mutex;
    mutable std::condition_variable m_changed;  // any job changed, or the queue did
    std::uint64_t m_next_id = 1;
    std::map<std::uint64_t, std::shared_ptr<Job>> m_jobs;  // by id, active and recent
    std::map<TableKey, std::shared_ptr<Job>> m_by_key;     // latest job per key
    std::deque<std::shared_ptr<Job>> m_queue;
    std::deque<std::uint64_t> m_finished;  // ids, oldest first
    std::size_t m_running = 0;
    bool m_stopping = false;
    std::mutex m_write_mutex;  // held across each store write of a job thread
    bool m_abandoned = false;  // under m_write_mutex
    std::vector<std::thread> m_threads;
};

}  // namespace caustics::jobs
