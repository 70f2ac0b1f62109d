// SPDX-License-Identifier: Apache-2.0
// Tests for TableBuilder: sums against a brute-force map, threads, order, checks, volume.
#include "common/table/table_builder.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <random>
#include <thread>
#include <tuple>

#include <gtest/gtest.h>

namespace caustics::table {
namespace {

using Key = std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>; // cell, t, t2
constexpr double k_inf = std::numeric_limits<double>::infinity();

struct Case {
    TableHeader header;
    std::vector<Contribution> contributions;
};

// A random table problem. Bounds are k * 2^-20 with k < 2^40: more bits than a float
// holds, yet every sum of them is exact in double, so the map's sum is the exact sum.
Case random_case(std::uint64_t trial) {
    std::mt19937_64 rng(trial);
    Case c;
    c.header.chain = static_cast<Chain>(rng() % 6);
    c.header.light = static_cast<std::uint32_t>(rng() % 3);
    c.header.receiver = static_cast<std::uint32_t>(rng() % 3);
    c.header.res = 1 + static_cast<std::uint32_t>(rng() % 9);
    c.header.tuples = TupleSpace({{0, 1 + static_cast<std::uint32_t>(rng() % 5)},
                                  {2, static_cast<std::uint32_t>(rng() % 4)}});
    const bool two = is_two_bounce(c.header.chain);
    const std::uint32_t res = c.header.res, n_tuples = c.header.tuples.size();
    const std::uint64_t count = rng() % 3000;
    for (std::uint64_t k = 0; k < count; ++k) {
        Contribution x;
        x.cell = static_cast<std::uint32_t>(rng() % (res * res));
        x.tuple = static_cast<std::uint32_t>(rng() % n_tuples);
        x.tuple2 = two ? static_cast<std::uint32_t>(rng() % n_tuples) : k_no_tuple;
        std::uint64_t kind = rng() % 100;
        if (kind == 0)
            x.bound = k_inf;
        else if (kind == 1)
            x.bound = 0;
        else
            x.bound = std::ldexp(static_cast<double>(1 + (rng() >> 24)), -20);
        c.contributions.push_back(x);
    }
    return c;
}

// Builds `c` on `threads` threads, each owning a shard; every 7th contribution goes
// through the builder's locked add instead.
Table build(const Case& c, unsigned threads) {
    TableBuilder builder(c.header);
    const bool two = is_two_bounce(c.header.chain);
    const std::uint32_t res = c.header.res;
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t) {
        pool.emplace_back([&, t] {
            TableShard shard = builder.make_shard();
            for (std::size_t k = t; k < c.contributions.size(); k += threads) {
                const Contribution& x = c.contributions[k];
                std::uint32_t i = x.cell % res, j = x.cell / res;
                if (k % 7 == 3)
                    two ? builder.add(i, j, x.tuple, x.tuple2, x.bound)
                        : builder.add(i, j, x.tuple, x.bound);
                else
                    two ? shard.add(i, j, x.tuple, x.tuple2, x.bound)
                        : shard.add(i, j, x.tuple, x.bound);
            }
            builder.merge(std::move(shard));
        });
    }
    for (std::thread& thread : pool)
        thread.join();
    EXPECT_EQ(builder.contribution_count(), c.contributions.size());
    return builder.finalize(threads);
}

TEST(TableBuilder, MatchesBruteForceSumsOnSeveralThreads) {
    for (std::uint64_t trial = 0; trial < 60; ++trial) {
        Case c = random_case(trial);
        std::map<Key, double> reference;
        for (const Contribution& x : c.contributions)
            reference[Key{x.cell, x.tuple, x.tuple2}] += x.bound;
        const unsigned threads = 2 + static_cast<unsigned>(trial % 3);
        Table table = build(c, threads);
        ASSERT_EQ(table.entry_count(), reference.size()) << "trial " << trial;
        const std::uint32_t res = c.header.res;
        for (const auto& [key, sum] : reference) {
            auto [cell, t, t2] = key;
            std::optional<TableEntry> e = table.find(cell % res, cell / res, t, t2);
            ASSERT_TRUE(e.has_value()) << "trial " << trial << " cell " << cell;
            const auto bound = static_cast<double>(e->bound);
            ASSERT_GE(bound, sum) << "trial " << trial;
            if (std::isfinite(sum))
                ASSERT_LE(bound, sum * (1 + 0x1p-22)) << "trial " << trial;
            else
                ASSERT_EQ(bound, k_inf);
        }
        for (std::uint32_t j = 0; j < res; ++j)
            for (std::uint32_t i = 0; i < res; ++i) {
                CellView view = table.cell(i, j);
                for (std::size_t k = 1; k < view.size(); ++k)
                    ASSERT_GE(view.bounds()[k - 1], view.bounds()[k]);
            }
        // Deterministic: one thread, contributions in reverse order.
        Case reversed = c;
        std::reverse(reversed.contributions.begin(), reversed.contributions.end());
        Table single = build(reversed, 1);
        ASSERT_TRUE(std::ranges::equal(single.cell_offsets(), table.cell_offsets()));
        ASSERT_TRUE(std::ranges::equal(single.tuples(), table.tuples()));
        ASSERT_TRUE(std::ranges::equal(single.tuples2(), table.tuples2()));
        ASSERT_TRUE(std::ranges::equal(single.bounds(), table.bounds()));
        EXPECT_EQ(table.header(), c.header);
    }
}

TEST(TableBuilder, SumIsRoundedUpward) {
    TableHeader header;
    header.tuples = TupleSpace({{0, 1}});
    TableBuilder builder(header);
    builder.add(0, 0, 0, 1.0);
    for (int k = 0; k < 1000; ++k)
        builder.add(0, 0, 0, 0x1p-60); // a round-to-nearest sum would stay at 1.0
    Table table = builder.finalize(1);
    ASSERT_EQ(table.entry_count(), 1u);
    EXPECT_EQ(table.bounds()[0], std::nextafter(1.0f, 2.0f));
}

TEST(TableBuilder, CellsAreRowMajorAndTiesSortByTuple) {
    TableHeader header;
    header.chain = Chain::RT;
    header.res = 3;
    header.tuples = TupleSpace({{0, 4}});
    TableBuilder builder(header);
    builder.add(2, 0, 3, 1, 0.5); // cell (2, 0): index 2
    builder.add(2, 0, 1, 2, 0.5);
    builder.add(2, 0, 1, 0, 0.5);
    builder.add(2, 0, 0, 0, 0.25);
    builder.add(2, 0, 2, 2, 2.0);
    builder.add(0, 2, 0, 0, -0.0); // cell (0, 2): index 6; -0 is stored as +0
    Table table = builder.finalize(2);
    std::vector<std::uint64_t> offsets(table.cell_offsets().begin(),
                                       table.cell_offsets().end());
    EXPECT_EQ(offsets, (std::vector<std::uint64_t>{0, 0, 0, 5, 5, 5, 5, 6, 6, 6}));
    CellView view = table.cell(2, 0);
    ASSERT_EQ(view.size(), 5u);
    EXPECT_EQ(view[0], (TableEntry{2, 2, 2.0f}));
    EXPECT_EQ(view[1], (TableEntry{1, 0, 0.5f}));
    EXPECT_EQ(view[2], (TableEntry{1, 2, 0.5f}));
    EXPECT_EQ(view[3], (TableEntry{3, 1, 0.5f}));
    EXPECT_EQ(view[4], (TableEntry{0, 0, 0.25f}));
    EXPECT_FALSE(std::signbit(table.cell(0, 2)[0].bound));
    EXPECT_TRUE(table.cell(0, 0).empty());
    EXPECT_EQ(table.max_entries_per_cell(), 5u);
    EXPECT_FALSE(table.find(2, 0, 2, 1).has_value());
}

TEST(TableBuilder, EmptyBuilderGivesEmptyTable) {
    TableHeader header;
    header.res = 4;
    Table table = TableBuilder(header).finalize();
    EXPECT_EQ(table.entry_count(), 0u);
    EXPECT_EQ(table.cell_offsets().size(), 17u);
    EXPECT_EQ(table.max_entries_per_cell(), 0u);
}

TEST(TableBuilderDeathTest, ChecksContributions) {
    TableHeader header;
    header.res = 2;
    header.tuples = TupleSpace({{0, 2}});
    TableBuilder builder(header);
    EXPECT_DEATH(builder.add(0, 0, 0, std::nan("")), "check failed");
    EXPECT_DEATH(builder.add(0, 0, 0, -1e-300), "check failed");
    EXPECT_DEATH(builder.add(2, 0, 0, 1.0), "check failed");
    EXPECT_DEATH(builder.add(0, 2, 0, 1.0), "check failed");
    EXPECT_DEATH(builder.add(0, 0, 2, 1.0), "check failed");
    EXPECT_DEATH(builder.add(0, 0, 0, 0, 1.0), "check failed"); // R is one-bounce
}

// Volume: CAUSTICS_TABLE_VOLUME contributions (default 1M) over 1194 triangles at res
// 512; prints bytes and timings.
TEST(TableBuilder, VolumeMemoryAndTime) {
    const char* env = std::getenv("CAUSTICS_TABLE_VOLUME");
    const std::size_t count = env ? std::strtoull(env, nullptr, 10) : 1000000;
    TableHeader header;
    header.res = 512;
    header.tuples = TupleSpace({{0, 1194}});
    TableBuilder builder(header);
    const unsigned threads = 4;
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t) {
        pool.emplace_back([&, t] {
            std::mt19937_64 rng(t);
            TableShard shard = builder.make_shard();
            for (std::size_t k = t; k < count; k += threads)
                shard.add(static_cast<std::uint32_t>(rng() % 512),
                          static_cast<std::uint32_t>(rng() % 512),
                          static_cast<std::uint32_t>(rng() % 1194),
                          std::ldexp(static_cast<double>(rng() >> 11), -53));
            builder.merge(std::move(shard));
        });
    }
    for (std::thread& thread : pool)
        thread.join();
    const std::size_t builder_bytes = builder.bytes();
    auto start = std::chrono::steady_clock::now();
    Table table = builder.finalize();
    double ms = std::chrono::duration<double, std::milli>(
                    std::chrono::steady_clock::now() - start)
                    .count();
    std::printf("contributions %zu: builder %.1f B each; entries %llu: table %.2f B each "
                "(%zu B total, cells 512^2); finalize %.0f ms\n",
                count, static_cast<double>(builder_bytes) / static_cast<double>(count),
                static_cast<unsigned long long>(table.entry_count()),
                static_cast<double>(table.bytes()) /
                    static_cast<double>(std::max<std::uint64_t>(1, table.entry_count())),
                table.bytes(), ms);
    EXPECT_LE(table.entry_count(), count);
    EXPECT_GT(table.entry_count(), count * 95 / 100); // few duplicates at this density
}

} // namespace
} // namespace caustics::table
