// SPDX-License-Identifier: Apache-2.0
// The table format pinned: two checked-in version-1 blobs (tests/data/tables, README there)
// decode with the current reader to the values written out below, field by field; the
// current writer still produces them byte for byte; a flipped byte and a truncated copy
// are rejected. The round-trip tests (table_io_test.cpp) cannot catch a format change
// made on both sides at once; these can.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/table/table_builder.h"
#include "common/table/table_io.h"

namespace caustics::table {
namespace {

const std::filesystem::path k_tables =
    std::filesystem::path(CAUSTICS_SOURCE_DIR) / "tests" / "data" / "tables";
constexpr float k_inf = std::numeric_limits<float>::infinity();

// Returns the bytes of a checked-in blob; fails the test (naming the file) when it cannot
// be read, so a missing blob never passes.
std::vector<std::uint8_t> read_blob(const std::string& name) {
    const std::filesystem::path path = k_tables / name;
    std::ifstream in(path, std::ios::binary);
    EXPECT_TRUE(in.good()) << "the pinned table blob " << path
                           << " (tests/data/tables) is missing or unreadable";
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in),
                                     std::istreambuf_iterator<char>());
}

TableKey key_0_to_15() {
    TableKey key{};
    for (std::size_t b = 0; b < key.size(); ++b)
        key[b] = static_cast<std::uint8_t>(b);
    return key;
}

// The tables the blobs were written from (once, by serialize(); tests/data/tables/README.md).
Table pinned_r_table() {
    TableHeader h;
    h.chain = Chain::R;
    h.light = 1;
    h.receiver = 2;
    h.res = 2;
    h.tuples = TupleSpace({{0, 3}, {2, 2}});
    h.parameters = R"({"alpha":2,"sigma":0.0001})";
    h.key = key_0_to_15();
    TableBuilder b(h);
    b.add(0, 0, 1, 0.5);
    b.add(0, 0, 4, 2.25);
    b.add(0, 1, 0, std::numeric_limits<double>::infinity());
    b.add(1, 1, 3, 0.75);
    b.add(1, 1, 0, 0.0);
    b.add(1, 1, 2, 0.75);
    return b.finalize(1);
}

Table pinned_rt_table() {
    TableHeader h;
    h.chain = Chain::RT;
    h.light = 3;
    h.receiver = 1;
    h.res = 2;
    h.tuples = TupleSpace({{1, 2}, {5, 1}});
    h.parameters = "min_box=0.001";
    TableKey key{};
    key.fill(0xa5);
    key[15] = 0x01;
    h.key = key;
    TableBuilder b(h);
    b.add(1, 0, 2, 0, 1.0);
    b.add(1, 0, 0, 2, 1.0);
    b.add(1, 1, 1, 1, 3.5);
    return b.finalize(1);
}

TEST(TableFormatV1, OneBounceBlobDecodesToItsValues) {
    const std::vector<std::uint8_t> blob = read_blob("v1_r_res2.cbt");
    ASSERT_EQ(blob.size(), 202u);  // 16 + header 90 + offsets 40 + tuples 24 + bounds 24 + 8
    EXPECT_EQ(std::string(blob.begin(), blob.begin() + 8), "CAUSTBL1");
    Result<Table> t = deserialize(blob);
    ASSERT_TRUE(t.has_value()) << t.error().message;
    const TableHeader& h = t->header();
    EXPECT_EQ(t->format_version(), 1u);
    EXPECT_EQ(h.chain, Chain::R);
    EXPECT_FALSE(t->two_bounce());
    EXPECT_EQ(h.light, 1u);
    EXPECT_EQ(h.receiver, 2u);
    EXPECT_EQ(h.res, 2u);
    EXPECT_EQ(h.key, key_0_to_15());
    ASSERT_EQ(h.tuples.objects().size(), 2u);
    EXPECT_EQ(h.tuples.objects()[0], (TupleObject{0, 3}));
    EXPECT_EQ(h.tuples.objects()[1], (TupleObject{2, 2}));
    EXPECT_EQ(h.tuples.size(), 5u);
    EXPECT_EQ(h.parameters, R"({"alpha":2,"sigma":0.0001})");
    EXPECT_EQ(t->entry_count(), 6u);
    EXPECT_EQ(t->max_entries_per_cell(), 3u);
    // Cells c = j * res + i: (0,0) 2 entries, (1,0) none, (0,1) 1, (1,1) 3.
    EXPECT_EQ(std::vector<std::uint64_t>(t->cell_offsets().begin(), t->cell_offsets().end()),
              (std::vector<std::uint64_t>{0, 2, 2, 3, 6}));
    EXPECT_EQ(std::vector<std::uint32_t>(t->tuples().begin(), t->tuples().end()),
              (std::vector<std::uint32_t>{4, 1, 0, 2, 3, 0}));
    EXPECT_TRUE(t->tuples2().empty());
    EXPECT_EQ(std::vector<float>(t->bounds().begin(), t->bounds().end()),
              (std::vector<float>{2.25f, 0.5f, k_inf, 0.75f, 0.75f, 0.0f}));
    EXPECT_FALSE(std::signbit(t->bounds()[5]));  // +0, not -0
    // The same through the cell view.
    EXPECT_EQ(t->cell(0, 0)[0], (TableEntry{4, k_no_tuple, 2.25f}));
    EXPECT_EQ(t->cell(0, 0)[1], (TableEntry{1, k_no_tuple, 0.5f}));
    EXPECT_TRUE(t->cell(1, 0).empty());
    EXPECT_EQ(t->cell(0, 1)[0], (TableEntry{0, k_no_tuple, k_inf}));
    EXPECT_EQ(t->cell(1, 1).size(), 3u);
    EXPECT_EQ(t->cell(1, 1)[2], (TableEntry{0, k_no_tuple, 0.0f}));
    EXPECT_EQ(h.tuples.decode(4).object, 2u);
    EXPECT_EQ(h.tuples.decode(4).triangle, 1u);
}

TEST(TableFormatV1, TwoBounceBlobDecodesToItsValues) {
    const std::vector<std::uint8_t> blob = read_blob("v1_rt_res2.cbt");
    ASSERT_EQ(blob.size(), 177u);  // 16 + 77 + 40 + tuples 12 + tuples2 12 + bounds 12 + 8
    Result<Table> t = deserialize(blob);
    ASSERT_TRUE(t.has_value()) << t.error().message;
    const TableHeader& h = t->header();
    EXPECT_EQ(h.chain, Chain::RT);
    EXPECT_TRUE(t->two_bounce());
    EXPECT_EQ(h.light, 3u);
    EXPECT_EQ(h.receiver, 1u);
    EXPECT_EQ(h.res, 2u);
    TableKey key{};
    key.fill(0xa5);
    key[15] = 0x01;
    EXPECT_EQ(h.key, key);
    ASSERT_EQ(h.tuples.objects().size(), 2u);
    EXPECT_EQ(h.tuples.objects()[0], (TupleObject{1, 2}));
    EXPECT_EQ(h.tuples.objects()[1], (TupleObject{5, 1}));
    EXPECT_EQ(h.parameters, "min_box=0.001");
    EXPECT_EQ(t->entry_count(), 3u);
    EXPECT_EQ(std::vector<std::uint64_t>(t->cell_offsets().begin(), t->cell_offsets().end()),
              (std::vector<std::uint64_t>{0, 0, 2, 2, 3}));
    // Equal bounds: ties ordered by (tuple, tuple2) ascending.
    EXPECT_EQ(std::vector<std::uint32_t>(t->tuples().begin(), t->tuples().end()),
              (std::vector<std::uint32_t>{0, 2, 1}));
    EXPECT_EQ(std::vector<std::uint32_t>(t->tuples2().begin(), t->tuples2().end()),
              (std::vector<std::uint32_t>{2, 0, 1}));
    EXPECT_EQ(std::vector<float>(t->bounds().begin(), t->bounds().end()),
              (std::vector<float>{1.0f, 1.0f, 3.5f}));
    EXPECT_EQ(t->find(1, 1, 1, 1), (TableEntry{1, 1, 3.5f}));
    EXPECT_FALSE(t->find(1, 1, 1, 0).has_value());
}

// A change of the writer shows here even when the reader changed along with it.
TEST(TableFormatV1, CurrentWriterReproducesTheBlobs) {
    EXPECT_EQ(serialize(pinned_r_table()), read_blob("v1_r_res2.cbt"));
    EXPECT_EQ(serialize(pinned_rt_table()), read_blob("v1_rt_res2.cbt"));
}

std::string error_of(const std::vector<std::uint8_t>& bytes) {
    Result<Table> t = deserialize(bytes);
    return t ? std::string() : t.error().message;
}

TEST(TableFormatV1, FlippedByteAndTruncatedCopiesAreRejected) {
    for (const char* name : {"v1_r_res2.cbt", "v1_rt_res2.cbt"}) {
        const std::vector<std::uint8_t> blob = read_blob(name);
        ASSERT_GT(blob.size(), 100u) << name;
        // One bit of the last bound's bytes (just before the checksum).
        std::vector<std::uint8_t> flipped = blob;
        flipped[blob.size() - 9] ^= 0x01;
        EXPECT_NE(error_of(flipped).find("checksum mismatch"), std::string::npos)
            << name << ": " << error_of(flipped);
        // One bit of the light index in the header.
        std::vector<std::uint8_t> header = blob;
        header[20] ^= 0x10;
        EXPECT_NE(error_of(header).find("checksum mismatch"), std::string::npos)
            << name << ": " << error_of(header);
        // The checksum's last byte dropped; and only the prefix left.
        const std::vector<std::uint8_t> truncated(blob.begin(), blob.end() - 1);
        EXPECT_NE(error_of(truncated).find("truncated"), std::string::npos)
            << name << ": " << error_of(truncated);
        const std::vector<std::uint8_t> prefix(blob.begin(), blob.begin() + 16);
        EXPECT_NE(error_of(prefix).find("truncated"), std::string::npos)
            << name << ": " << error_of(prefix);
    }
}

}  // namespace
}  // namespace caustics::table
