// SPDX-License-Identifier: Apache-2.0
// The key the server derives from a PrecomputeSpec equals the key a worker derives from
// its full scene (bounds::table_key on both): for every shared mesh, with transforms,
// several lights, receivers and specular objects, through the proto and JSON forms. On
// the rebuilt scene compute_table gives the same bytes as on the full one.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "common/bounds/table_compute.h"
#include "common/table/table_io.h"
#include "server/jobs/mesh_codec.h"
#include "server/service/convert.h"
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

// Returns the key the server derives: slice -> proto -> slice -> canonical mesh bytes ->
// decoded meshes -> rebuilt scene -> bounds::table_key.
table::TableKey server_key(const scene::Scene& sc, const bounds::TableSpec& spec,
                           scene::Scene* rebuilt_out = nullptr) {
    v1::PrecomputeSpec proto;
    service::slice_to_proto(jobs::slice_of_scene(sc, spec, bounds::bound_params_of(sc)), &proto);
    std::string wire;
    EXPECT_TRUE(proto.SerializeToString(&wire));
    v1::PrecomputeSpec received;
    EXPECT_TRUE(received.ParseFromString(wire));
    auto slice = service::slice_from_proto(received);
    EXPECT_TRUE(slice.has_value()) << slice.error().message;
    // The job row's JSON form must describe the same slice.
    auto again = jobs::slice_from_json(jobs::slice_to_json(*slice));
    EXPECT_TRUE(again.has_value()) << again.error().message;
    std::vector<geometry::Mesh> meshes;
    for (const auto& o : again->objects) {
        auto m = jobs::decode_canonical_mesh(scene::canonical_mesh_bytes(sc.mesh_of(o.object_id)));
        EXPECT_TRUE(m.has_value()) << m.error().message;
        EXPECT_EQ(scene::hash_mesh(*m), o.mesh_hash);
        meshes.push_back(std::move(*m));
    }
    auto rebuilt = jobs::build_scene(*again, std::move(meshes));
    EXPECT_TRUE(rebuilt.has_value()) << rebuilt.error().message;
    EXPECT_EQ(bounds::describe_table_key(*rebuilt, spec, again->params),
              bounds::describe_table_key(sc, spec, bounds::bound_params_of(sc)));
    const table::TableKey key = bounds::table_key(*rebuilt, spec, again->params);
    if (rebuilt_out)
        *rebuilt_out = std::move(*rebuilt);
    return key;
}

TEST(ServerKey, RebuiltSceneGivesTheWorkersKeyForEverySharedMesh) {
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
                    EXPECT_EQ(server_key(sc, spec), worker)
                        << meshes[k] << " " << scene::chain_name(chain) << " light " << l
                        << " receiver " << r;
                    distinct.insert(worker);
                    ++checked;
                }
    }
    EXPECT_EQ(checked, static_cast<int>(meshes.size()) * 8);
    EXPECT_EQ(distinct.size(), static_cast<std::size_t>(checked));  // nothing collides
}

TEST(ServerKey, RebuiltSceneComputesTheSameTable) {
    const scene::Scene sc = load_scene_json(multi_scene_json("plane_low.obj", "ball80.obj"));
    bounds::ComputeOptions options;
    options.progress = false;
    for (Chain chain : {Chain::R, Chain::T}) {
        const bounds::TableSpec spec{chain, 1, 1};
        scene::Scene rebuilt;
        server_key(sc, spec, &rebuilt);
        const auto params = bounds::bound_params_of(sc);
        const table::Table full = bounds::compute_table(sc, spec, params, options, nullptr);
        const table::Table slice = bounds::compute_table(rebuilt, spec, params, options, nullptr);
        EXPECT_GT(full.entry_count(), 0u) << scene::chain_name(chain);
        EXPECT_EQ(table::serialize(slice), table::serialize(full)) << scene::chain_name(chain);
    }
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
