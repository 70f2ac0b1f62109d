// SPDX-License-Identifier: Apache-2.0
// TableBuilder: per-thread buffers, parallel counting sort by cell, per-cell merge.
#include "common/table/table_builder.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <utility>

#include "common/table/rounding.h"
#include "common/util/check.h"

namespace caustics::table {

namespace {

// Runs fn(begin, end) over [0, count) in chunks of `chunk`, on up to `threads` threads.
template <typename F>
void parallel_chunks(std::size_t count, std::size_t chunk, unsigned threads,
                     const F& fn) {
    const std::size_t chunks = (count + chunk - 1) / chunk;
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
        for (;;) {
            std::size_t k = next.fetch_add(1, std::memory_order_relaxed);
            if (k >= chunks)
                return;
            fn(k * chunk, std::min(count, (k + 1) * chunk));
        }
    };
    std::vector<std::thread> pool;
    const std::size_t extra = std::min<std::size_t>(threads, chunks);
    for (std::size_t t = 1; t < extra; ++t)
        pool.emplace_back(worker);
    worker();
    for (std::thread& thread : pool)
        thread.join();
}

// The bound order of a cell: bound descending, then (tuple, tuple2) ascending.
void sort_by_bound(std::span<Contribution> cell) {
    std::sort(cell.begin(), cell.end(), [](const Contribution& a, const Contribution& b) {
        if (a.bound != b.bound)
            return a.bound > b.bound;
        if (a.tuple != b.tuple)
            return a.tuple < b.tuple;
        return a.tuple2 < b.tuple2;
    });
}

// Tells whether the one-bounce contributions of a cell have distinct tuples, with one
// mark per tuple (a per-thread counter: a mark is never reused, so no clearing).
struct DistinctTuples {
    std::vector<std::uint64_t> seen;
    std::uint64_t mark = 0;

    bool all_distinct(std::span<const Contribution> cell) {
        ++mark;
        for (const Contribution& c : cell) {
            std::uint64_t& s = seen[c.tuple];
            if (s == mark)
                return false;
            s = mark;
        }
        return true;
    }
};

// Sums the contributions of one cell that share (tuple, tuple2), in place: returns the
// number of distinct tuples, now at the front of `cell`, each with its bound rounded up
// to float (held as a double) and sorted by bound descending, then (tuple, tuple2).
// `distinct` (one-bounce tables only, may be null) spots the usual case of no repeated
// tuple, which needs no summing: the same result without the sort by tuple.
std::size_t merge_cell(std::span<Contribution> cell, DistinctTuples* distinct) {
    if (distinct && distinct->all_distinct(cell)) {
        for (Contribution& c : cell)
            c.bound = static_cast<double>(round_up_to_float(c.bound));
        sort_by_bound(cell);
        return cell.size();
    }
    // Canonical order: the sum below depends only on the multiset of contributions.
    std::sort(cell.begin(), cell.end(), [](const Contribution& a, const Contribution& b) {
        if (a.tuple != b.tuple)
            return a.tuple < b.tuple;
        if (a.tuple2 != b.tuple2)
            return a.tuple2 < b.tuple2;
        return a.bound < b.bound;
    });
    std::size_t out = 0;
    for (std::size_t k = 0; k < cell.size();) {
        Contribution merged = cell[k];
        for (++k; k < cell.size() && cell[k].tuple == merged.tuple &&
                  cell[k].tuple2 == merged.tuple2;
             ++k)
            merged.bound = add_round_up(merged.bound, cell[k].bound);
        merged.bound = static_cast<double>(round_up_to_float(merged.bound));
        cell[out++] = merged;
    }
    sort_by_bound(cell.first(out));
    return out;
}

// Shard blocks: the first small (many shards hold few contributions), doubling up to
// 6 MiB, a whole number of 2 MiB huge pages of 24-byte contributions.
static_assert(sizeof(Contribution) == 24);
constexpr std::size_t k_first_block = 1024;
constexpr std::size_t k_max_block = (std::size_t{6} << 20) / sizeof(Contribution);

} // namespace

void TableShard::push(std::uint32_t i, std::uint32_t j, std::uint32_t tuple,
                      std::uint32_t tuple2, double bound) {
    CAUSTICS_CHECK(i < m_res && j < m_res);
    CAUSTICS_CHECK(tuple < m_tuple_count);
    CAUSTICS_CHECK(bound >= 0); // NaN fails too: a NaN bound is a bug upstream
    if (bound == 0)
        bound = 0; // -0 -> +0
    append(Contribution{j * m_res + i, tuple, tuple2, bound});
}

void TableShard::new_block() {
    const std::size_t next =
        m_blocks.empty() ? k_first_block : std::min(k_max_block, 2 * m_capacity);
    m_blocks.emplace_back(next);
    m_capacity = next;
    m_used = 0;
}

std::size_t TableShard::bytes() const {
    std::size_t n = 0;
    for (const auto& block : m_blocks)
        n += block.size() * sizeof(Contribution);
    return n;
}

void TableShard::add(std::uint32_t i, std::uint32_t j, std::uint32_t tuple,
                     double bound) {
    CAUSTICS_CHECK(!m_two_bounce);
    push(i, j, tuple, k_no_tuple, bound);
}

void TableShard::add(std::uint32_t i, std::uint32_t j, std::uint32_t tuple,
                     std::uint32_t tuple2, double bound) {
    CAUSTICS_CHECK(m_two_bounce);
    CAUSTICS_CHECK(tuple2 < m_tuple_count);
    push(i, j, tuple, tuple2, bound);
}

TableBuilder::TableBuilder(TableHeader header)
    : m_header(std::move(header)),
      m_direct(m_header.res, m_header.tuples.size(), is_two_bounce(m_header.chain)) {
    CAUSTICS_CHECK(m_header.res >= 1 && m_header.res <= k_max_table_res);
}

TableShard TableBuilder::make_shard() const {
    return TableShard(m_header.res, m_header.tuples.size(),
                      is_two_bounce(m_header.chain));
}

void TableBuilder::merge(TableShard&& shard) {
    CAUSTICS_CHECK(shard.m_res == m_header.res &&
                   shard.m_tuple_count == m_direct.m_tuple_count &&
                   shard.m_two_bounce == m_direct.m_two_bounce);
    TableShard taken = std::move(shard);
    shard.m_blocks.clear();
    shard.m_used = shard.m_capacity = shard.m_size = 0;
    if (taken.m_size == 0)
        return;
    std::lock_guard lock(m_mutex);
    m_merged.push_back(std::move(taken));
}

void TableBuilder::add(std::uint32_t i, std::uint32_t j, std::uint32_t tuple,
                       double bound) {
    std::lock_guard lock(m_mutex);
    m_direct.add(i, j, tuple, bound);
}

void TableBuilder::add(std::uint32_t i, std::uint32_t j, std::uint32_t tuple,
                       std::uint32_t tuple2, double bound) {
    std::lock_guard lock(m_mutex);
    m_direct.add(i, j, tuple, tuple2, bound);
}

std::size_t TableBuilder::contribution_count() const {
    std::lock_guard lock(m_mutex);
    std::size_t n = m_direct.size();
    for (const TableShard& shard : m_merged)
        n += shard.size();
    return n;
}

std::size_t TableBuilder::bytes() const {
    std::lock_guard lock(m_mutex);
    std::size_t n = m_direct.bytes();
    for (const TableShard& shard : m_merged)
        n += shard.bytes();
    return n;
}

Table TableBuilder::finalize(unsigned threads) {
    if (threads == 0)
        threads = std::max(1u, std::thread::hardware_concurrency());
    std::vector<TableShard> shards;
    {
        std::lock_guard lock(m_mutex);
        shards = std::move(m_merged);
        m_merged.clear();
        if (m_direct.size() > 0) {
            shards.push_back(std::move(m_direct));
            m_direct = make_shard();
        }
    }
    const std::uint32_t res = m_header.res;
    const std::size_t cells = std::size_t{res} * res;
    const bool two = is_two_bounce(m_header.chain);

    // Work items: the shards' blocks (at most k_max_block contributions each).
    struct Span {
        HugeBuffer<Contribution>* block;
        std::size_t count;
    };
    std::vector<Span> items;
    std::size_t total = 0;
    for (TableShard& shard : shards)
        for (std::size_t b = 0; b < shard.m_blocks.size(); ++b) {
            const std::size_t count =
                b + 1 == shard.m_blocks.size() ? shard.m_used : shard.m_blocks[b].size();
            items.push_back(Span{&shard.m_blocks[b], count});
            total += count;
        }
    // Runs fn over every contribution; `release`: frees each block once done with it
    // (the last pass), so that the blocks and the regrouped copy are not all held.
    auto over_items = [&](const auto& fn, bool release) {
        parallel_chunks(items.size(), 1, threads, [&](std::size_t begin, std::size_t) {
            const Span& item = items[begin];
            const Contribution* data = item.block->data();
            for (std::size_t k = 0; k < item.count; ++k)
                fn(data[k]);
            if (release)
                item.block->reset();
        });
    };

    // Counting sort by cell: histogram, exclusive prefix sums, scatter with per-cell
    // cursors. The order inside a cell is arbitrary here; merge_cell makes it canonical.
    std::vector<std::atomic<std::uint64_t>> cursor(cells);
    over_items([&](const Contribution& c) {
        cursor[c.cell].fetch_add(1, std::memory_order_relaxed);
    }, false);
    std::vector<std::uint64_t> start(cells + 1, 0);
    for (std::size_t c = 0; c < cells; ++c) {
        start[c + 1] = start[c] + cursor[c].load(std::memory_order_relaxed);
        cursor[c].store(start[c], std::memory_order_relaxed);
    }
    HugeBuffer<Contribution> grouped(total);
    over_items([&](const Contribution& c) {
        grouped[cursor[c.cell].fetch_add(1, std::memory_order_relaxed)] = c;
    }, true);
    items.clear();
    shards.clear();
    std::vector<std::atomic<std::uint64_t>>().swap(cursor);

    // Per cell: sum duplicates, round up, sort.
    constexpr std::size_t k_cells_per_chunk = 1024;
    std::vector<std::uint64_t> offsets(cells + 1, 0);
    const std::uint32_t tuple_count = m_header.tuples.size();
    parallel_chunks(cells, k_cells_per_chunk, threads, [&](std::size_t b, std::size_t e) {
        thread_local DistinctTuples distinct;
        if (!two && distinct.seen.size() < tuple_count)
            distinct.seen.assign(tuple_count, 0);
        for (std::size_t c = b; c < e; ++c)
            offsets[c + 1] =
                merge_cell(std::span<Contribution>(grouped.data() + start[c],
                                                   start[c + 1] - start[c]),
                           two ? nullptr : &distinct);
    });
    for (std::size_t c = 0; c < cells; ++c)
        offsets[c + 1] += offsets[c];

    const std::size_t n = offsets[cells];
    std::vector<std::uint32_t> tuples(n), tuples2(two ? n : 0);
    std::vector<float> bounds(n);
    parallel_chunks(cells, k_cells_per_chunk, threads, [&](std::size_t b, std::size_t e) {
        for (std::size_t c = b; c < e; ++c) {
            for (std::size_t k = 0; k < offsets[c + 1] - offsets[c]; ++k) {
                const Contribution& from = grouped[start[c] + k];
                const std::size_t to = offsets[c] + k;
                tuples[to] = from.tuple;
                if (two)
                    tuples2[to] = from.tuple2;
                bounds[to] = static_cast<float>(from.bound); // exact: already a float
            }
        }
    });
    grouped.reset();

    Result<Table> table = Table::make(m_header, std::move(offsets), std::move(tuples),
                                      std::move(tuples2), std::move(bounds));
    CAUSTICS_CHECK(table.has_value());
    return std::move(*table);
}

} // namespace caustics::table
