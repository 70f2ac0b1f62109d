// SPDX-License-Identifier: Apache-2.0
// scene_requests against the bounder's own key and object list, mesh deduplication by
// content hash, the PrecomputeSpec wire form (the codec the server decodes with: round
// trip, every bound parameter in the message), and the default cache DB location.
#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include "client/net/embedded.h"
#include "client/net/table_spec.h"
#include "common/bounds/table_key.h"
#include "common/table/key_text.h"
#include "proto/codec/plan_codec.h"
#include "common/scene/mesh_hash.h"
#include "common/scene/scene.h"
#include "tests/support/test_scene.h"

namespace caustics::net {
namespace {

// Two mirrors sharing one mesh file (same transform: same content hash), a glass ball,
// two lights, two receivers: R and T tables for every (light, receiver).
constexpr const char* k_scene = R"({
  "format": "caustics-scene/1",
  "camera": {"eye": [0, 0, -4], "target": [0, 0, 0], "width": 32, "height": 32},
  "lights": [{"type": "point", "position": [0.3, -0.5, 1.5], "intensity": [10, 10, 10]},
             {"type": "point", "position": [-1, 2, 1], "intensity": [5, 5, 5]}],
  "materials": {
    "mirror": {"type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3]},
    "glass": {"type": "dielectric", "ior": 1.45},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "plane_low.obj", "material": "mirror"},
    {"mesh": "ball80.obj", "material": "glass", "two_sided": true,
     "transform": {"scale": 0.3, "translate": [0.3, -0.5, 2.2]}},
    {"mesh": "plane_low.obj", "material": "mirror"},
    {"quad": {"origin": [-6, -6, 3], "edge_u": [12, 0, 0], "edge_v": [0, 12, 0]},
     "material": "wall", "receiver": true},
    {"quad": {"origin": [-6, -6, -3], "edge_u": [0, 12, 0], "edge_v": [12, 0, 0]},
     "material": "wall", "receiver": true}
  ],
  "caustics": {"effects": ["R", "T"], "grid_resolution": 32, "alpha": 3.0, "sigma": 1e-3,
               "min_box": 1e-2, "tolerance": 0.25}
})";

// Replaces the first `from` in `text` by `to` (which must be there).
void replace(std::string& text, std::string_view from, std::string_view to) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
}

scene::Scene load(const char* text) {
    return caustics::testing::parse_test_scene(text, "net_test.json");
}

TEST(SceneRequests, KeysAndObjectsMatchTheBounder) {
    const scene::Scene sc = load(k_scene);
    const SceneRequests requests = scene_requests(sc);
    // R and T, 2 lights x 2 receivers each.
    ASSERT_EQ(requests.tables.size(), 8u);
    const bounds::BoundParams params = bounds::bound_params_of(sc);
    std::size_t k = 0;
    for (scene::Chain chain : {scene::Chain::R, scene::Chain::T})
        for (int l = 0; l < 2; ++l)
            for (int r = 0; r < 2; ++r, ++k) {
                const bounds::TablePlan& t = requests.tables[k];
                const bounds::TableSpec spec{chain, l, r};
                EXPECT_EQ(t.chain, chain);
                EXPECT_EQ(t.light_index, static_cast<std::uint32_t>(l));
                EXPECT_EQ(t.receiver.index, static_cast<std::uint32_t>(r));
                EXPECT_EQ(t.key, bounds::table_key(sc, spec, params));
                EXPECT_EQ(t.key, bounds::table_key(t));
                EXPECT_EQ(t.grid_resolution, 32);
                EXPECT_EQ(t.params.alpha, 3.0);
                EXPECT_EQ(t.params.tolerance, 0.25);
                EXPECT_EQ(t.light_position, sc.lights[static_cast<std::size_t>(l)].position);
                EXPECT_EQ(t.receiver.quad.edge_u,
                          sc.receivers[static_cast<std::size_t>(r)].quad.edge_u);
                const std::vector<int> objects = bounds::specular_objects_for(sc, chain);
                ASSERT_EQ(t.objects.size(), objects.size());
                for (std::size_t o = 0; o < objects.size(); ++o) {
                    const auto id = static_cast<std::size_t>(objects[o]);
                    EXPECT_EQ(t.objects[o].object_id, static_cast<std::uint32_t>(objects[o]));
                    EXPECT_EQ(t.objects[o].mesh_hash, scene::hash_mesh(sc.mesh_of(id)));
                    EXPECT_EQ(t.objects[o].triangle_count, sc.mesh_of(id).triangle_count());
                    const MeshToSend& sent =
                        requests.meshes[requests.mesh_index(t.objects[o].mesh_hash)];
                    EXPECT_EQ(sent.hash, t.objects[o].mesh_hash);
                    EXPECT_EQ(scene::hash_mesh(*sent.mesh), t.objects[o].mesh_hash);
                }
            }
    // Keys differ between tables (lights, receivers and chains all enter the key).
    for (std::size_t a = 0; a < requests.tables.size(); ++a)
        for (std::size_t b = a + 1; b < requests.tables.size(); ++b)
            EXPECT_NE(requests.tables[a].key, requests.tables[b].key) << a << " " << b;
    // Objects 0 and 2 share one mesh: two distinct meshes to send.
    ASSERT_EQ(requests.meshes.size(), 2u);
    EXPECT_EQ(requests.tables[0].objects[0].mesh_hash, requests.tables[0].objects[1].mesh_hash);
    EXPECT_EQ(requests.meshes[0].canonical_bytes,
              scene::canonical_mesh_bytes(sc.mesh_of(0)).size());
    EXPECT_EQ(requests.meshes[0].mesh, &sc.mesh_of(0));
}

TEST(SceneRequests, CameraAndRenderSettingsDoNotChangeKeys) {
    const scene::Scene a = load(k_scene);
    std::string other = k_scene;
    replace(other, "\"eye\": [0, 0, -4]", "\"eye\": [1, 2, -5]");
    replace(other, "\"width\": 32", "\"width\": 64");
    other.insert(other.rfind('}'), R"(, "render": {"spp": 64, "gamma": 10, "seed": 7})");
    const scene::Scene b = load(other.c_str());
    ASSERT_NE(a.camera.eye, b.camera.eye);
    const SceneRequests ra = scene_requests(a), rb = scene_requests(b);
    ASSERT_EQ(ra.tables.size(), rb.tables.size());
    for (std::size_t k = 0; k < ra.tables.size(); ++k)
        EXPECT_EQ(ra.tables[k].key, rb.tables[k].key);
}

TEST(SceneRequests, NoSpecularObjectMeansNoTable) {
    std::string text = k_scene;
    // Every specular material becomes diffuse.
    replace(text, R"("type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3])",
            R"("type": "diffuse", "albedo": [0.5, 0.5, 0.5])");
    replace(text, R"("type": "dielectric", "ior": 1.45)",
            R"("type": "diffuse", "albedo": [0.5, 0.5, 0.5])");
    replace(text, R"("effects": ["R", "T"])", R"("effects": "auto")");
    const scene::Scene sc = load(text.c_str());
    const SceneRequests requests = scene_requests(sc);
    EXPECT_TRUE(requests.tables.empty());
    EXPECT_TRUE(requests.meshes.empty());
}

TEST(ProtoConvert, PrecomputeSpecCarriesEveryField) {
    const scene::Scene sc = load(k_scene);
    const SceneRequests requests = scene_requests(sc);
    const bounds::TablePlan& t = requests.tables[7];  // T, light 1, receiver 1
    v1::PrecomputeSpec spec;
    codec::plan_to_proto(t, &spec);
    EXPECT_EQ(spec.chain(), v1::CHAIN_T);
    EXPECT_EQ(spec.light_index(), 1u);
    EXPECT_EQ(spec.light_position().x(), -1.0);
    EXPECT_EQ(spec.light_position().y(), 2.0);
    EXPECT_EQ(spec.receiver().receiver_index(), 1u);
    EXPECT_EQ(spec.receiver().origin().z(), -3.0);
    EXPECT_EQ(spec.receiver().edge_u().y(), 12.0);
    ASSERT_EQ(spec.objects_size(), 1);
    EXPECT_EQ(spec.objects(0).object_id(), 1u);
    EXPECT_TRUE(spec.objects(0).two_sided());
    EXPECT_EQ(spec.objects(0).material().dielectric().ior(), 1.45);
    EXPECT_EQ(codec::mesh_hash_from_bytes(spec.objects(0).mesh_hash(), "h").value(),
              t.objects[0].mesh_hash);
    EXPECT_EQ(spec.grid_resolution(), 32u);
    EXPECT_EQ(spec.params().alpha(), 3.0);
    EXPECT_EQ(spec.params().sigma(), 1e-3);
    EXPECT_EQ(spec.params().min_box(), 1e-2);
    EXPECT_EQ(spec.params().tolerance(), 0.25);
    EXPECT_EQ(spec.params().sign_split_min_area(), t.params.sign_split_min_area);
    EXPECT_EQ(spec.params().min_irradiance_floor(), t.params.min_irradiance_floor);
    EXPECT_EQ(spec.params().max_nodes_per_triangle(), t.params.max_nodes_per_triangle);

    v1::PrecomputeSpec r;
    codec::plan_to_proto(requests.tables[0], &r);
    EXPECT_EQ(r.chain(), v1::CHAIN_R);
    ASSERT_EQ(r.objects_size(), 2);
    EXPECT_EQ(r.objects(1).object_id(), 2u);
    EXPECT_EQ(r.objects(0).material().conductor().k().x(), 3.0);
    EXPECT_EQ(r.objects(0).material().conductor().eta().z(), 0.2);
}

// The server decodes what the worker encodes into the same plan and key (the wire form,
// then the server's decoding, of every table of the scene).
TEST(ProtoConvert, PlanRoundTripsThroughTheWire) {
    const scene::Scene sc = load(k_scene);
    const SceneRequests requests = scene_requests(sc);
    for (const bounds::TablePlan& t : requests.tables) {
        v1::PrecomputeSpec spec;
        codec::plan_to_proto(t, &spec);
        std::string wire;
        ASSERT_TRUE(spec.SerializeToString(&wire));
        v1::PrecomputeSpec received;
        ASSERT_TRUE(received.ParseFromString(wire));
        auto decoded = codec::plan_from_proto(received);
        ASSERT_TRUE(decoded.has_value()) << decoded.error().message;
        ASSERT_TRUE(bounds::validate_plan(*decoded).has_value());
        EXPECT_EQ(bounds::describe_table_key(*decoded), bounds::describe_table_key(t));
        EXPECT_EQ(bounds::table_key(*decoded), t.key);
    }
}

// Two-bounce chains (issue 12) are planned but not computed yet: a worker sends no request
// for them (they are listed as skipped), and their plans survive the wire form unchanged
// (chain, objects of both kinds, key), so the server can decode one and refuse it with
// bounds::check_computable's reason.
TEST(ProtoConvert, TwoBouncePlansAreNotSentButRoundTripTheWire) {
    std::string text = k_scene;
    replace(text, R"("effects": ["R", "T"])", R"("effects": ["R", "T", "RR", "RT", "TT"])");
    const scene::Scene sc = load(text.c_str());
    const SceneRequests requests = scene_requests(sc);
    for (const bounds::TablePlan& t : requests.tables)
        EXPECT_FALSE(table::is_two_bounce(t.chain)) << scene::chain_name(t.chain);
    EXPECT_EQ(requests.tables.size(), 8u);  // R, T x 2 lights x 2 receivers
    ASSERT_EQ(requests.skipped.size(), 3u);
    EXPECT_EQ(requests.skipped[0].rfind("RR: two-bounce tables are not computed yet", 0), 0u);
    const bounds::ScenePlan plan = bounds::plan_tables(sc);
    ASSERT_EQ(plan.two_bounce.size(), 12u);  // RR, RT, TT x 2 x 2
    for (const bounds::TablePlan& t : plan.two_bounce) {
        v1::PrecomputeSpec spec;
        codec::plan_to_proto(t, &spec);
        std::string wire;
        ASSERT_TRUE(spec.SerializeToString(&wire));
        v1::PrecomputeSpec received;
        ASSERT_TRUE(received.ParseFromString(wire));
        auto decoded = codec::plan_from_proto(received);
        ASSERT_TRUE(decoded.has_value()) << decoded.error().message;
        EXPECT_EQ(decoded->chain, t.chain);
        EXPECT_EQ(decoded->objects.size(), t.chain == scene::Chain::RT   ? 3u
                                           : t.chain == scene::Chain::RR ? 2u
                                                                         : 1u);
        ASSERT_TRUE(bounds::validate_plan(*decoded).has_value());
        EXPECT_EQ(bounds::table_key(*decoded), t.key);
        const auto refused = bounds::check_computable(*decoded);
        ASSERT_FALSE(refused.has_value());
        EXPECT_NE(refused.error().message.find("not computed yet"), std::string::npos);
    }
}

// Every parameter of bounds::for_each_bound_param is a field of caustics.v1.BoundingParams
// with its type, and the message has no other field: the codec needs no edit for a new
// parameter, only the message does.
TEST(ProtoConvert, BoundingParamsMessageMatchesTheParameterList) {
    EXPECT_EQ(codec::params_proto_mismatches(), std::vector<std::string>{});
    bounds::BoundParams p;
    p.alpha = 3.25;
    p.sigma = 2e-5;
    p.min_box = 0.125;
    p.tolerance = 0.75;
    p.sign_split_min_area = 3e-6;
    p.min_irradiance_floor = 1e-9;
    p.max_nodes_per_triangle = 12345;
    v1::BoundingParams message;
    codec::params_to_proto(p, &message);
    EXPECT_EQ(message.alpha(), 3.25);
    EXPECT_EQ(message.min_irradiance_floor(), 1e-9);
    EXPECT_EQ(message.max_nodes_per_triangle(), 12345);
    const bounds::BoundParams back = codec::params_from_proto(message);
    bounds::for_each_bound_param(back, [&](const bounds::BoundParamInfo& info, const auto& v) {
        bounds::for_each_bound_param(p, [&](const bounds::BoundParamInfo& other, const auto& w) {
            if (std::string_view(info.name) == other.name) {
                EXPECT_EQ(static_cast<double>(v), static_cast<double>(w)) << info.name;
            }
        });
    });
}

TEST(ProtoConvert, KeyAndHashBytesRoundTrip) {
    table::TableKey key{};
    for (std::size_t k = 0; k < key.size(); ++k)
        key[k] = static_cast<std::uint8_t>(251 - 13 * k);
    EXPECT_EQ(codec::key_from_bytes(codec::key_bytes(key), "k").value(), key);
    EXPECT_FALSE(codec::key_from_bytes(std::string(15, 'x'), "k").has_value());
    EXPECT_FALSE(codec::key_from_bytes(std::string(17, 'x'), "k").has_value());
    EXPECT_EQ(table::key_to_hex(key).size(), 32u);
    EXPECT_EQ(table::key_to_hex(key).substr(0, 4), "fbee");
    EXPECT_EQ(table::short_key(key), table::key_to_hex(key).substr(0, 12));
    EXPECT_EQ(table::key_from_hex(table::key_to_hex(key)), key);
    scene::MeshHash hash;
    hash.bytes = key;
    EXPECT_EQ(codec::mesh_hash_from_bytes(codec::mesh_hash_bytes(hash), "h").value(), hash);
    EXPECT_FALSE(codec::mesh_hash_from_bytes("", "h").has_value());
}

// Restores an environment variable at scope exit.
class EnvGuard {
  public:
    explicit EnvGuard(const char* name) : m_name(name) {
        if (const char* v = std::getenv(name))
            m_old = v;
    }
    ~EnvGuard() {
        if (m_old)
            setenv(m_name, m_old->c_str(), 1);
        else
            unsetenv(m_name);
    }

  private:
    const char* m_name;
    std::optional<std::string> m_old;
};

TEST(DefaultCacheDb, FollowsXdgThenHome) {
    EnvGuard xdg("XDG_CACHE_HOME"), home("HOME");
    setenv("XDG_CACHE_HOME", "/tmp/xdg-cache", 1);
    setenv("HOME", "/home/someone", 1);
    EXPECT_EQ(default_cache_db().value(), "/tmp/xdg-cache/caustics/cache.db");
    setenv("XDG_CACHE_HOME", "relative/dir", 1);  // ignored (XDG: must be absolute)
    EXPECT_EQ(default_cache_db().value(), "/home/someone/.cache/caustics/cache.db");
    unsetenv("XDG_CACHE_HOME");
    EXPECT_EQ(default_cache_db().value(), "/home/someone/.cache/caustics/cache.db");
    unsetenv("HOME");
    const auto none = default_cache_db();
    ASSERT_FALSE(none.has_value());
    EXPECT_NE(none.error().message.find("--cache-db"), std::string::npos);
}

}  // namespace
}  // namespace caustics::net
