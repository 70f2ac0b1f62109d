// SPDX-License-Identifier: Apache-2.0
// Tests for the solve record file (caustics-render --record-solves, caustics-solve-bench):
// bit-exact round trip, foreign / truncated / bad-event files refused.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <unistd.h>

#include "common/solve/solve_record.h"

namespace caustics::solve {
namespace {

namespace fs = std::filesystem;

fs::path temp_file(const char* name) {
    return fs::temp_directory_path() /
           (std::string("caustics-solve-record-") + std::to_string(::getpid()) + "-" + name);
}

SolveRecordFile random_file(std::size_t count) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> d(-10.0, 10.0);
    auto v = [&] { return Vec3(d(rng), d(rng), d(rng)); };
    SolveRecordFile f;
    f.lookups = 12345;
    for (std::size_t i = 0; i < count; ++i) {
        SolveRecord r;
        r.tri = {v(), v(), v(), v(), v(), v()};
        r.light = v();
        r.x2 = v();
        r.receiver_normal = v();
        r.ior = 1.0 + 0.01 * static_cast<double>(i);
        r.event = i % 3 == 0 ? Event::refraction : Event::reflection;
        f.records.push_back(r);
    }
    return f;
}

bool same(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(SolveRecord, RoundTripIsBitExact) {
    const fs::path path = temp_file("roundtrip");
    const SolveRecordFile f = random_file(50);
    ASSERT_TRUE(write_solve_records(path, f));
    auto back = read_solve_records(path);
    fs::remove(path);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->lookups, 12345u);
    ASSERT_EQ(back->records.size(), f.records.size());
    for (std::size_t i = 0; i < f.records.size(); ++i) {
        const SolveRecord& a = f.records[i];
        const SolveRecord& b = back->records[i];
        EXPECT_TRUE(same(a.tri.p0, b.tri.p0) && same(a.tri.e1, b.tri.e1) &&
                    same(a.tri.e2, b.tri.e2) && same(a.tri.n0, b.tri.n0) &&
                    same(a.tri.dn1, b.tri.dn1) && same(a.tri.dn2, b.tri.dn2))
            << i;
        EXPECT_TRUE(same(a.light, b.light) && same(a.x2, b.x2) &&
                    same(a.receiver_normal, b.receiver_normal))
            << i;
        EXPECT_EQ(a.ior, b.ior);
        EXPECT_EQ(a.event, b.event);
    }
}

TEST(SolveRecord, ForeignTruncatedAndBadFilesAreRefused) {
    const fs::path path = temp_file("bad");
    ASSERT_TRUE(write_solve_records(path, random_file(3)));
    const auto size = fs::file_size(path);
    fs::resize_file(path, size - 8);
    auto r = read_solve_records(path);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("truncated"), std::string::npos) << r.error().message;

    ASSERT_TRUE(write_solve_records(path, random_file(3)));
    {  // the last double of the last record is its event: 2 is neither R nor T
        std::fstream io(path, std::ios::in | std::ios::out | std::ios::binary);
        io.seekp(static_cast<std::streamoff>(size - sizeof(double)));
        const double two = 2.0;
        io.write(reinterpret_cast<const char*>(&two), sizeof two);
    }
    r = read_solve_records(path);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("event"), std::string::npos) << r.error().message;

    std::ofstream(path, std::ios::trunc) << "CSOLVE2\nsomething else entirely";
    r = read_solve_records(path);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::invalid_argument);
    fs::remove(path);
    r = read_solve_records(path);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::not_found);
}

}  // namespace
}  // namespace caustics::solve
