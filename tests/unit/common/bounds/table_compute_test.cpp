// SPDX-License-Identifier: Apache-2.0
// Whole-scene tables (compute_tables): header, per-cell order, coverage of sampled paths
// through Table::find, and independence of the thread count.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "common/bounds/bound_params.h"
#include "common/bounds/table_compute.h"
#include "common/scene/scene.h"
#include "tests/support/forward_oracle.h"
#include "tests/support/path_sampler.h"
#include "tests/support/test_scene.h"

namespace caustics::bounds {
namespace {

namespace ct = caustics::testing;
using scene::Chain;

// plane_low.obj (a sheet facing +z) as a mirror, a small glass ball80 between the light
// and the wall receiver z = 3 (normal +z). Cheap parameters: res 64, min_box 1e-2.
constexpr const char* k_scene = R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.3, -0.5, 1.5], "intensity": [10, 10, 10]}],
  "materials": {
    "mirror": {"type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3]},
    "glass": {"type": "dielectric", "ior": 1.5},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "plane_low.obj", "material": "mirror"},
    {"mesh": "ball80.obj", "material": "glass",
     "transform": {"scale": 0.3, "translate": [0.3, -0.5, 2.2]}},
    {"quad": {"origin": [-6, -6, 3], "edge_u": [12, 0, 0], "edge_v": [0, 12, 0]},
     "material": "wall", "receiver": true}
  ],
  "caustics": {"effects": ["R", "T"], "grid_resolution": 64, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";

scene::Scene load() {
    return caustics::testing::parse_test_scene(k_scene, "bounds_test.json");
}

TEST(TableCompute, WholeSceneTablesCoverSampledPaths) {
    const scene::Scene sc = load();
    ComputeOptions opt;
    opt.threads = 2;
    opt.progress = false;
    auto res2 = compute_tables(sc, opt);
    ASSERT_TRUE(res2.has_value());
    opt.threads = 1;
    auto res1 = compute_tables(sc, opt);
    ASSERT_TRUE(res1.has_value());
    ASSERT_EQ(res2->tables.size(), 2u);
    ASSERT_EQ(res1->tables.size(), 2u);

    const Chain chains[2] = {Chain::R, Chain::T};
    const int objects[2] = {0, 1};
    for (int t = 0; t < 2; ++t) {
        const table::Table& tab = res2->tables[static_cast<std::size_t>(t)];
        const table::TableHeader& h = tab.header();
        EXPECT_EQ(h.chain, chains[t]);
        EXPECT_EQ(h.light, 0u);
        EXPECT_EQ(h.receiver, 0u);
        EXPECT_EQ(h.res, 64u);
        const auto& mesh = sc.mesh_of(static_cast<std::size_t>(objects[t]));
        ASSERT_EQ(h.tuples.objects().size(), 1u);
        EXPECT_EQ(h.tuples.objects()[0].object, static_cast<std::uint32_t>(objects[t]));
        EXPECT_EQ(h.tuples.size(), mesh.triangle_count());
        EXPECT_GT(tab.entry_count(), 0u);

        // Sorted by bound descending (ties by tuple ascending) within every cell.
        for (std::uint32_t j = 0; j < h.res; ++j)
            for (std::uint32_t i = 0; i < h.res; ++i) {
                const table::CellView c = tab.cell(i, j);
                for (std::size_t k = 1; k < c.size(); ++k) {
                    const auto a = c[k - 1], b = c[k];
                    EXPECT_TRUE(a.bound > b.bound || (a.bound == b.bound && a.tuple < b.tuple))
                        << "cell (" << i << "," << j << ") entries " << k - 1 << ", " << k;
                }
                for (float b : c.bounds())
                    EXPECT_TRUE(b >= 0.0f && !std::isnan(b));
            }

        // Threads 1 vs 2: identical tables.
        const table::Table& one = res1->tables[static_cast<std::size_t>(t)];
        EXPECT_EQ(one.header(), h);
        EXPECT_TRUE(std::equal(one.cell_offsets().begin(), one.cell_offsets().end(),
                               tab.cell_offsets().begin(), tab.cell_offsets().end()));
        EXPECT_TRUE(std::equal(one.tuples().begin(), one.tuples().end(),
                               tab.tuples().begin(), tab.tuples().end()));
        EXPECT_TRUE(std::equal(one.bounds().begin(), one.bounds().end(),
                               tab.bounds().begin(), tab.bounds().end()));

        // Sampled paths: their (cell, tuple) entry exists with bound >= E.
        ct::OracleSetup setup;
        setup.light = sc.lights[0].position;
        setup.receiver = sc.receivers[0].quad;
        setup.res = static_cast<int>(h.res);
        setup.event =
            chains[t] == Chain::R ? ct::SpecularEvent::reflection : ct::SpecularEvent::refraction;
        setup.ior = sc.material_of(static_cast<std::size_t>(objects[t])).ior;
        ct::SampleStats ss;
        const auto samples = ct::sample_paths(ct::triangle_refs(mesh, objects[t]), setup,
                                              50000, 500 + static_cast<std::uint64_t>(t), {},
                                              &ss);
        std::size_t violations = 0, checked = 0, on_unbounded = 0;
        for (const auto& s : samples) {
            const std::uint32_t tuple = h.tuples.encode(static_cast<std::uint32_t>(s.object),
                                                        static_cast<std::uint32_t>(s.triangle));
            const auto e = tab.find(static_cast<std::uint32_t>(s.cell.i),
                                    static_cast<std::uint32_t>(s.cell.j), tuple);
            bool bad = !e.has_value();
            if (e && s.irradiance.reliable) {
                ++checked;
                on_unbounded += e->bound >= static_cast<float>(k_unbounded) ||
                                std::isinf(e->bound);
                bad = s.irradiance.value - s.irradiance.error > e->bound;
            }
            if (bad && violations++ < 10)
                ADD_FAILURE() << scene::chain_name(chains[t]) << ": triangle " << s.triangle
                              << " (u,v)=(" << s.u << "," << s.v << ") (u2,v2)=(" << s.u2
                              << "," << s.v2 << ") cell (" << s.cell.i << "," << s.cell.j
                              << ") E=" << s.irradiance.value << " bound="
                              << (e ? std::to_string(e->bound) : std::string("MISSING"));
        }
        std::printf("[table] %s: entries %llu, max/cell %llu, samples %zu (unreliable %zu) "
                    "checked %zu on_unbounded %zu violations %zu, nodes %ld, %.2f s "
                    "(threads 2) vs %.2f s (threads 1)\n",
                    std::string(scene::chain_name(chains[t])).c_str(),
                    static_cast<unsigned long long>(tab.entry_count()),
                    static_cast<unsigned long long>(tab.max_entries_per_cell()),
                    ss.admissible, ss.unreliable, checked, on_unbounded, violations,
                    res2->reports[static_cast<std::size_t>(t)].stats.nodes,
                    res2->reports[static_cast<std::size_t>(t)].seconds,
                    res1->reports[static_cast<std::size_t>(t)].seconds);
        EXPECT_GT(ss.admissible, 1000u);
        EXPECT_EQ(violations, 0u);
    }
}


// Two point lights and two receivers: one table per (light, receiver), in light-major
// order, each covering the paths of its own light and receiver.
constexpr const char* k_two_by_two = R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.3, -0.5, 1.5], "intensity": [10, 10, 10]},
             {"type": "point", "position": [-0.4, 0.2, 2.0], "intensity": [5, 5, 5]}],
  "materials": {
    "mirror": {"type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3]},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "plane_low.obj", "material": "mirror"},
    {"quad": {"origin": [-6, -6, 3], "edge_u": [12, 0, 0], "edge_v": [0, 12, 0]},
     "material": "wall", "receiver": true},
    {"quad": {"origin": [-3, -3, 5], "edge_u": [6, 0, 0], "edge_v": [0, 6, 0]},
     "material": "wall", "receiver": true}
  ],
  "caustics": {"grid_resolution": 32, "alpha": 4.0, "sigma": 1e-3, "min_box": 1e-2}
})";

TEST(TableCompute, EveryLightAndReceiverGetsItsOwnTable) {
    auto sc = scene::parse_scene(k_two_by_two, CAUSTICS_TEST_MESHES, "two_by_two.json");
    ASSERT_TRUE(sc.has_value()) << sc.error().message;
    ComputeOptions opt;
    opt.progress = false;
    auto res = compute_tables(*sc, opt);
    ASSERT_TRUE(res.has_value());
    ASSERT_EQ(res->tables.size(), 4u);
    const auto& mesh = sc->mesh_of(0);
    for (std::size_t k = 0; k < 4; ++k) {
        const table::Table& tab = res->tables[k];
        const std::uint32_t light = static_cast<std::uint32_t>(k / 2);
        const std::uint32_t receiver = static_cast<std::uint32_t>(k % 2);
        EXPECT_EQ(tab.header().light, light);
        EXPECT_EQ(tab.header().receiver, receiver);
        ct::OracleSetup setup;
        setup.light = sc->lights[light].position;
        setup.receiver = sc->receivers[receiver].quad;
        setup.res = 32;
        ct::SampleStats ss;
        const auto samples =
            ct::sample_paths(ct::triangle_refs(mesh, 0), setup, 20000, 700 + k, {}, &ss);
        EXPECT_GT(ss.admissible, 500u) << "table " << k;
        std::size_t violations = 0;
        for (const auto& s : samples) {
            const auto e = tab.find(static_cast<std::uint32_t>(s.cell.i),
                                    static_cast<std::uint32_t>(s.cell.j),
                                    static_cast<std::uint32_t>(s.triangle));
            if (!e || (s.irradiance.reliable &&
                       s.irradiance.value - s.irradiance.error > e->bound))
                ++violations;
        }
        EXPECT_EQ(violations, 0u) << "light " << light << " receiver " << receiver;
    }
    // The keys differ: light and receiver are part of what is hashed.
    EXPECT_NE(res->tables[0].header().key, res->tables[1].header().key);
    EXPECT_NE(res->tables[0].header().key, res->tables[2].header().key);
}

}  // namespace
}  // namespace caustics::bounds
