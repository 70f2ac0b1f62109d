// SPDX-License-Identifier: Apache-2.0
// BandAssembly, the one reassembly of StreamTable bands (worker fetch and caustics-cache
// inspection): bands in order make the bytes, a band of another key or out of order is
// refused without changing the assembly, and next_band() is where a broken stream
// resumes.
#include <gtest/gtest.h>

#include <string>

#include "client/net/band_assembly.h"
#include "proto/codec/plan_codec.h"

namespace caustics::net {
namespace {

table::TableKey key_of(std::uint8_t seed) {
    table::TableKey key{};
    for (std::size_t k = 0; k < key.size(); ++k)
        key[k] = static_cast<std::uint8_t>(seed + 7 * k);
    return key;
}

v1::TableBand band(const table::TableKey& key, std::uint32_t index, std::uint32_t count,
                   std::uint64_t total, std::uint64_t offset, const std::string& data) {
    v1::TableBand b;
    b.set_table_key(codec::key_bytes(key));
    b.set_band_index(index);
    b.set_band_count(count);
    b.set_total_bytes(total);
    b.set_offset(offset);
    b.set_data(data);
    return b;
}

TEST(BandAssembly, BandsInOrderMakeTheBytes) {
    const table::TableKey key = key_of(3);
    BandAssembly a(key, 1000);
    EXPECT_FALSE(a.complete());
    EXPECT_EQ(a.accept(band(key, 0, 3, 7, 0, "abc")), "");
    EXPECT_EQ(a.next_band(), 1u);
    EXPECT_EQ(a.accept(band(key, 1, 3, 7, 3, "de")), "");
    EXPECT_FALSE(a.complete());
    EXPECT_EQ(a.accept(band(key, 2, 3, 7, 5, "fg")), "");
    EXPECT_TRUE(a.complete());
    EXPECT_EQ(std::string(a.bytes().begin(), a.bytes().end()), "abcdefg");
}

TEST(BandAssembly, ABandOfAnotherTableIsRefused) {
    const table::TableKey key = key_of(3);
    BandAssembly a(key, 1000);
    EXPECT_EQ(a.accept(band(key, 0, 2, 4, 0, "ab")), "");
    const std::string problem = a.accept(band(key_of(4), 1, 2, 4, 2, "cd"));
    EXPECT_NE(problem.find("another table"), std::string::npos) << problem;
    EXPECT_EQ(a.next_band(), 1u);  // unchanged: a resumed stream asks for band 1 again
    EXPECT_EQ(a.accept(band(key, 1, 2, 4, 2, "cd")), "");
    EXPECT_TRUE(a.complete());
}

TEST(BandAssembly, OutOfOrderOrInconsistentBandsAreRefused) {
    const table::TableKey key = key_of(9);
    BandAssembly a(key, 1000);
    EXPECT_NE(a.accept(band(key, 1, 2, 4, 2, "cd")), "");  // not the first band
    EXPECT_EQ(a.band_count(), 0u);                          // nothing announced yet
    EXPECT_EQ(a.accept(band(key, 0, 2, 4, 0, "ab")), "");
    EXPECT_NE(a.accept(band(key, 1, 3, 4, 2, "cd")), "");   // another count
    EXPECT_NE(a.accept(band(key, 1, 2, 5, 2, "cd")), "");   // another size
    EXPECT_NE(a.accept(band(key, 1, 2, 4, 1, "cd")), "");   // another offset
    EXPECT_NE(a.accept(band(key, 1, 2, 4, 2, "cde")), "");  // past the end
    EXPECT_EQ(std::string(a.bytes().begin(), a.bytes().end()), "ab");
    EXPECT_EQ(a.accept(band(key, 1, 2, 4, 2, "cd")), "");
    EXPECT_TRUE(a.complete());
}

TEST(BandAssembly, AnnouncedSizesAreBounded) {
    const table::TableKey key = key_of(1);
    BandAssembly a(key, 10);
    EXPECT_NE(a.accept(band(key, 0, 1, 11, 0, "x")), "");  // above max_bytes
    EXPECT_NE(a.accept(band(key, 0, 0, 0, 0, "")), "");    // no band at all
    EXPECT_FALSE(a.complete());
}

}  // namespace
}  // namespace caustics::net
