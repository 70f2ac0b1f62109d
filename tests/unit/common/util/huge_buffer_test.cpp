// SPDX-License-Identifier: Apache-2.0
// HugeBuffer: small buffers from operator new, large ones 2 MiB aligned mappings; both
// hold what is written; moves hand the memory over.
#include "common/util/huge_buffer.h"

#include <cstdint>
#include <numeric>

#include <gtest/gtest.h>

namespace caustics {
namespace {

constexpr std::uintptr_t k_two_mib = std::uintptr_t{2} << 20;

TEST(HugeBuffer, LargeBuffersAreHugePageAlignedAndHoldTheirValues) {
    const std::size_t count = (std::size_t{5} << 20) / sizeof(std::uint64_t) + 3;  // > 5 MiB
    HugeBuffer<std::uint64_t> b(count);
    ASSERT_EQ(b.size(), count);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.data()) % k_two_mib, 0u);
    for (std::size_t k = 0; k < count; ++k)
        b[k] = k * 2654435761u;
    std::uint64_t sum = 0;
    for (std::size_t k = 0; k < count; ++k)
        sum += b[k] ^ (k * 2654435761u);
    EXPECT_EQ(sum, 0u);
}

TEST(HugeBuffer, SmallBuffersAndMovesKeepTheirContents) {
    HugeBuffer<int> small(100);
    std::iota(small.data(), small.data() + small.size(), 0);
    HugeBuffer<int> moved(std::move(small));
    EXPECT_EQ(small.size(), 0u);
    EXPECT_EQ(small.data(), nullptr);
    ASSERT_EQ(moved.size(), 100u);
    EXPECT_EQ(moved[99], 99);
    HugeBuffer<int> big((std::size_t{3} << 20) / sizeof(int));
    big[big.size() - 1] = 7;
    moved = std::move(big);  // frees the small buffer, takes the mapping
    ASSERT_EQ(moved.size(), (std::size_t{3} << 20) / sizeof(int));
    EXPECT_EQ(moved[moved.size() - 1], 7);
    moved.reset();
    EXPECT_EQ(moved.size(), 0u);
    HugeBuffer<int> empty(0);
    EXPECT_EQ(empty.data(), nullptr);
}

}  // namespace
}  // namespace caustics
