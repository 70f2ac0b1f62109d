// SPDX-License-Identifier: Apache-2.0
// Tests for the mesh content hash: format-independent, geometry-sensitive, golden value.
#include <gtest/gtest.h>

#include "common/scene/mesh_hash.h"
#include "common/scene/obj_loader.h"
#include "common/scene/scene.h"
#include "scene_test_util.h"

namespace caustics::scene {
namespace {

using testing::k_square_obj;

MeshHash hash_of(std::string_view text) {
    auto mesh = parse_obj(text, "h.obj");
    EXPECT_TRUE(mesh) << (mesh ? "" : mesh.error().message);
    return mesh ? hash_mesh(*mesh) : MeshHash{};
}

TEST(MeshHash, ReformattedFileHashesEqual) {
    const MeshHash reference = hash_of(k_square_obj);
    // Whitespace, number formatting, comments, unknown statements, CRLF.
    EXPECT_EQ(hash_of("# a square\r\no square\r\ng g\r\ns off\r\n"
                      "v  0.000 0e0   -0.0\r\nv 1.000 0 0\r\nv\t1 1.0 0\r\nv +0 1 0\r\n"
                      "vn 0 0 1.00\r\nf 1//1   2//1 3//1\r\nf 1//1 3//1 4//1 # two\r\n"),
              reference);
    // Negative (relative) indices.
    EXPECT_EQ(hash_of("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
                      "f -4//-1 -3//-1 -2//-1\nf -4//-1 -2//-1 -1//-1\n"),
              reference);
    // Duplicated vertices instead of shared ones, texture coordinates, a quad face.
    EXPECT_EQ(hash_of("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 0 0\nv 1 1 0\nv 0 1 0\n"
                      "vt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\nf 4/1/1 5/1/1 6/1/1\n"),
              reference);
    EXPECT_EQ(hash_of("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
                      "f 1//1 2//1 3//1 4//1\n"),
              reference);
    // Unnormalized normals and missing normals equal to the geometric normal.
    EXPECT_EQ(hash_of("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 3\n"
                      "f 1//1 2//1 3//1\nf 1 3 4\n"),
              reference);
}

TEST(MeshHash, GeometryChangesChangeTheHash) {
    const MeshHash reference = hash_of(k_square_obj);
    // A moved vertex (by one ulp-ish amount at 1e-9).
    EXPECT_NE(hash_of("v 0 0 0\nv 1.000000001 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
                      "f 1//1 2//1 3//1\nf 1//1 3//1 4//1\n"),
              reference);
    // Face order swapped.
    EXPECT_NE(hash_of("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
                      "f 1//1 3//1 4//1\nf 1//1 2//1 3//1\n"),
              reference);
    // Corner order rotated within a face.
    EXPECT_NE(hash_of("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
                      "f 2//1 3//1 1//1\nf 1//1 3//1 4//1\n"),
              reference);
    // A different normal.
    EXPECT_NE(hash_of("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvn 0 0.1 1\n"
                      "f 1//1 2//1 3//2\nf 1//1 3//1 4//1\n"),
              reference);
    // A transform.
    auto mesh = parse_obj(k_square_obj, "h.obj");
    ASSERT_TRUE(mesh);
    geometry::apply_transform(*mesh, geometry::Transform::translate(Vec3(0, 0, 1e-6)));
    EXPECT_NE(hash_mesh(*mesh), reference);
}

TEST(MeshHash, TransformInSceneChangesHash) {
    testing::TempDir dir;
    dir.write("sq.obj", k_square_obj);
    auto scene_with = [&](const std::string& transform) {
        return parse_scene(
            R"({"format": "caustics-scene/1",
                "lights": [{"type": "point", "position": [0, 0, 3],
                            "intensity": [1, 1, 1]}],
                "materials": {"m": {"type": "conductor", "eta": [1,1,1], "k": [1,1,1]}},
                "objects": [{"mesh": "sq.obj", "material": "m")" +
                transform + "}]}",
            dir.path(), "scene.json");
    };
    auto a = scene_with("");
    auto b = scene_with(R"(, "transform": {"translate": [0, 0, 0]})");
    auto c =
        scene_with(R"(, "transform": {"rotate_deg": {"axis": [0, 0, 1], "angle": 1}})");
    ASSERT_TRUE(a && b && c);
    EXPECT_EQ(hash_mesh(a->meshes[0]), hash_of(k_square_obj));
    EXPECT_EQ(hash_mesh(a->meshes[0]), hash_mesh(b->meshes[0]));
    EXPECT_NE(hash_mesh(a->meshes[0]), hash_mesh(c->meshes[0]));
}

TEST(MeshHash, GoldenValue) {
    // Catches accidental changes of the canonical byte format (mesh_hash.h grammar).
    const MeshHash h = hash_of(k_square_obj);
    // Cross-checked: the grammar's bytes built in Python, hashed by libxxhash
    // XXH3_128bits.
    EXPECT_EQ(h.to_hex(), "cb3972b543b6c04eb8a3ee727f6c4dee");
    const std::vector<std::uint8_t> bytes =
        canonical_mesh_bytes(*parse_obj(k_square_obj, "h.obj"));
    EXPECT_EQ(bytes.size(), 16u + 8u + 2u * 18u * 8u);
}

TEST(MeshHash, HexRoundTrip) {
    const MeshHash h = hash_of(k_square_obj);
    const auto parsed = MeshHash::from_hex(h.to_hex());
    ASSERT_TRUE(parsed);
    EXPECT_EQ(*parsed, h);
    std::string upper = h.to_hex();
    for (char& ch : upper)
        ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    EXPECT_EQ(MeshHash::from_hex(upper), h);
    EXPECT_FALSE(MeshHash::from_hex("abc"));
    EXPECT_FALSE(MeshHash::from_hex(std::string(31, '0') + "g"));
}

TEST(MeshHash, DescribeNamesWhatIsHashed) {
    auto mesh = parse_obj(k_square_obj, "h.obj");
    ASSERT_TRUE(mesh);
    const std::string d = describe_hash_input(*mesh, 1);
    EXPECT_NE(d.find("caustics-mesh/1"), std::string::npos) << d;
    EXPECT_NE(d.find("triangles: 2"), std::string::npos) << d;
    EXPECT_NE(d.find("triangle 0: p (0 0 0) (1 0 0) (1 1 0) n (0 0 1)"),
              std::string::npos)
        << d;
    EXPECT_NE(d.find("1 more triangles"), std::string::npos) << d;
    EXPECT_NE(d.find(hash_mesh(*mesh).to_hex()), std::string::npos) << d;
}

}  // namespace
}  // namespace caustics::scene
