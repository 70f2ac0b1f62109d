// SPDX-License-Identifier: Apache-2.0
// TableBuilder: accumulates bound contributions from many threads into a Table.
#pragma once

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <vector>

#include "common/table/table.h"
#include "common/util/huge_buffer.h"

namespace caustics::table {

// One bound contribution, as buffered before finalize (24 bytes).
struct Contribution {
    std::uint32_t cell = 0; // j * res + i
    std::uint32_t tuple = 0;
    std::uint32_t tuple2 = k_no_tuple;
    double bound = 0;
};

// One thread's contributions: a plain append buffer, not thread-safe. Make one per
// worker thread with TableBuilder::make_shard, fill it, hand it to TableBuilder::merge.
class TableShard {
  public:
    // Adds `bound` for a one-bounce tuple at cell (i, j). CHECKs: the chain is
    // one-bounce, i, j < res, tuple < tuple count, bound >= 0 (NaN fails; +inf is
    // allowed and means "no finite bound").
    void add(std::uint32_t i, std::uint32_t j, std::uint32_t tuple, double bound);
    // Same for a two-bounce pair (tuple, tuple2); CHECKs the chain is two-bounce.
    void add(std::uint32_t i, std::uint32_t j, std::uint32_t tuple, std::uint32_t tuple2,
             double bound);

    std::size_t size() const { return m_size; }
    // Returns the heap bytes held by the buffer.
    std::size_t bytes() const;

  private:
    friend class TableBuilder;
    TableShard(std::uint32_t res, std::uint32_t tuple_count, bool two_bounce)
        : m_res(res), m_tuple_count(tuple_count), m_two_bounce(two_bounce) {}
    void push(std::uint32_t i, std::uint32_t j, std::uint32_t tuple, std::uint32_t tuple2,
              double bound);

    // Appends to the blocks (a new block when the last one is full): blocks are never
    // moved or copied, unlike a growing vector.
    void append(const Contribution& c) {
        if (m_used == m_capacity)
            new_block();
        m_blocks.back()[m_used++] = c;
        ++m_size;
    }
    void new_block();

    std::uint32_t m_res;
    std::uint32_t m_tuple_count;
    bool m_two_bounce;
    // Contributions in blocks of growing size (up to k_max_block), all full but the last.
    std::vector<HugeBuffer<Contribution>> m_blocks;
    std::size_t m_used = 0;      // entries in the last block
    std::size_t m_capacity = 0;  // size of the last block
    std::size_t m_size = 0;      // entries in all blocks
};

// Builds the table of one (res, chain, light, receiver). Contributions to the same (cell,
// tuple[, tuple2]) are summed: the bounder sends one per certified-injective sub-domain
// and the table bound must cover all paths together (CONTRACT.md). The sum is taken in a
// canonical order (contributions sorted by value) and rounded upward, so the result is
// >= the exact sum and identical whatever the thread count or arrival order.
//
// Memory: 24 bytes per contribution until finalize, which needs up to twice that while
// it regroups them by cell (it frees each block once copied), plus the table itself (8
// or 12 bytes per entry, 8 per cell). The blocks and the regrouped copy are huge-page
// mappings (HugeBuffer), so filling them costs few page faults.
class TableBuilder {
  public:
    // CHECKs 1 <= header.res <= k_max_table_res.
    explicit TableBuilder(TableHeader header);

    const TableHeader& header() const { return m_header; }

    // Returns an empty shard for this table; shards are independent of each other.
    TableShard make_shard() const;
    // Moves a shard's contributions into the builder. Thread-safe.
    void merge(TableShard&& shard);

    // Thread-safe single contributions (a mutex per call; prefer shards in hot loops).
    void add(std::uint32_t i, std::uint32_t j, std::uint32_t tuple, double bound);
    void add(std::uint32_t i, std::uint32_t j, std::uint32_t tuple, std::uint32_t tuple2,
             double bound);

    // Returns the contributions received so far (merged shards and single adds).
    std::size_t contribution_count() const;
    // Returns the heap bytes held by the buffered contributions.
    std::size_t bytes() const;

    // Returns the table: groups by cell, sums duplicates (upward), rounds each sum up to
    // float, sorts each cell by bound descending then (tuple, tuple2) ascending. Uses
    // `threads` threads (0: hardware concurrency). The builder is left empty.
    Table finalize(unsigned threads = 0);

  private:
    TableHeader m_header;
    mutable std::mutex m_mutex;
    TableShard m_direct;                              // single adds, under m_mutex
    std::vector<TableShard> m_merged;                 // merged shards, under m_mutex
};

} // namespace caustics::table
