// SPDX-License-Identifier: Apache-2.0
// A thread-safe progress bar on stderr, drawn only when stderr is a terminal.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace caustics {

// ProgressBar bar("bounds R", total); bar.advance(); ... bar.finish();
// Redraws at most every 100 ms ("\r" + line); silent when stderr is not a TTY or when
// disabled, so logs and CI output stay clean.
class ProgressBar {
public:
    ProgressBar(std::string label, std::size_t total, bool enabled = true);
    ~ProgressBar();
    ProgressBar(const ProgressBar&) = delete;
    ProgressBar& operator=(const ProgressBar&) = delete;

    // Adds n finished items; safe to call from several threads.
    void advance(std::size_t n = 1);
    // Draws the final state and a newline (idempotent).
    void finish();
    std::size_t done() const { return m_done.load(std::memory_order_relaxed); }

private:
    void draw(bool final_draw);

    std::string m_label;
    std::size_t m_total;
    bool m_enabled;
    bool m_finished = false;
    std::atomic<std::size_t> m_done{0};
    std::mutex m_mutex;
    std::chrono::steady_clock::time_point m_start;
    std::chrono::steady_clock::time_point m_last_draw;
};

}  // namespace caustics
