// SPDX-License-Identifier: Apache-2.0
// Tests for TupleSpace: dense prefix-offset ids, encode/decode, range checks.
#include "common/table/tuple_space.h"

#include <cstdint>
#include <random>

#include <gtest/gtest.h>

namespace caustics::table {
namespace {

// Random objects with increasing ids (gaps allowed) and 0..40 triangles each.
std::vector<TupleObject> random_objects(std::mt19937_64& rng) {
    std::vector<TupleObject> objects;
    std::uint32_t id = static_cast<std::uint32_t>(rng() % 3);
    const std::uint64_t count = rng() % 8;
    for (std::uint64_t k = 0; k < count; ++k) {
        objects.push_back(TupleObject{id, static_cast<std::uint32_t>(rng() % 41)});
        id += 1 + static_cast<std::uint32_t>(rng() % 3);
    }
    return objects;
}

TEST(TupleSpace, EncodeDecodeRoundTrip) {
    for (std::uint64_t trial = 0; trial < 500; ++trial) {
        std::mt19937_64 rng(trial);
        std::vector<TupleObject> objects = random_objects(rng);
        TupleSpace space(objects);
        // Ids are dense and follow object order, then triangle order.
        std::uint32_t expected = 0;
        for (const TupleObject& o : objects) {
            for (std::uint32_t t = 0; t < o.triangle_count; ++t) {
                ASSERT_EQ(space.encode(o.object, t), expected) << "trial " << trial;
                ASSERT_EQ(space.decode(expected), (TupleRef{o.object, t}));
                ++expected;
            }
        }
        ASSERT_EQ(space.size(), expected);
    }
}

TEST(TupleSpace, OutOfRangePairsAreNotEncoded) {
    for (std::uint64_t trial = 0; trial < 200; ++trial) {
        std::mt19937_64 rng(trial);
        std::vector<TupleObject> objects = random_objects(rng);
        TupleSpace space(objects);
        for (std::uint32_t id = 0; id < 30; ++id) {
            bool present = false;
            for (const TupleObject& o : objects) {
                present = present || o.object == id;
                if (o.object == id) {
                    EXPECT_FALSE(space.try_encode(id, o.triangle_count).has_value());
                    EXPECT_FALSE(space.try_encode(id, k_no_tuple).has_value());
                }
            }
            if (!present) {
                EXPECT_FALSE(space.try_encode(id, 0).has_value()) << "trial " << trial;
            }
        }
    }
}

TEST(TupleSpace, MakeRejectsBadLists) {
    EXPECT_FALSE(TupleSpace::make({{2, 1}, {1, 1}}).has_value());
    EXPECT_FALSE(TupleSpace::make({{1, 1}, {1, 1}}).has_value());
    EXPECT_FALSE(TupleSpace::make({{0, 1u << 31}, {1, 1u << 31}}).has_value());
    EXPECT_FALSE(TupleSpace::make({{0, k_no_tuple}}).has_value());
    Result<TupleSpace> largest = TupleSpace::make({{0, k_no_tuple - 1}});
    ASSERT_TRUE(largest.has_value());
    EXPECT_EQ(largest->decode(k_no_tuple - 2), (TupleRef{0, k_no_tuple - 2}));
    EXPECT_EQ(TupleSpace::make({}).value().size(), 0u);
    Result<TupleSpace> bad = TupleSpace::make({{5, 1}, {3, 1}});
    ASSERT_FALSE(bad.has_value());
    EXPECT_EQ(bad.error().code, ErrorCode::invalid_argument);
    EXPECT_NE(bad.error().message.find("strictly increasing"), std::string::npos);
}

TEST(TupleSpace, ZeroTriangleObjectsAreSkippedByDecode) {
    TupleSpace space({{0, 2}, {1, 0}, {2, 0}, {7, 1}});
    EXPECT_EQ(space.size(), 3u);
    EXPECT_EQ(space.decode(1), (TupleRef{0, 1}));
    EXPECT_EQ(space.decode(2), (TupleRef{7, 0}));
    EXPECT_FALSE(space.try_encode(1, 0).has_value());
}

TEST(TupleSpaceDeathTest, ChecksRanges) {
    TupleSpace space({{0, 2}, {3, 1}});
    EXPECT_DEATH(space.decode(3), "check failed");
    EXPECT_DEATH(space.encode(3, 1), "check failed");
    EXPECT_DEATH(space.encode(1, 0), "check failed");
    EXPECT_DEATH(TupleSpace({{1, 1}, {0, 1}}), "check failed");
}

} // namespace
} // namespace caustics::table
