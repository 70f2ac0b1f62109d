// SPDX-License-Identifier: Apache-2.0
// Tests for effect analysis ("effects": "auto") on small scenes, and chain names.
#include <gtest/gtest.h>

#include "common/scene/effects.h"
#include "common/scene/obj_loader.h"
#include "common/scene/scene.h"
#include "scene_test_util.h"

namespace caustics::scene {
namespace {

using testing::k_test_meshes;

constexpr const char* k_receiver =
    R"({"quad": {"origin": [-3, -2, -3], "edge_u": [0, 0, 6], "edge_v": [6, 0, 0]},
        "material": "floor", "receiver": true})";

// A quad object with the given corner and edges (normal = normalize(edge_u x edge_v)).
std::string quad(const std::string& origin, const std::string& eu, const std::string& ev,
                 const std::string& material, const std::string& extra = "") {
    return R"({"quad": {"origin": )" + origin + R"(, "edge_u": )" + eu +
           R"(, "edge_v": )" + ev + R"(}, "material": ")" + material + "\"" + extra + "}";
}

Result<Scene> scene_of(const std::string& objects) {
    return parse_scene(
        R"({"format": "caustics-scene/1",
            "lights": [{"type": "point", "position": [0.5, 0.5, 0.5],
                        "intensity": [1, 1, 1]}],
            "materials": {"mirror": {"type": "conductor", "eta": [0.2, 0.2, 0.2],
                                     "k": [3, 3, 3]},
                          "glass": {"type": "dielectric", "ior": 1.5},
                          "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
            "objects": [)" +
            objects + "]}",
        k_test_meshes, "effects.json");
}

std::vector<Chain> chains_of(const std::string& objects) {
    auto scene = scene_of(objects);
    EXPECT_TRUE(scene) << (scene ? "" : scene.error().message);
    if (!scene)
        return {};
    EXPECT_TRUE(scene->effects.automatic);
    EXPECT_EQ(scene->effects.chains.size(), scene->effects.reasons.size());
    return scene->effects.chains;
}

const std::string k_mirror_up = quad("[0, 0, 0]", "[1, 0, 0]", "[0, 1, 0]", "mirror");
const std::string k_mirror_down = quad("[0, 0, 1]", "[0, 1, 0]", "[1, 0, 0]", "mirror");

TEST(Effects, ChainNamesRoundTrip) {
    for (Chain c : k_all_chains)
        EXPECT_EQ(parse_chain(chain_name(c)), c);
    EXPECT_FALSE(parse_chain("r"));
    EXPECT_FALSE(parse_chain("RRR"));
    EXPECT_FALSE(parse_chain(""));
}

TEST(Effects, MirrorOnlyGivesR) {
    EXPECT_EQ(chains_of(k_mirror_up + ", " + k_receiver), (std::vector<Chain>{Chain::R}));
    EXPECT_EQ(chains_of(R"({"mesh": "plane1k.obj", "material": "mirror"}, )" +
                        std::string(k_receiver)),
              (std::vector<Chain>{Chain::R}));
}

TEST(Effects, ClosedGlassGivesTAndTT) {
    for (const char* mesh : {"ball80.obj", "slab.obj"}) {
        EXPECT_EQ(chains_of(std::string(R"({"mesh": ")") + mesh +
                            R"(", "material": "glass"}, )" + k_receiver),
                  (std::vector<Chain>{Chain::T, Chain::TT}))
            << mesh;
    }
}

TEST(Effects, OpenGlassGivesTUnlessTwoSided) {
    EXPECT_EQ(chains_of(R"({"mesh": "pool4k.obj", "material": "glass"}, )" +
                        std::string(k_receiver)),
              (std::vector<Chain>{Chain::T}));
    EXPECT_EQ(chains_of(quad("[0, 0, 0]", "[1, 0, 0]", "[0, 1, 0]", "glass",
                             R"(, "two_sided": true)") +
                        ", " + k_receiver),
              (std::vector<Chain>{Chain::T, Chain::TT}));
}

TEST(Effects, NoSpecularObjectGivesNothing) {
    auto scene = scene_of(quad("[0, 0, 0]", "[1, 0, 0]", "[0, 1, 0]", "floor") + ", " +
                          k_receiver);
    ASSERT_TRUE(scene) << scene.error().message;
    EXPECT_TRUE(scene->effects.chains.empty());
    ASSERT_FALSE(scene->effects.notes.empty());
    EXPECT_NE(scene->effects.notes[0].find("no specular"), std::string::npos);
}

TEST(Effects, NoReceiverGivesNothing) {
    auto scene =
        scene_of(k_mirror_up + R"(, {"mesh": "ball80.obj", "material": "glass"})");
    ASSERT_TRUE(scene) << scene.error().message;
    EXPECT_TRUE(scene->effects.chains.empty());
    ASSERT_FALSE(scene->effects.notes.empty());
    EXPECT_NE(scene->effects.notes[0].find("no receiver"), std::string::npos);
}

TEST(Effects, MirrorsFacingEachOtherGiveRR) {
    EXPECT_EQ(chains_of(k_mirror_up + ", " + k_mirror_down + ", " + k_receiver),
              (std::vector<Chain>{Chain::R, Chain::RR}));
}

TEST(Effects, MirrorsBackToBackGiveROnly) {
    const std::string down_at_0 = quad("[0, 0, 0]", "[0, 1, 0]", "[1, 0, 0]", "mirror");
    const std::string up_at_1 = quad("[0, 0, 1]", "[1, 0, 0]", "[0, 1, 0]", "mirror");
    auto scene = scene_of(down_at_0 + ", " + up_at_1 + ", " + k_receiver);
    ASSERT_TRUE(scene) << scene.error().message;
    EXPECT_EQ(scene->effects.chains, (std::vector<Chain>{Chain::R}));
    bool noted = false;
    for (const std::string& n : scene->effects.notes)
        noted = noted || n.find("cannot see each other") != std::string::npos;
    EXPECT_TRUE(noted);
    // Two-sided mirrors in the same place do see each other.
    EXPECT_EQ(chains_of(quad("[0, 0, 0]", "[0, 1, 0]", "[1, 0, 0]", "mirror",
                             R"(, "two_sided": true)") +
                        ", " + up_at_1 + ", " + k_receiver),
              (std::vector<Chain>{Chain::R}));  // up_at_1 still faces away
    EXPECT_EQ(chains_of(quad("[0, 0, 0]", "[0, 1, 0]", "[1, 0, 0]", "mirror",
                             R"(, "two_sided": true)") +
                        ", " +
                        quad("[0, 0, 1]", "[1, 0, 0]", "[0, 1, 0]", "mirror",
                             R"(, "two_sided": true)") +
                        ", " + k_receiver),
              (std::vector<Chain>{Chain::R, Chain::RR}));
}

TEST(Effects, MirrorMeshesWithTransforms) {
    // plane_low-like sheets: the square mesh, one flipped to face the other.
    testing::TempDir dir;
    dir.write("sq.obj", testing::k_square_obj);  // z = 0, normal +z
    auto run = [&](const std::string& second_transform) {
        auto scene = parse_scene(
            R"({"format": "caustics-scene/1",
                "lights": [{"type": "point", "position": [0.5, 0.5, 0.5],
                        "intensity": [1, 1, 1]}],
                "materials": {"mirror": {"type": "conductor", "eta": [1,1,1],
                                         "k": [1,1,1]},
                              "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
                "objects": [{"mesh": "sq.obj", "material": "mirror"},
                            {"mesh": "sq.obj", "material": "mirror", "transform": )" +
                second_transform + "}, " + k_receiver + "]}",
            dir.path(), "mirrors.json");
        EXPECT_TRUE(scene) << (scene ? "" : scene.error().message);
        return scene ? scene->effects.chains : std::vector<Chain>{};
    };
    // Flipped (rotated 180 degrees about x) and lifted: faces the first one.
    EXPECT_EQ(
        run(R"({"rotate_deg": {"axis": [1, 0, 0], "angle": 180},
                "translate": [0, 1, 1]})"),
        (std::vector<Chain>{Chain::R, Chain::RR}));
    // Only lifted: both face +z; the upper one's front does not contain the lower one.
    EXPECT_EQ(run(R"({"translate": [0, 0, 1]})"), (std::vector<Chain>{Chain::R}));
}

TEST(Effects, MirrorAndGlassThatSeeEachOther) {
    EXPECT_EQ(chains_of(k_mirror_up + R"(, {"mesh": "ball80.obj", "material": "glass",
                        "transform": {"translate": [0.5, 0.5, 3]}}, )" +
                        k_receiver),
              (std::vector<Chain>{Chain::R, Chain::T, Chain::RT, Chain::TR, Chain::TT}));
}

TEST(Effects, IsClosed) {
    for (const char* file : {"ball80.obj", "ball320.obj", "stdsphere.obj"}) {
        auto mesh = load_obj(k_test_meshes / file);
        ASSERT_TRUE(mesh) << mesh.error().message;
        EXPECT_TRUE(is_closed(*mesh)) << file;
    }
    // slab.obj is two wavy sheets with open sides (138 boundary edges), not closed.
    for (const char* file : {"plane.obj", "pool4k.obj", "slab.obj", "bunny200.obj"}) {
        auto mesh = load_obj(k_test_meshes / file);
        ASSERT_TRUE(mesh) << mesh.error().message;
        EXPECT_FALSE(is_closed(*mesh)) << file;
    }
    // A tetrahedron is closed; remove a face and it is not.
    const std::string tet =
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\n";
    EXPECT_FALSE(is_closed(*parse_obj(tet, "t.obj")));
    EXPECT_TRUE(is_closed(*parse_obj(tet + "f 1 4 3\n", "t.obj")));
}

TEST(Effects, ConnectedComponents) {
    auto slab = load_obj(k_test_meshes / "slab.obj");
    ASSERT_TRUE(slab) << slab.error().message;
    const auto parts = connected_components(*slab);
    ASSERT_EQ(parts.size(), 2u);  // front and back sheet
    EXPECT_EQ(parts[0].triangle_count() + parts[1].triangle_count(), 914u);
    auto pool = load_obj(k_test_meshes / "pool4k.obj");
    ASSERT_TRUE(pool) << pool.error().message;
    EXPECT_EQ(connected_components(*pool).size(), 1u);
    // The slab's reason names its separate surfaces.
    auto scene = scene_of(R"({"mesh": "slab.obj", "material": "glass"}, )" +
                          std::string(k_receiver));
    ASSERT_TRUE(scene) << scene.error().message;
    ASSERT_EQ(scene->effects.chains.size(), 2u);
    EXPECT_NE(scene->effects.reasons[1].find("separate surfaces"), std::string::npos)
        << scene->effects.reasons[1];
}

TEST(Effects, DescribeListsChainsAndReasons) {
    auto scene = scene_of(k_mirror_up + ", " + k_mirror_down + ", " + k_receiver);
    ASSERT_TRUE(scene) << scene.error().message;
    const std::string d = describe(scene->effects);
    EXPECT_NE(d.find("effects (auto): [R, RR]"), std::string::npos) << d;
    EXPECT_NE(d.find("R: objects[0] (quad, material \"mirror\") is a conductor"),
              std::string::npos)
        << d;
    EXPECT_NE(d.find("RR: objects[0]"), std::string::npos) << d;
}

}  // namespace
}  // namespace caustics::scene
