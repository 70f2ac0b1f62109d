// SPDX-License-Identifier: Apache-2.0
// parallel_for: dynamic scheduling of independent work items over std::threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace caustics {

// Returns the number of hardware threads (at least 1): the default for --threads.
inline int default_thread_count() {
    return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// Calls body(item, worker) for every item in [0, count) on `threads` workers (worker ids
// 0 .. threads-1), handing out items one at a time (work per item varies a lot: a
// triangle's quadtree may have 1 node or 10^5). Returns when all items are done.
template <typename Body>
void parallel_for(std::size_t count, int threads, Body&& body) {
    const int workers = std::max(1, std::min<int>(threads, static_cast<int>(count)));
    if (workers == 1) {
        for (std::size_t item = 0; item < count; ++item)
            body(item, 0);
        return;
    }
    std::atomic<std::size_t> next{0};
    auto run = [&](int worker) {
        for (std::size_t item; (item = next.fetch_add(1)) < count;)
            body(item, worker);
    };
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(workers - 1));
    for (int w = 1; w < workers; ++w)
        pool.emplace_back(run, w);
    run(0);
    for (auto& t : pool)
        t.join();
}

}  // namespace caustics
