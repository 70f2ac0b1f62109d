// SPDX-License-Identifier: Apache-2.0
// The key the server derives from a PrecomputeSpec equals the key a worker derives from
// its full scene (bounds::table_key of the same TablePlan on both): for every shared
// mesh, with transforms, several lights, receivers and specular objects, through the
// proto and JSON forms. With the decoded meshes compute_table gives the same bytes as on
// the full scene. End to end, the worker's own client (net::CacheClient, which encodes
// with the worker's plan and codec) gets its own key back from a real server.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <sstream>

#include "client/net/cache_client.h"
#include "client/net/table_spec.h"
#include "common/bounds/table_compute.h"
#include "common/table/table_io.h"
#include "proto/codec/plan_codec.h"
#include "server/jobs/mesh_codec.h"
#include "server/jobs/plan_json.h"
#include "server/jobs/plan_meshes.h"
#include "tests/integration/server_harness.h"

namespace caustics::testing {
namespace {

using scene::Chain;

// Two conductors (ids 0 and 3, the second rotated) and a dielectric (id 1, scaled and
// moved) around two receivers (ids 2 and 4), two lights.
std::string multi_scene_json(const std::string& mesh_a, const std::string& mesh_b) {
    std::ostringstream s;
    s << R"({"format": "caustics-scene/1",
      "lights": [{"type": "point", "position": [0.3, -0.5, 1.5], "intensity": [10, 10, 10]},
                 {"type": "point", "position": [-1.25, 0.75, 2.5], "intensity": [1, 2, 3]}],
      "materials": {"gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442],
                             "k": [3.982, 2.385, 1.603]},
                    "glass": {"type": "dielectric", "ior": 1.5},
                    "wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
      "objects": [
        {"mesh": ")" << mesh_a << R"(", "material": "gold"},
        {"mesh": ")" << mesh_b << R"(", "material": "glass", "two_sided": true,
         "transform": {"scale": 0.3, "translate": [0.3, -0.5, 2.2]}},
        {"quad": {"origin": [-6, -6, 3], "edge_u": [12, 0, 0], "edge_v": [0, 12, 0]},
         "material": "wall", "receiver": true},
        {"mesh": ")" << mesh_b << R"(", "material": "gold",
         "transform": {"rotate_deg": {"axis": [0, 1, 1], "angle": 33}, "translate": [1, 2, -1]}},
        {"quad": {"origin": [-3, -3, -2], "edge_u": [6, 0, 0], "edge_v": [0, 7, 0.5]},
         "material": "wall", "receiver": true, "two_sided": true}],
      "caustics": {"effects": ["R", "T"], "grid_resolution": 24, "alpha": 3.5,
                   "sigma": 2e-4, "min_box": 0.03125, "tolerance": 0.25}})";
    return s.str();
}

// Returns the plan the server derives: worker plan -> proto -> wire -> plan -> job-row
// JSON -> plan (key recomputed), with the meshes decoded from their canonical bytes in
// `meshes_out` when given.
bounds::TablePlan server_plan(const scene::Scene& sc, const bounds::TableSpec& spec,
                              std::vector<geometry::Mesh>* meshes_out = nullptr) {
    const bounds::TablePlan worker = bounds::plan_table(sc, spec, bounds::bound_params_of(sc));
    v1::PrecomputeSpec proto;
    codec::plan_to_proto(worker, &proto);
    std::string wire;
    EXPECT_TRUE(proto.SerializeToString(&wire));
    v1::PrecomputeSpec received;
    EXPECT_TRUE(received.ParseFromString(wire));
    auto plan = codec::plan_from_proto(received);
    EXPECT_TRUE(plan.has_value()) << plan.error().message;
    // The job row's JSON form must describe the same plan.
    auto again = jobs::plan_from_json(jobs::plan_to_json(*plan));
    EXPECT_TRUE(again.has_value()) << again.error().message;
    std::vector<geometry::Mesh> meshes;
    for (const auto& o : again->objects) {
        auto m = jobs::decode_canonical_mesh(scene::canonical_mesh_bytes(sc.mesh_of(o.object_id)));
        EXPECT_TRUE(m.has_value()) << m.error().message;
        EXPECT_EQ(scene::hash_mesh(*m), o.mesh_hash);
        meshes.push_back(std::move(*m));
    }
    EXPECT_EQ(bounds::describe_table_key(*again), bounds::describe_table_key(worker));
    if (meshes_out)
        *meshes_out = std::move(meshes);
    return *again;
}

TEST(ServerKey, DecodedPlanGivesTheWorkersKeyForEverySharedMesh) {
    std::vector<std::string> meshes;
    for (const auto& e : std::filesystem::directory_iterator(CAUSTICS_TEST_MESHES))
        if (e.path().extension() == ".obj")
            meshes.push_back(e.path().filename().string());
    std::sort(meshes.begin(), meshes.end());
    ASSERT_GE(meshes.size(), 5u);
    int checked = 0;
    std::set<table::TableKey> distinct;
    for (std::size_t k = 0; k < meshes.size(); ++k) {
        const scene::Scene sc =
            load_scene_json(multi_scene_json(meshes[k], meshes[(k + 1) % meshes.size()]));
        for (Chain chain : {Chain::R, Chain::T})
            for (int l = 0; l < 2; ++l)
                for (int r = 0; r < 2; ++r) {
                    const bounds::TableSpec spec{chain, l, r};
                    const table::TableKey worker =
                        bounds::table_key(sc, spec, bounds::bound_params_of(sc));
                    EXPECT_EQ(server_plan(sc, spec).key, worker)
                        << meshes[k] << " " << scene::chain_name(chain) << " light " << l
                        << " receiver " << r;
                    distinct.insert(worker);
                    ++checked;
                }
    }
    EXPECT_EQ(checked, static_cast<int>(meshes.size()) * 8);
    EXPECT_EQ(distinct.size(), static_cast<std::size_t>(checked));  // nothing collides
}

TEST(ServerKey, DecodedPlanAndMeshesComputeTheSameTable) {
    const scene::Scene sc = load_scene_json(multi_scene_json("plane_low.obj", "ball80.obj"));
    bounds::ComputeOptions options;
    options.progress = false;
    for (Chain chain : {Chain::R, Chain::T}) {
        const bounds::TableSpec spec{chain, 1, 1};
        std::vector<geometry::Mesh> meshes;
        const bounds::TablePlan plan = server_plan(sc, spec, &meshes);
        const auto params = bounds::bound_params_of(sc);
        const table::Table full = bounds::compute_table(sc, spec, params, options, nullptr);
        const table::Table server =
            bounds::compute_table(plan, jobs::mesh_pointers(meshes), options, nullptr);
        EXPECT_GT(full.entry_count(), 0u) << scene::chain_name(chain);
        EXPECT_EQ(table::serialize(server), table::serialize(full)) << scene::chain_name(chain);
    }
}

// The worker's client encodes every table of the scene (net::scene_requests, then
// CacheClient::request_precompute with the expected key); a real server on 127.0.0.1
// derives the same key (else it refuses the request, and the client checks the key it
// gets back).
TEST(ServerKey, WorkerClientRequestsGetTheWorkersKeys) {
    TempDir dir;
    InProcessServer server(dir.path() / "cache.db");
    const scene::Scene sc = load_scene_json(multi_scene_json("plane_low.obj", "ball80.obj"));
    const net::SceneRequests requests = net::scene_requests(sc);
    ASSERT_EQ(requests.tables.size(), 8u);
    auto client = net::CacheClient::connect("127.0.0.1:" + std::to_string(server.port()));
    for (const net::MeshToSend& m : requests.meshes)
        ASSERT_TRUE(client->upload_mesh(m.hash, *m.mesh).has_value());
    std::set<table::TableKey> keys;
    for (const bounds::TablePlan& plan : requests.tables) {
        auto ticket = client->request_precompute(plan);
        ASSERT_TRUE(ticket.has_value()) << ticket.error().message;
        EXPECT_EQ(ticket->key, plan.key);
        EXPECT_EQ(ticket->key, bounds::table_key(sc, bounds::spec_of(plan),
                                                 bounds::bound_params_of(sc)));
        keys.insert(ticket->key);
    }
    EXPECT_EQ(keys.size(), requests.tables.size());
}

TEST(ServerKey, DecodedMeshRoundTripsAndRejectsBadBytes) {
    const scene::Scene sc = load_scene_json(multi_scene_json("bunny200.obj", "slab.obj"));
    const std::vector<std::uint8_t> bytes = scene::canonical_mesh_bytes(sc.meshes[3]);
    auto mesh = jobs::decode_canonical_mesh(bytes);
    ASSERT_TRUE(mesh.has_value()) << mesh.error().message;
    EXPECT_EQ(scene::canonical_mesh_bytes(*mesh), bytes);
    EXPECT_EQ(mesh->stats.degenerate_triangles, sc.meshes[3].stats.degenerate_triangles);
    std::vector<std::uint8_t> bad = bytes;
    bad[0] = 'X';
    EXPECT_FALSE(jobs::decode_canonical_mesh(bad).has_value());
    bad = bytes;
    bad.pop_back();
    EXPECT_FALSE(jobs::decode_canonical_mesh(bad).has_value());
    bad = bytes;
    bad[16] ^= 1;  // the triangle count
    EXPECT_FALSE(jobs::decode_canonical_mesh(bad).has_value());
    EXPECT_FALSE(jobs::decode_canonical_mesh({}).has_value());
}

}  // namespace
}  // namespace caustics::testing
