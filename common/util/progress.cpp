// SPDX-License-Identifier: Apache-2.0
#include "common/util/progress.h"

#include <algorithm>
#include <cstdio>
#include <unistd.h>

namespace caustics {

ProgressBar::ProgressBar(std::string label, std::size_t total, bool enabled)
    : m_label(std::move(label)), m_total(total),
      m_enabled(enabled && isatty(STDERR_FILENO) != 0),
      m_start(std::chrono::steady_clock::now()), m_last_draw(m_start) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::advance(std::size_t n) {
    m_done.fetch_add(n, std::memory_order_relaxed);
    if (!m_enabled)
        return;
    const auto now = std::chrono::steady_clock::now();
    std::unique_lock lock(m_mutex, std::try_to_lock);
    if (!lock.owns_lock() || now - m_last_draw < std::chrono::milliseconds(100))
        return;
    m_last_draw = now;
    draw(false);
}

void ProgressBar::finish() {
    std::lock_guard lock(m_mutex);
    if (m_finished)
        return;
    m_finished = true;
    if (m_enabled)
        draw(true);
}

void ProgressBar::draw(bool final_draw) {
    const std::size_t done = std::min(m_done.load(std::memory_order_relaxed), m_total);
    const double fraction =
        m_total == 0 ? 1.0 : static_cast<double>(done) / static_cast<double>(m_total);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
    constexpr int k_width = 30;
    const int filled = static_cast<int>(fraction * k_width);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(k_width, '.');
    char eta[32] = "";
    if (!final_draw && fraction > 0.0)
        std::snprintf(eta, sizeof eta, ", ETA %.0f s", elapsed * (1.0 - fraction) / fraction);
    std::fprintf(stderr, "\r%s [%s] %zu/%zu (%.0f%%) %.1f s%s   ", m_label.c_str(),
                 bar.c_str(), done, m_total, 100.0 * fraction, elapsed, eta);
    if (final_draw)
        std::fputc('\n', stderr);
    std::fflush(stderr);
}

}  // namespace caustics
