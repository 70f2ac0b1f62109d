// SPDX-License-Identifier: Apache-2.0
// Two-bounce table plans (issue 12): RR, RT, TR, TT are planned over the union of the
// objects their vertices may use, keyed (IOR and vertex kind in the key), accepted by
// validate_plan, and planned as tables like R and T (compute_tables computes them:
// tests/unit/client/render/two_bounce_render_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "common/bounds/table_compute.h"
#include "common/bounds/table_key.h"
#include "common/bounds/table_plan.h"
#include "tests/support/test_scene.h"

namespace caustics::bounds {
namespace {

// A gold mirror (plane_low, facing +z at z = 0) and a glass ball above it: they see each
// other, so "auto" asks for R, T, RT, TR (mixed pair) and TT (closed ball).
constexpr const char* k_scene = R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.3, -0.5, 1.5], "intensity": [10, 10, 10]}],
  "materials": {
    "mirror": {"type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3]},
    "glass": {"type": "dielectric", "ior": 1.45},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "plane_low.obj", "material": "mirror"},
    {"mesh": "ball80.obj", "material": "glass",
     "transform": {"scale": 0.3, "translate": [0.3, -0.5, 0.6]}},
    {"quad": {"origin": [-6, -6, 3], "edge_u": [12, 0, 0], "edge_v": [0, 12, 0]},
     "material": "wall", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 8}
})";

scene::Scene load(const std::string& text) {
    return caustics::testing::parse_test_scene(text, "two_bounce_plan_test.json");
}

std::vector<std::uint32_t> object_ids(const TablePlan& p) {
    std::vector<std::uint32_t> out;
    for (const PlanObject& o : p.objects)
        out.push_back(o.object_id);
    return out;
}

const TablePlan& plan_of(const ScenePlan& plan, scene::Chain chain) {
    const auto it = std::find_if(plan.tables.begin(), plan.tables.end(),
                                 [&](const TablePlan& p) { return p.chain == chain; });
    if (it == plan.tables.end())
        throw std::runtime_error("no plan for " + std::string(scene::chain_name(chain)));
    return *it;
}

TEST(TwoBouncePlan, ChainsGetTheUnionOfTheirVertexObjects) {
    const scene::Scene sc = load(k_scene);
    ASSERT_EQ(sc.effects.chains,
              (std::vector<scene::Chain>{scene::Chain::R, scene::Chain::T, scene::Chain::RT,
                                         scene::Chain::TR, scene::Chain::TT}));
    const ScenePlan plan = plan_tables(sc);
    ASSERT_EQ(plan.tables.size(), 5u);  // in scene.effects order
    EXPECT_EQ(plan.tables[0].chain, scene::Chain::R);
    EXPECT_EQ(plan.tables[1].chain, scene::Chain::T);
    EXPECT_EQ(plan.tables[2].chain, scene::Chain::RT);
    EXPECT_EQ(plan.tables[4].chain, scene::Chain::TT);
    EXPECT_EQ(object_ids(plan_of(plan, scene::Chain::RT)), (std::vector<std::uint32_t>{0, 1}));
    EXPECT_EQ(object_ids(plan_of(plan, scene::Chain::TR)), (std::vector<std::uint32_t>{0, 1}));
    EXPECT_EQ(object_ids(plan_of(plan, scene::Chain::TT)), (std::vector<std::uint32_t>{1}));
    for (const TablePlan& p : plan.tables) {
        const auto ok = validate_plan(p);
        EXPECT_TRUE(ok.has_value()) << scene::chain_name(p.chain) << ": " << ok.error().message;
        EXPECT_EQ(p.key, table_key(p));
    }
    EXPECT_TRUE(plan.skipped.empty());
    // The tables' cell limit counts the two-bounce tables too.
    EXPECT_EQ(planned_table_count(sc), 5u);
    // Every key is distinct (the chain is in the key).
    std::vector<table::TableKey> keys;
    for (const TablePlan& p : plan.tables)
        keys.push_back(p.key);
    std::sort(keys.begin(), keys.end());
    EXPECT_EQ(std::adjacent_find(keys.begin(), keys.end()), keys.end());
}

TEST(TwoBouncePlan, KeyHoldsTheIorAndTheVertexKindOfEachObject) {
    const scene::Scene sc = load(k_scene);
    const ScenePlan plan = plan_tables(sc);
    const std::string rt = describe_table_key(plan_of(plan, scene::Chain::RT));
    EXPECT_NE(rt.find("chain=RT\n"), std::string::npos);
    EXPECT_NE(rt.find("object=0\nmesh=" + plan.tables[0].objects[0].mesh_hash.to_hex() +
                      "\nmaterial=conductor\n"),
              std::string::npos)
        << rt;
    EXPECT_NE(rt.find("material=dielectric\nior=1.45"), std::string::npos) << rt;
    EXPECT_NE(rt.find("receiver_two_sided=0\n"), std::string::npos) << rt;
    EXPECT_NE(rt.find("\npair_bounder=" + std::to_string(k_pair_bounder_version) + "\n"),
              std::string::npos)
        << rt;
    TablePlan two_sided = plan_of(plan, scene::Chain::RT);
    two_sided.receiver.two_sided = true;
    EXPECT_NE(table_key(two_sided), plan_of(plan, scene::Chain::RT).key);
    // The one-bounce key text has neither (unchanged by the two-bounce fields).
    EXPECT_EQ(describe_table_key(plan.tables[1]).find("material="), std::string::npos);
    EXPECT_EQ(describe_table_key(plan.tables[1]).find("two_sided"), std::string::npos);
    EXPECT_EQ(describe_table_key(plan.tables[1]).find("pair_bounder"), std::string::npos);
    // Another IOR is another TT (and RT) table.
    std::string text = k_scene;
    text.replace(text.find("1.45"), 4, "1.5");
    const ScenePlan other = plan_tables(load(text));
    EXPECT_NE(plan_of(other, scene::Chain::TT).key, plan_of(plan, scene::Chain::TT).key);
    EXPECT_NE(plan_of(other, scene::Chain::RT).key, plan_of(plan, scene::Chain::RT).key);
    // A conductor turned dielectric changes the mixed chain's key (same ids and meshes).
    TablePlan flipped = plan_of(plan, scene::Chain::RT);
    flipped.objects[0].material = flipped.objects[1].material;
    EXPECT_NE(table_key(flipped), plan_of(plan, scene::Chain::RT).key);
}

TEST(TwoBouncePlan, ValidatePlanChecksEachVertexKind) {
    const scene::Scene sc = load(k_scene);
    const ScenePlan plan = plan_tables(sc);
    // RR over a dielectric: no R vertex can lie there.
    TablePlan rr = plan_of(plan, scene::Chain::RT);
    rr.chain = scene::Chain::RR;
    auto bad = validate_plan(rr);
    ASSERT_FALSE(bad.has_value());
    EXPECT_NE(bad.error().message.find("objects[1].material: an RR table needs conductor"),
              std::string::npos)
        << bad.error().message;
    // TT over a conductor.
    TablePlan tt = plan_of(plan, scene::Chain::RT);
    tt.chain = scene::Chain::TT;
    bad = validate_plan(tt);
    ASSERT_FALSE(bad.has_value());
    EXPECT_NE(bad.error().message.find("objects[0].material: a TT table needs dielectric"),
              std::string::npos)
        << bad.error().message;
    // RT without its dielectric.
    TablePlan rt = plan_of(plan, scene::Chain::RT);
    rt.objects.pop_back();
    bad = validate_plan(rt);
    ASSERT_FALSE(bad.has_value());
    EXPECT_NE(bad.error().message.find("RT needs a dielectric object for its T vertex"),
              std::string::npos)
        << bad.error().message;
    // One-bounce rules unchanged.
    TablePlan r = plan.tables[0];
    r.chain = scene::Chain::T;
    bad = validate_plan(r);
    ASSERT_FALSE(bad.has_value());
    EXPECT_NE(bad.error().message.find("a T table needs dielectric objects"),
              std::string::npos);
}

TEST(TwoBouncePlan, MixedChainNeedsBothKinds) {
    // A glass ball alone: TT but no RT / TR even when listed explicitly (no conductor).
    std::string text = k_scene;
    const std::string effects = R"("effects": "auto")", mirror = R"("material": "mirror")";
    text.replace(text.find(effects), effects.size(), R"("effects": ["RT", "TT", "RR"])");
    text.replace(text.find(mirror), mirror.size(), R"("material": "wall")");
    const scene::Scene sc = load(text);
    EXPECT_EQ(table_chains(sc, nullptr), std::vector<scene::Chain>{scene::Chain::TT});
    EXPECT_EQ(specular_objects_for(sc, scene::Chain::RT), std::vector<int>{1});
    EXPECT_TRUE(specular_objects_for(sc, scene::Chain::RR).empty());
}

}  // namespace
}  // namespace caustics::bounds
