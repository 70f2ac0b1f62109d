// SPDX-License-Identifier: Apache-2.0
// SolveRecorder: collects the exact-solver calls of the first N cell lookups of a render
// (caustics-render --record-solves, issue 10), for caustics-solve-bench to replay.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <vector>

#include "common/solve/solve_record.h"

namespace caustics::render {

class SolveRecorder {
public:
    explicit SolveRecorder(std::uint64_t max_lookups) : m_max_lookups(max_lookups) {}

    // Claims one cell lookup for recording; false once max_lookups have been claimed
    // (the solves of an unclaimed lookup are not recorded). Thread-safe and lock-free:
    // every lookup of the render asks, also after the recorder is full.
    bool begin_lookup() {
        std::uint64_t n = m_lookups.load(std::memory_order_relaxed);
        while (n < m_max_lookups)
            if (m_lookups.compare_exchange_weak(n, n + 1, std::memory_order_relaxed))
                return true;
        return false;
    }

    // Appends one solve of a claimed lookup. Thread-safe; a solve costs microseconds to
    // tens of microseconds, far more than the lock.
    void record(const solve::SolveRecord& r) {
        std::lock_guard lock(m_mutex);
        m_records.push_back(r);
    }

    // The claimed lookups and their solves, in arrival order.
    solve::SolveRecordFile file() const {
        std::lock_guard lock(m_mutex);
        return {m_lookups.load(std::memory_order_relaxed), m_records};
    }

private:
    std::uint64_t m_max_lookups;
    std::atomic<std::uint64_t> m_lookups{0};
    mutable std::mutex m_mutex;  // guards m_records
    std::vector<solve::SolveRecord> m_records;
};

}  // namespace caustics::render
