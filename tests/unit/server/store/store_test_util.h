// SPDX-License-Identifier: Apache-2.0
// Helpers for the store tests: a temp dir, seeded random tables and meshes, a settable
// clock, and raw SQLite access to damage a file the way a disk or a bug would.
#pragma once

#include <sqlite3.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/scene/mesh_hash.h"
#include "common/table/table_builder.h"
#include "common/table/table_io.h"
#include "server/store/sqlite_store.h"

namespace caustics::store::testing {

// A fresh directory under $TMPDIR (or /tmp), removed with its contents at destruction.
class TempDir {
  public:
    TempDir() {
        const char* base = std::getenv("TMPDIR");
        std::string pattern = std::string(base && *base ? base : "/tmp") + "/store_test.XXXXXX";
        std::vector<char> buffer(pattern.begin(), pattern.end());
        buffer.push_back('\0');
        const char* made = ::mkdtemp(buffer.data());
        if (!made)
            std::abort();
        m_path = made;
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(m_path, ec);
    }
    const std::filesystem::path& path() const { return m_path; }
    std::filesystem::path operator/(const std::string& name) const { return m_path / name; }

  private:
    std::filesystem::path m_path;
};

// A clock the test sets; shared with the store through OpenOptions::clock.
struct FakeClock {
    std::shared_ptr<std::atomic<std::int64_t>> now =
        std::make_shared<std::atomic<std::int64_t>>(1'700'000'000);
    std::function<std::int64_t()> function() const {
        auto shared = now;
        return [shared] { return shared->load(); };
    }
    void advance(std::int64_t seconds) { *now += seconds; }
};

// A random table of `chain` with its key derived from `seed` (so equal seeds give
// bit-identical tables) and up to `max_contributions` contributions.
inline table::Table random_table(std::uint64_t seed, table::Chain chain,
                                 std::uint64_t max_contributions, std::uint32_t res = 0) {
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 17);
    table::TableHeader header;
    header.chain = chain;
    header.light = static_cast<std::uint32_t>(rng() % 4);
    header.receiver = static_cast<std::uint32_t>(rng() % 3);
    header.res = res ? res : 1 + static_cast<std::uint32_t>(rng() % 24);
    header.tuples = table::TupleSpace({{0, 1 + static_cast<std::uint32_t>(rng() % 200)},
                                       {3, 1 + static_cast<std::uint32_t>(rng() % 50)}});
    header.parameters = "seed=" + std::to_string(seed) + "\nalpha=2\n";
    for (std::uint8_t& b : header.key)
        b = static_cast<std::uint8_t>(rng());
    table::TableBuilder builder(header);
    const std::uint32_t n = header.tuples.size();
    const std::uint64_t count = rng() % (max_contributions + 1);
    for (std::uint64_t k = 0; k < count; ++k) {
        const auto i = static_cast<std::uint32_t>(rng() % header.res);
        const auto j = static_cast<std::uint32_t>(rng() % header.res);
        const auto t = static_cast<std::uint32_t>(rng() % n);
        const double bound = rng() % 50 == 0 ? std::numeric_limits<double>::infinity()
                                             : std::ldexp(static_cast<double>(rng() >> 11), -45);
        if (table::is_two_bounce(chain))
            builder.add(i, j, t, static_cast<std::uint32_t>(rng() % n), bound);
        else
            builder.add(i, j, t, bound);
    }
    return builder.finalize(1);
}

// Canonical bytes of a random mesh with `triangles` triangles, and their hash.
struct RandomMesh {
    std::vector<std::uint8_t> bytes;
    MeshHash hash;
};

inline RandomMesh random_mesh(std::uint64_t seed, std::size_t triangles) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    geometry::Mesh mesh;
    mesh.name = "random" + std::to_string(seed);
    for (std::size_t t = 0; t < triangles; ++t) {
        const auto base = static_cast<std::uint32_t>(mesh.positions.size());
        for (int k = 0; k < 3; ++k)
            mesh.positions.push_back(Vec3(u(rng), u(rng), u(rng)));
        mesh.triangles.push_back({base, base + 1, base + 2});
        mesh.corner_normals.push_back({Vec3(0, 1, 0), Vec3(0, 1, 0), Vec3(0, 1, 0)});
        mesh.degenerate.push_back(0);
    }
    return RandomMesh{scene::canonical_mesh_bytes(mesh), scene::hash_mesh(mesh)};
}

// Returns true when the two tables are bit-identical (header, offsets, ids, bound bits).
inline bool identical(const table::Table& a, const table::Table& b) {
    return table::serialize(a) == table::serialize(b);
}

// Opens a writable store at `path` (fails the test on error).
inline std::unique_ptr<SqliteStore> open_store(const std::filesystem::path& path,
                                               const FakeClock* clock = nullptr,
                                               bool read_only = false) {
    OpenOptions options;
    options.read_only = read_only;
    if (clock)
        options.clock = clock->function();
    auto store = SqliteStore::open(path, options);
    EXPECT_TRUE(store.has_value()) << (store ? "" : store.error().message);
    return store ? std::move(*store) : nullptr;
}

// Stores `table` with the given mesh hashes; returns the payload it stored.
inline std::vector<std::uint8_t> put(Store& store, const table::Table& table,
                                     std::vector<MeshHash> meshes = {}) {
    std::vector<std::uint8_t> payload = table::serialize(table);
    auto done = store.put_table(make_table_record(table, std::move(meshes), "test", 1.5),
                                payload);
    EXPECT_TRUE(done.has_value()) << (done ? "" : done.error().message);
    return payload;
}

// Runs one SQL statement on the file with a raw connection (bypassing the store), e.g.
// to damage a blob. Returns the sqlite result code.
inline int raw_exec(const std::filesystem::path& path, const std::string& sql) {
    sqlite3* db = nullptr;
    int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr);
    if (rc == SQLITE_OK) {
        sqlite3_busy_timeout(db, 10'000);
        rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr);
    }
    sqlite3_close_v2(db);
    return rc;
}

// Returns the file's bytes (to check that a refused open changed nothing).
inline std::vector<char> file_bytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

// X'..' SQL literal of a key.
inline std::string sql_blob(const TableKey& key) { return "X'" + key_to_hex(key) + "'"; }

} // namespace caustics::store::testing
