// SPDX-License-Identifier: Apache-2.0
// Tests for table serialization: round trips, truncation, corruption, versions.
#include "common/table/table_io.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#define XXH_INLINE_ALL
#include <xxhash.h>

#include "common/table/table_builder.h"

namespace caustics::table {
namespace {

// A random table of `chain`, with at most `max_count` contributions.
Table random_table(std::uint64_t trial, Chain chain, std::uint64_t max_count) {
    std::mt19937_64 rng(trial);
    TableHeader header;
    header.chain = chain;
    header.light = static_cast<std::uint32_t>(rng() % 5);
    header.receiver = static_cast<std::uint32_t>(rng() % 5);
    header.res = 1 + static_cast<std::uint32_t>(rng() % 6);
    header.tuples = TupleSpace({{1, 3}, {4, 1 + static_cast<std::uint32_t>(rng() % 5)}});
    header.parameters = R"({"AR": 0.01, "U1T": 1e-6})";
    for (std::uint8_t& b : header.key)
        b = static_cast<std::uint8_t>(rng());
    TableBuilder builder(header);
    const std::uint32_t n = header.tuples.size(), res = header.res;
    const std::uint64_t count = max_count == 0 ? 0 : rng() % (max_count + 1);
    for (std::uint64_t k = 0; k < count; ++k) {
        auto i = static_cast<std::uint32_t>(rng() % res);
        auto j = static_cast<std::uint32_t>(rng() % res);
        auto t = static_cast<std::uint32_t>(rng() % n);
        double bound = rng() % 20 == 0
                           ? std::numeric_limits<double>::infinity()
                           : std::ldexp(static_cast<double>(rng() >> 11), -40);
        if (is_two_bounce(chain))
            builder.add(i, j, t, static_cast<std::uint32_t>(rng() % n), bound);
        else
            builder.add(i, j, t, bound);
    }
    return builder.finalize(1);
}

void expect_identical(const Table& a, const Table& b) {
    EXPECT_EQ(a.header(), b.header());
    EXPECT_TRUE(std::ranges::equal(a.cell_offsets(), b.cell_offsets()));
    EXPECT_TRUE(std::ranges::equal(a.tuples(), b.tuples()));
    EXPECT_TRUE(std::ranges::equal(a.tuples2(), b.tuples2()));
    ASSERT_EQ(a.bounds().size(), b.bounds().size());
    if (!a.bounds().empty()) {
        EXPECT_EQ(std::memcmp(a.bounds().data(), b.bounds().data(), a.bounds().size_bytes()),
                  0);
    }
    EXPECT_EQ(a.max_entries_per_cell(), b.max_entries_per_cell());
}

// Rewrites the trailing checksum so that only the structural checks can reject `bytes`.
void reseal(std::vector<std::uint8_t>& bytes) {
    std::uint64_t sum = XXH3_64bits(bytes.data(), bytes.size() - 8);
    for (int b = 0; b < 8; ++b)
        bytes[bytes.size() - 8 + b] = static_cast<std::uint8_t>(sum >> (8 * b));
}

void put_u32(std::vector<std::uint8_t>& bytes, std::size_t at, std::uint32_t value) {
    for (int b = 0; b < 4; ++b)
        bytes[at + b] = static_cast<std::uint8_t>(value >> (8 * b));
}

std::string error_of(std::span<const std::uint8_t> bytes) {
    Result<Table> table = deserialize(bytes);
    if (table)
        return "";
    EXPECT_EQ(table.error().code, ErrorCode::invalid_argument);
    return table.error().message;
}

TEST(TableIo, RoundTripOneAndTwoBounce) {
    for (std::uint64_t trial = 0; trial < 60; ++trial) {
        for (Chain chain :
             {Chain::R, Chain::T, Chain::RR, Chain::RT, Chain::TR, Chain::TT}) {
            Table table = random_table(trial, chain, trial % 10 == 0 ? 0 : 400);
            std::vector<std::uint8_t> bytes = serialize(table);
            Result<Table> back = deserialize(bytes);
            ASSERT_TRUE(back.has_value()) << back.error().message;
            expect_identical(table, *back);
            EXPECT_EQ(serialize(*back), bytes);
        }
    }
}

TEST(TableIo, StartsWithMagicAndVersion) {
    std::vector<std::uint8_t> bytes = serialize(random_table(1, Chain::R, 10));
    ASSERT_GE(bytes.size(), 16u);
    EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 8), "CAUSTBL1");
    EXPECT_EQ(bytes[8], k_table_format_version);
    EXPECT_EQ(bytes[9] | bytes[10] | bytes[11], 0);
}

TEST(TableIo, EveryTruncationFails) {
    for (Chain chain : {Chain::R, Chain::TT}) {
        std::vector<std::uint8_t> bytes = serialize(random_table(3, chain, 30));
        for (std::size_t size = 0; size < bytes.size(); ++size)
            ASSERT_NE(error_of(std::span(bytes).first(size)), "") << "size " << size;
        bytes.push_back(0);
        EXPECT_NE(error_of(bytes).find("trailing"), std::string::npos);
    }
}

TEST(TableIo, EverySingleByteCorruptionIsDetected) {
    for (Chain chain : {Chain::T, Chain::RT}) {
        const std::vector<std::uint8_t> good = serialize(random_table(5, chain, 30));
        std::mt19937_64 rng(static_cast<std::uint64_t>(chain));
        for (std::size_t at = 0; at < good.size(); ++at) {
            for (int flip = 0; flip < 3; ++flip) {
                std::vector<std::uint8_t> bad = good;
                bad[at] ^= static_cast<std::uint8_t>(1 + rng() % 255);
                ASSERT_NE(error_of(bad), "") << "byte " << at;
            }
        }
    }
}

TEST(TableIo, VersionAndMagicMessages) {
    std::vector<std::uint8_t> bytes = serialize(random_table(2, Chain::R, 10));
    std::vector<std::uint8_t> future = bytes;
    put_u32(future, 8, k_table_format_version + 1);
    EXPECT_NE(error_of(future).find("table format version 2 is newer"),
              std::string::npos);
    std::vector<std::uint8_t> zero = bytes;
    put_u32(zero, 8, 0);
    EXPECT_NE(error_of(zero).find("unknown table format version 0"), std::string::npos);
    std::vector<std::uint8_t> magic = bytes;
    magic[0] = 'X';
    EXPECT_NE(error_of(magic).find("bad magic"), std::string::npos);
    std::vector<std::uint8_t> sum = bytes;
    sum[sum.size() - 20] ^= 1;
    EXPECT_NE(error_of(sum).find("checksum"), std::string::npos);
}

// Resealed corruptions of the arrays: the table invariants must catch each one.
TEST(TableIo, InvalidTablesWithValidChecksumsAreRejected) {
    TableHeader header;
    header.res = 2;
    header.tuples = TupleSpace({{0, 3}});
    TableBuilder builder(header);
    builder.add(1, 0, 0, 2.0);
    builder.add(1, 0, 2, 1.0);
    builder.add(0, 1, 1, 0.5);
    const std::vector<std::uint8_t> good = serialize(builder.finalize(1));
    // Layout: prefix (16), header (56: 4 u32, key, one object, empty parameters, u64),
    // offsets [0, 0, 2, 3, 3], tuples [0, 2, 1], bounds [2, 1, 0.5], checksum.
    const std::size_t header_size = good[12] | (good[13] << 8);
    ASSERT_EQ(header_size, 56u);
    const std::size_t offsets = 16 + header_size, tuples = offsets + 5 * 8,
                      bounds = tuples + 3 * 4;
    ASSERT_EQ(good.size(), bounds + 3 * 4 + 8);
    using Patch = std::pair<std::size_t, std::uint32_t>;
    auto patched = [&](std::initializer_list<Patch> patches) {
        std::vector<std::uint8_t> bytes = good;
        for (auto [at, value] : patches)
            put_u32(bytes, at, value);
        reseal(bytes);
        return error_of(bytes);
    };
    auto bits = [](float f) { return std::bit_cast<std::uint32_t>(f); };
    auto has = [](const std::string& message, const char* part) {
        return message.find(part) != std::string::npos;
    };
    EXPECT_TRUE(has(patched({{tuples, 3}}), "tuple id"));
    EXPECT_TRUE(has(patched({{bounds, bits(std::nanf(""))}}), "NaN"));
    EXPECT_TRUE(has(patched({{bounds, bits(-2.0f)}}), "negative"));
    EXPECT_TRUE(has(patched({{bounds, bits(-0.0f)}}), "negative"));
    EXPECT_TRUE(has(patched({{bounds, bits(0.25f)}}), "not sorted"));
    // Equal bounds: tuple ids must strictly increase (no repeat, no descent).
    EXPECT_TRUE(has(patched({{bounds + 4, bits(2.0f)}, {tuples + 4, 0}}), "not sorted"));
    EXPECT_TRUE(has(patched({{bounds + 4, bits(2.0f)}, {tuples, 2}, {tuples + 4, 0}}),
                    "not sorted"));
    EXPECT_EQ(patched({{bounds + 4, bits(2.0f)}}), ""); // a valid tie
    EXPECT_TRUE(has(patched({{offsets + 8, 3}}), "decrease"));
    EXPECT_TRUE(has(patched({{offsets + 8 * 4, 2}}), "last cell offset"));
    EXPECT_TRUE(has(patched({{offsets, 1}}), "first cell offset"));
    EXPECT_TRUE(has(patched({{16, 9}}), "chain"));
    EXPECT_TRUE(has(patched({{16 + 12, 0}}), "res"));
    EXPECT_TRUE(has(patched({{16 + 12, k_max_table_res + 1}}), "res"));
    EXPECT_NE(patched({{16 + 32, 2}}), ""); // object_count: ids no longer increase
    EXPECT_EQ(patched({{bounds, bits(std::numeric_limits<float>::infinity())}}), "");
}

} // namespace
} // namespace caustics::table
