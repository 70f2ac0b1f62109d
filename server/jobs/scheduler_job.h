// SPDX-License-Identifier: Apache-2.0
// Scheduler::Job, one job's state, shared by scheduler.cpp (queue, dispatch, run) and
// scheduler_status.cpp (snapshots, waiting, progress); internal to server/jobs.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "server/jobs/scheduler.h"

namespace caustics::jobs {

using SchedulerClock = std::chrono::steady_clock;

// Returns the milliseconds since `start`.
inline double ms_since(SchedulerClock::time_point start) {
    return std::chrono::duration<double, std::milli>(SchedulerClock::now() - start).count();
}

struct Scheduler::Job {
    std::uint64_t id = 0;
    TableKey key{};
    SliceSpec slice;
    std::shared_ptr<const scene::Scene> scene;  // null for recovered jobs until they run
    bool owns_row = true;  // false: the store's job row was another process's (submit)
    JobPhase phase = JobPhase::queued;
    std::atomic<std::uint64_t> done{0};
    std::uint64_t total = 0;
    // Steady-clock ticks after which the next progress write to the store is due; a
    // bounder thread claims a write by advancing it (compare-exchange).
    std::atomic<SchedulerClock::rep> next_progress_write{0};
    // The same for the next wake-up of the watchers (WatchJob) on a progress tick.
    std::atomic<SchedulerClock::rep> next_progress_notify{0};
    // The same for the next heartbeat line (SchedulerOptions::heartbeat).
    std::atomic<SchedulerClock::rep> next_heartbeat{0};
    std::string error;
    SchedulerClock::time_point started{};
    double final_ms = 0.0;  // elapsed when it ended
    std::uint64_t version = 0;
};

}  // namespace caustics::jobs
