// SPDX-License-Identifier: Apache-2.0
// Two-bounce tables from compute_tables (pair_table_compute.h): a gold mirror above a
// water surface over a floor (RT: light -> mirror -> water -> floor). The entries are
// ordered pairs (tuple on the R object, tuple2 on the T object), the report's stage
// counts and pair statistics agree with each other, progress arrives in triangle units,
// the table does not depend on the thread count, and the CSV rows carry object2,
// triangle2 (CONTRACT.md "Two-bounce rows").
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "common/bounds/table_compute.h"
#include "common/table/table_csv.h"
#include "tests/support/test_scene.h"

namespace caustics::bounds {
namespace {

using scene::Chain;

// Gold quad y = 2 facing down (object 0), water quad y = 1 facing up (object 1), floor
// receiver y = 0 (object 2); the light between the mirror and the water.
constexpr const char* k_scene = R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.1, 1.5, 0.2], "intensity": [10, 10, 10]}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3]},
    "water": {"type": "dielectric", "ior": 1.33},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"quad": {"origin": [-1, 2, -1], "edge_u": [2, 0, 0], "edge_v": [0, 0, 2]},
     "material": "gold"},
    {"quad": {"origin": [-1, 1, 1], "edge_u": [2, 0, 0], "edge_v": [0, 0, -2]},
     "material": "water"},
    {"quad": {"origin": [-2, 0, 2], "edge_u": [4, 0, 0], "edge_v": [0, 0, -4]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": ["RT"], "grid_resolution": 8, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";

TEST(PairTable, EntriesArePairsOfTheChainsVertexKinds) {
    const scene::Scene sc = caustics::testing::parse_test_scene(k_scene, "pair_table.json");
    ComputeOptions options;
    options.threads = 2;
    options.progress = false;
    std::mutex m;
    std::vector<std::pair<std::size_t, std::size_t>> progress;
    options.on_progress = [&](std::size_t done, std::size_t total) {
        std::lock_guard<std::mutex> lock(m);
        progress.emplace_back(done, total);
    };
    auto two = compute_tables(sc, options);
    ASSERT_TRUE(two) << two.error().message;
    ASSERT_EQ(two->tables.size(), 1u);
    const table::Table& t = two->tables[0];
    const TableReport& r = two->reports[0];
    EXPECT_EQ(t.chain(), Chain::RT);
    ASSERT_TRUE(t.two_bounce());
    // The tuple space holds both objects (the union of the vertices' objects).
    ASSERT_EQ(t.header().tuples.objects().size(), 2u);
    EXPECT_EQ(t.header().tuples.objects()[0].object, 0u);
    EXPECT_EQ(t.header().tuples.objects()[1].object, 1u);
    ASSERT_GT(t.entry_count(), 0u);
    for (std::size_t e = 0; e < t.entry_count(); ++e) {
        EXPECT_EQ(t.header().tuples.decode(t.tuples()[e]).object, 0u) << "vertex 1: the R object";
        EXPECT_EQ(t.header().tuples.decode(t.tuples2()[e]).object, 1u) << "vertex 2: the T object";
        EXPECT_GT(t.bounds()[e], 0.0f);
    }
    // Report: stages never grow, the bounded pairs are the candidates.
    EXPECT_TRUE(r.two_bounce);
    const PairStageCounts& c = r.pair_stages;
    EXPECT_EQ(c.all, 4u);  // 2 triangles x 2 triangles
    const std::uint64_t stages[] = {c.all, c.distinct, c.facing, c.direction,
                                    c.sides, c.half_vector, c.domain};
    for (std::size_t k = 1; k < 7; ++k)
        EXPECT_LE(stages[k], stages[k - 1]) << "stage " << k;
    EXPECT_EQ(r.pairs, c.domain);
    EXPECT_EQ(static_cast<std::size_t>(r.pair_stats.pairs + r.pair_stats.skipped), r.pairs);
    EXPECT_EQ(r.triangles, 4u);
    EXPECT_GT(r.pair_stats.nodes, 0);
    // Progress in triangle units, ending at the triangle count.
    ASSERT_EQ(progress.size(), r.pairs);
    std::size_t most = 0;
    for (const auto& [done, total] : progress) {
        EXPECT_EQ(total, 4u);
        EXPECT_LE(done, total);
        most = std::max(most, done);
    }
    EXPECT_EQ(most, 4u);

    // One thread: the same table.
    options.threads = 1;
    options.on_progress = nullptr;
    auto one = compute_tables(sc, options);
    ASSERT_TRUE(one);
    const table::Table& u = one->tables.at(0);
    EXPECT_TRUE(std::equal(t.tuples().begin(), t.tuples().end(), u.tuples().begin(),
                           u.tuples().end()));
    EXPECT_TRUE(std::equal(t.tuples2().begin(), t.tuples2().end(), u.tuples2().begin(),
                           u.tuples2().end()));
    EXPECT_TRUE(std::equal(t.bounds().begin(), t.bounds().end(), u.bounds().begin(),
                           u.bounds().end()));

    // CSV: one row per entry, object2/triangle2 the second tuple.
    std::ostringstream csv;
    ASSERT_TRUE(table::write_csv(t, csv, true));
    std::istringstream in(csv.str());
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, table::k_csv_header);
    std::size_t rows = 0;
    while (std::getline(in, line)) {
        std::vector<std::string> f;
        std::stringstream ss(line);
        for (std::string x; std::getline(ss, x, ',');)
            f.push_back(x);
        ASSERT_EQ(f.size(), 10u) << line;
        EXPECT_EQ(f[0], "RT");
        EXPECT_EQ(f[5], "0") << line;  // object (vertex 1)
        EXPECT_EQ(f[7], "1") << line;  // object2 (vertex 2)
        const int tri2 = std::stoi(f[8]);
        EXPECT_TRUE(tri2 == 0 || tri2 == 1) << line;
        ++rows;
    }
    EXPECT_EQ(rows, t.entry_count());
}

}  // namespace
}  // namespace caustics::bounds
