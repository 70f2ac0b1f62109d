// SPDX-License-Identifier: Apache-2.0
// Tests for the OBJ loader: face forms, triangulation, errors with file:line, shared
// meshes.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "common/scene/obj_loader.h"
#include "scene_test_util.h"

namespace caustics::scene {
namespace {

using testing::k_test_meshes;

std::string error_of(std::string_view text, std::string_view name = "bad.obj") {
    auto mesh = parse_obj(text, name);
    EXPECT_FALSE(mesh.has_value());
    return mesh ? std::string() : mesh.error().message;
}

TEST(ObjLoader, ParsesAllCornerForms) {
    const char* text = "# comment\nmtllib x.mtl\no thing\ng group\ns 1\nusemtl m\n"
                       "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
                       "f 1 2 3\nf 1/1 2/2 3/3\nf 1//1 2//1 3//1\nf 1/1/1 2/2/1 3/3/1\n"
                       "f -3/-3/-1 -2/-2/-1 -1/-1/-1\n";
    auto mesh = parse_obj(text, "forms.obj");
    ASSERT_TRUE(mesh) << mesh.error().message;
    EXPECT_EQ(mesh->triangle_count(), 5u);
    EXPECT_EQ(mesh->stats.faces_without_normals, 2u);
    EXPECT_EQ(mesh->stats.degenerate_triangles, 0u);
    for (std::size_t t = 0; t < 5; ++t) {
        EXPECT_EQ(mesh->triangles[t], (std::array<std::uint32_t, 3>{0, 1, 2}));
        for (int k = 0; k < 3; ++k)
            EXPECT_EQ(mesh->normal(t, k), Vec3(0, 0, 1));  // geometric = given here
    }
}

TEST(ObjLoader, QuadFanTriangulationOrder) {
    auto mesh = parse_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 1 0\n"
                          "f 1 2 3 4\nf 1 2 3 4 5\nf 4 3 2\n",
                          "quad.obj");
    ASSERT_TRUE(mesh) << mesh.error().message;
    using Tri = std::array<std::uint32_t, 3>;
    ASSERT_EQ(mesh->triangle_count(), 6u);
    EXPECT_EQ(mesh->triangles[0], (Tri{0, 1, 2}));  // f a b c d -> (a b c), (a c d)
    EXPECT_EQ(mesh->triangles[1], (Tri{0, 2, 3}));
    EXPECT_EQ(mesh->triangles[2], (Tri{0, 1, 2}));  // pentagon: (a b c) (a c d) (a d e)
    EXPECT_EQ(mesh->triangles[3], (Tri{0, 2, 3}));
    EXPECT_EQ(mesh->triangles[4], (Tri{0, 3, 4}));
    EXPECT_EQ(mesh->triangles[5], (Tri{3, 2, 1}));
    EXPECT_EQ(mesh->stats.faces_without_normals, 3u);
}

TEST(ObjLoader, RejectsVertexIndexZero) {
    const std::string m = error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 0 1 2\n");
    EXPECT_NE(m.find("bad.obj:5"), std::string::npos) << m;
    EXPECT_NE(m.find("index 0"), std::string::npos) << m;
}

TEST(ObjLoader, RejectsVertexIndexTooLarge) {
    const std::string m = error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
    EXPECT_NE(m.find("bad.obj:4"), std::string::npos) << m;
    EXPECT_NE(m.find("out of range"), std::string::npos) << m;
}

TEST(ObjLoader, RejectsNegativeIndexBeforeStart) {
    const std::string m = error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n");
    EXPECT_NE(m.find("bad.obj:4"), std::string::npos) << m;
    EXPECT_NE(m.find("out of range"), std::string::npos) << m;
}

TEST(ObjLoader, RejectsNonNumericIndex) {
    const std::string m = error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 two 3\n");
    EXPECT_NE(m.find("bad.obj:4"), std::string::npos) << m;
    EXPECT_NE(m.find("\"two\""), std::string::npos) << m;
}

TEST(ObjLoader, RejectsBadNormalIndex) {
    const std::string m =
        error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//2 3//1\n");
    EXPECT_NE(m.find("bad.obj:5"), std::string::npos) << m;
    EXPECT_NE(m.find("normal index 2"), std::string::npos) << m;
}

TEST(ObjLoader, RejectsMalformedCorner) {
    const std::string m = error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n");
    EXPECT_NE(m.find("bad.obj:4"), std::string::npos) << m;
}

TEST(ObjLoader, RejectsFaceWithTwoVertices) {
    const std::string m = error_of("v 0 0 0\nv 1 0 0\nf 1 2\n");
    EXPECT_NE(m.find("bad.obj:3"), std::string::npos) << m;
    EXPECT_NE(m.find("at least 3"), std::string::npos) << m;
}

TEST(ObjLoader, RejectsNanVertex) {
    const std::string m = error_of("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_NE(m.find("bad.obj:2"), std::string::npos) << m;
    EXPECT_NE(m.find("non-finite"), std::string::npos) << m;
}

TEST(ObjLoader, RejectsOverflowingAndInfiniteNumbers) {
    std::string m = error_of("v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_NE(m.find("bad.obj:2"), std::string::npos) << m;
    m = error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 inf 1\nf 1//1 2//1 3//1\n");
    EXPECT_NE(m.find("bad.obj:4"), std::string::npos) << m;
    m = error_of("v 0 0 0\nv 1 0 x\nv 0 1 0\nf 1 2 3\n");
    EXPECT_NE(m.find("bad.obj:2"), std::string::npos) << m;
    EXPECT_NE(m.find("not a number"), std::string::npos) << m;
    m = error_of("v 0 0\n");
    EXPECT_NE(m.find("bad.obj:1"), std::string::npos) << m;
}

TEST(ObjLoader, RejectsFileWithoutFaces) {
    const std::string m = error_of("v 0 0 0\nv 1 0 0\n");
    EXPECT_NE(m.find("bad.obj"), std::string::npos) << m;
    EXPECT_NE(m.find("no faces"), std::string::npos) << m;
}

TEST(ObjLoader, CountsDegenerateTrianglesAndKeepsIds) {
    // Triangle 1 repeats a vertex, triangle 2 is collinear, triangle 3 is a 1e-12 sliver.
    auto mesh = parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 0.5 1e-12 0\n"
                          "f 1 2 3\nf 1 2 2\nf 1 2 4\nf 1 4 5\nf 2 3 1\n",
                          "degen.obj");
    ASSERT_TRUE(mesh) << mesh.error().message;
    ASSERT_EQ(mesh->triangle_count(), 5u);
    EXPECT_EQ(mesh->stats.degenerate_triangles, 3u);
    EXPECT_EQ(mesh->usable_triangle_count(), 2u);
    EXPECT_EQ(mesh->degenerate, (std::vector<std::uint8_t>{0, 1, 1, 1, 0}));
    const auto warnings = mesh_warnings(*mesh);
    ASSERT_FALSE(warnings.empty());
    EXPECT_NE(warnings[0].find("degen.obj: 3 of 5 triangles are degenerate"),
              std::string::npos)
        << warnings[0];
}

TEST(ObjLoader, MissingAndZeroNormalsFallBackToGeometric) {
    auto mesh = parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nvn 0 0 2\n"
                          "f 1 2 3\nf 1//1 2//2 3//2\n",
                          "normals.obj");
    ASSERT_TRUE(mesh) << mesh.error().message;
    EXPECT_EQ(mesh->stats.faces_without_normals, 1u);
    EXPECT_EQ(mesh->stats.zero_length_normals, 1u);
    for (std::size_t t = 0; t < 2; ++t)
        for (int k = 0; k < 3; ++k)
            EXPECT_EQ(mesh->normal(t, k), Vec3(0, 0, 1));  // normalized / geometric
    const auto warnings = mesh_warnings(*mesh);
    ASSERT_EQ(warnings.size(), 2u);
    EXPECT_NE(warnings[0].find("normals.obj: 1 faces have no normals"), std::string::npos)
        << warnings[0];
    EXPECT_NE(warnings[1].find("normals.obj: 1 corner normals"), std::string::npos)
        << warnings[1];
}

TEST(ObjLoader, CrLfAndTabsAndInlineComments) {
    auto mesh =
        parse_obj("v\t0 0 0\r\nv 1 0 0 # x\r\nv 0 1 0\r\nf 1 2 3\r\n", "crlf.obj");
    ASSERT_TRUE(mesh) << mesh.error().message;
    EXPECT_EQ(mesh->triangle_count(), 1u);
}

TEST(ObjLoader, MissingFileNamesPath) {
    auto mesh = load_obj("/nonexistent/dir/nothing.obj");
    ASSERT_FALSE(mesh);
    EXPECT_EQ(mesh.error().code, ErrorCode::not_found);
    EXPECT_NE(mesh.error().message.find("/nonexistent/dir/nothing.obj"),
              std::string::npos);
}

struct SharedMeshCase {
    const char* file;
    std::size_t triangles;
};

class SharedMeshes : public ::testing::TestWithParam<SharedMeshCase> {};

TEST_P(SharedMeshes, LoadWithExpectedTriangleCount) {
    const SharedMeshCase c = GetParam();
    auto mesh = load_obj(k_test_meshes / c.file);
    ASSERT_TRUE(mesh) << mesh.error().message;
    EXPECT_EQ(mesh->triangle_count(), c.triangles) << c.file;
    EXPECT_EQ(mesh->stats.faces_without_normals, 0u) << c.file;  // all have vn
    for (std::size_t t = 0; t < mesh->triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            if (!mesh->is_degenerate(t)) {
                ASSERT_NEAR(glm::length(mesh->normal(t, k)), 1.0, 1e-12) << c.file;
            }
        }
}

// stdsphere.obj has 800 faces: 80 triangles (the pole caps) and 720 quads -> 1520.
INSTANTIATE_TEST_SUITE_P(All, SharedMeshes,
                         ::testing::Values(SharedMeshCase{"plane_low.obj", 29},
                                           SharedMeshCase{"plane.obj", 264},
                                           SharedMeshCase{"plane1k.obj", 1194},
                                           SharedMeshCase{"plane7k.obj", 7164},
                                           SharedMeshCase{"slab.obj", 914},
                                           SharedMeshCase{"ball80.obj", 80},
                                           SharedMeshCase{"ball320.obj", 320},
                                           SharedMeshCase{"stdsphere.obj", 1520},
                                           SharedMeshCase{"pool4k.obj", 4000},
                                           SharedMeshCase{"bunny200.obj", 197}),
                         [](const auto& test_info) {
                             std::string name = test_info.param.file;
                             return name.substr(0, name.find('.'));
                         });

}  // namespace
}  // namespace caustics::scene
