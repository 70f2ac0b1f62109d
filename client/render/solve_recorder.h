// SPDX-License-Identifier: Apache-2.0
// SolveRecorder: collects the exact-solver calls of the first N cell lookups of a render
// (caustics-render --record-solves, issue 10), for caustics-solve-bench to replay.
#pragma once

#include <cstdint>
#include <mutex>

#include "common/solve/solve_record.h"

namespace caustics::render {

class SolveRecorder {
public:
    explicit SolveRecorder(std::uint64_t max_lookups) : m_max_lookups(max_lookups) {}

    // Claims one cell lookup for recording; false once max_lookups have been claimed
    // (the solves of an unclaimed lookup are not recorded). Thread-safe.
    bool begin_lookup() {
        std::lock_guard lock(m_mutex);
        if (m_file.lookups >= m_max_lookups)
            return false;
        ++m_file.lookups;
        return true;
    }

    // Appends one solve of a claimed lookup. Thread-safe; a solve costs tens of
    // microseconds, so the lock does not change what is measured later.
    void record(const solve::SolveRecord& r) {
        std::lock_guard lock(m_mutex);
        m_file.records.push_back(r);
    }

    // The claimed lookups and their solves, in arrival order.
    solve::SolveRecordFile file() const {
        std::lock_guard lock(m_mutex);
        return m_file;
    }

private:
    mutable std::mutex m_mutex;
    std::uint64_t m_max_lookups;
    solve::SolveRecordFile m_file;
};

}  // namespace caustics::render
