// SPDX-License-Identifier: Apache-2.0
// Tests for the table CSV export: golden text, -1 columns, inf, exact float round trip.
#include "common/table/table_csv.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "common/table/table_builder.h"

namespace caustics::table {
namespace {

constexpr double k_inf = std::numeric_limits<double>::infinity();

TEST(TableCsv, GoldenOneBounce) {
    TableHeader header;
    header.chain = Chain::R;
    header.light = 0;
    header.receiver = 1;
    header.res = 2;
    header.tuples = TupleSpace({{1, 2}, {4, 3}});
    TableBuilder builder(header);
    const TupleSpace& s = header.tuples;
    builder.add(1, 0, s.encode(4, 2), 0.5);
    builder.add(1, 0, s.encode(1, 0), k_inf);
    builder.add(0, 1, s.encode(1, 1), 0.1); // rounds up to 0.100000001490116...
    builder.add(1, 1, s.encode(4, 0), 3e38);
    builder.add(1, 1, s.encode(4, 0), 3e38);          // sum above FLT_MAX: inf
    builder.add(1, 1, s.encode(4, 1), 1.0 + 0x1p-30); // up: 1 + 2^-23
    std::ostringstream out;
    ASSERT_TRUE(write_csv(builder.finalize(1), out, true).has_value());
    EXPECT_EQ(out.str(),
              "chain,light,receiver,i,j,object,triangle,object2,triangle2,bound\n"
              "R,0,1,1,0,1,0,-1,-1,inf\n"
              "R,0,1,1,0,4,2,-1,-1,0.5\n"
              "R,0,1,0,1,1,1,-1,-1,0.100000001\n"
              "R,0,1,1,1,4,0,-1,-1,inf\n"
              "R,0,1,1,1,4,1,-1,-1,1.00000012\n");
}

TEST(TableCsv, GoldenTwoBounceSeveralTablesOneHeader) {
    TableHeader header;
    header.chain = Chain::RT;
    header.light = 2;
    header.receiver = 0;
    header.res = 1;
    header.tuples = TupleSpace({{0, 1}, {3, 2}});
    TableBuilder a(header);
    a.add(0, 0, 2, 0, 0.25);
    a.add(0, 0, 0, 1, 0.25);
    a.add(0, 0, 0, 1, 0.5);
    header.chain = Chain::T;
    header.light = 1;
    TableBuilder b(header);
    b.add(0, 0, 1, 7.0);
    Table ta = a.finalize(1), tb = b.finalize(1);
    std::ostringstream out;
    const Table* tables[] = {&ta, &tb};
    ASSERT_TRUE(write_csv(std::span<const Table* const>(tables), out).has_value());
    EXPECT_EQ(out.str(),
              "chain,light,receiver,i,j,object,triangle,object2,triangle2,bound\n"
              "RT,2,0,0,0,0,0,3,0,0.75\n"
              "RT,2,0,0,0,3,1,0,0,0.25\n"
              "T,1,0,0,0,3,0,-1,-1,7\n");
    std::ostringstream rows;
    ASSERT_TRUE(write_csv(tb, rows, false).has_value());
    EXPECT_EQ(rows.str(), "T,1,0,0,0,3,0,-1,-1,7\n");
}

TEST(TableCsv, BoundsRoundTripExactly) {
    for (std::uint64_t trial = 0; trial < 20; ++trial) {
        std::mt19937_64 rng(trial);
        TableHeader header;
        header.res = 3;
        header.tuples = TupleSpace({{0, 50}});
        TableBuilder builder(header);
        for (int k = 0; k < 200; ++k)
            builder.add(static_cast<std::uint32_t>(rng() % 3),
                        static_cast<std::uint32_t>(rng() % 3),
                        static_cast<std::uint32_t>(rng() % 50),
                        std::ldexp(static_cast<double>(rng() >> 11),
                                   static_cast<int>(rng() % 200) - 150));
        Table table = builder.finalize(1);
        std::ostringstream out;
        ASSERT_TRUE(write_csv(table, out, false).has_value());
        std::istringstream in(out.str());
        std::string line;
        std::size_t k = 0;
        // Rows follow cell index order then entry order, i.e. the stored order.
        while (std::getline(in, line)) {
            ASSERT_LT(k, table.bounds().size());
            const std::string bound = line.substr(line.rfind(',') + 1);
            ASSERT_EQ(std::strtof(bound.c_str(), nullptr), table.bounds()[k])
                << "trial " << trial << " line " << line;
            ++k;
        }
        EXPECT_EQ(k, table.entry_count());
    }
}

TEST(TableCsv, StreamFailureIsReported) {
    TableHeader header;
    TableBuilder builder(header);
    Table table = builder.finalize(1);
    std::ostringstream out;
    out.setstate(std::ios::badbit);
    Result<void> written = write_csv(table, out, true);
    ASSERT_FALSE(written.has_value());
    EXPECT_EQ(written.error().code, ErrorCode::io_error);
}

} // namespace
} // namespace caustics::table
