// SPDX-License-Identifier: Apache-2.0
// Tests for scene.json parsing and validation: every error names the file and field/line.
#include <gtest/gtest.h>

#include <regex>

#include <glm/geometric.hpp>

#include "common/scene/scene.h"
#include "scene_test_util.h"

namespace caustics::scene {
namespace {

using testing::k_test_meshes;
using testing::k_square_obj;
using testing::TempDir;

constexpr const char* k_materials =
    R"({"gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442],
                 "k": [3.982, 2.385, 1.603]},
        "glass": {"type": "dielectric", "ior": 1.5},
        "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}})";
constexpr const char* k_lights =
    R"([{"type": "point", "position": [3, 1, 4], "intensity": [50, 50, 50]}])";
constexpr const char* k_floor =
    R"({"quad": {"origin": [-3, 0, -3], "edge_u": [6, 0, 0], "edge_v": [0, 0, 6]},
        "material": "floor", "receiver": true})";

// Returns a scene text with the given objects array body and optional extra sections.
std::string scene_text(const std::string& objects, const std::string& extra = "",
                       const std::string& lights = k_lights,
                       const std::string& materials = k_materials) {
    return R"({"format": "caustics-scene/1", "lights": )" + lights +
           R"(, "materials": )" + materials + R"(, "objects": [)" + objects + "]" +
           extra + "}";
}

class SceneJson : public ::testing::Test {
protected:
    // Parses `text` as scene.json in the temp dir; returns the error message (the test
    // fails if parsing succeeds).
    std::string error_of(const std::string& text) {
        auto scene = parse_scene(text, m_dir.path(), "scene.json");
        EXPECT_FALSE(scene.has_value()) << "expected an error";
        return scene ? std::string() : scene.error().message;
    }
    Result<Scene> parse(const std::string& text) {
        return parse_scene(text, m_dir.path(), "scene.json");
    }
    std::string square_object(const std::string& material = "gold",
                              const std::string& extra = "") {
        m_dir.write("meshes/square.obj", k_square_obj);
        return R"({"mesh": "meshes/square.obj", "material": ")" + material + "\"" +
               extra + "}";
    }

    TempDir m_dir;
};

#define EXPECT_CONTAINS(haystack, needle)                                                \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << (haystack)

TEST_F(SceneJson, PlaneSceneLoadsWithDefaults) {
    const std::string mesh = (k_test_meshes / "plane1k.obj").string();
    auto scene = parse(
        scene_text(R"({"mesh": ")" + mesh + R"(", "material": "gold"}, )" + k_floor));
    ASSERT_TRUE(scene) << scene.error().message;
    EXPECT_FALSE(scene->camera.specified);
    ASSERT_EQ(scene->objects.size(), 2u);
    ASSERT_EQ(scene->meshes.size(), 2u);
    EXPECT_EQ(scene->mesh_of(0).triangle_count(), 1194u);
    EXPECT_EQ(scene->mesh_of(1).triangle_count(), 2u);  // the floor quad
    EXPECT_EQ(scene->material_of(0).name, "gold");
    EXPECT_EQ(scene->material_of(0).type, MaterialType::conductor);
    ASSERT_EQ(scene->receivers.size(), 1u);
    EXPECT_EQ(scene->receivers[0].object, 1u);
    EXPECT_EQ(scene->objects[1].receiver_index, 0);
    EXPECT_EQ(scene->receivers[0].quad.normal(), Vec3(0, -1, 0));  // (6,0,0) x (0,0,6)
    ASSERT_EQ(scene->lights.size(), 1u);
    EXPECT_EQ(scene->lights[0].intensity, Vec3(50.0));
    EXPECT_EQ(scene->caustics.grid_resolution, 512);
    EXPECT_EQ(scene->caustics.alpha, 2.0);
    EXPECT_EQ(scene->caustics.sigma, 1e-4);
    EXPECT_EQ(scene->caustics.min_box, 1e-4);
    EXPECT_EQ(scene->caustics.tolerance, 0.5);
    EXPECT_EQ(scene->render.spp, 16);
    EXPECT_EQ(scene->render.gamma, 100.0);
    EXPECT_EQ(scene->render.seed, 1u);
    EXPECT_TRUE(scene->caustics.effects_auto);
    EXPECT_EQ(scene->effects.chains, (std::vector<Chain>{Chain::R}));
    // Unused material "glass" gives a warning naming it.
    ASSERT_FALSE(scene->warnings.empty());
    EXPECT_CONTAINS(scene->warnings[0], "scene.json: materials.glass");
}

TEST_F(SceneJson, ExampleSectionsParse) {
    const std::string text = scene_text(
        square_object() + ", " + k_floor,
        R"(, "camera": {"eye": [2.709, 4.605, 1.895], "target": [0.756, 0.0, 0.419],
            "up": [0, 1, 0], "fov_deg": 44, "fov_axis": "x", "width": 1280,
            "height": 720},
           "caustics": {"effects": ["R", "RR"], "grid_resolution": 64, "alpha": 3.0,
            "sigma": 1e-5, "min_box": 1e-3, "tolerance": 0.25},
           "render": {"spp": 4, "gamma": 10, "seed": 18446744073709551615})");
    auto scene = parse(text);
    ASSERT_TRUE(scene) << scene.error().message;
    EXPECT_TRUE(scene->camera.specified);
    EXPECT_EQ(scene->camera.width, 1280);
    EXPECT_EQ(scene->camera.fov_deg, 44.0);
    EXPECT_EQ(scene->caustics.grid_resolution, 64);
    EXPECT_FALSE(scene->caustics.effects_auto);
    EXPECT_FALSE(scene->effects.automatic);
    EXPECT_EQ(scene->effects.chains, (std::vector<Chain>{Chain::R, Chain::RR}));
    EXPECT_EQ(scene->caustics.tolerance, 0.25);
    EXPECT_EQ(scene->render.spp, 4);
    EXPECT_EQ(scene->render.seed, 18446744073709551615ull);
}

TEST_F(SceneJson, LoadSceneResolvesMeshesRelativeToTheFile) {
    m_dir.write("sub/meshes/square.obj", k_square_obj);
    const auto path =
        m_dir.write("sub/scene.json",
                    scene_text(R"({"mesh": "meshes/square.obj", "material": "gold"}, )" +
                               std::string(k_floor)));
    auto scene = load_scene(path);
    ASSERT_TRUE(scene) << scene.error().message;
    EXPECT_EQ(scene->objects[0].mesh_path, (m_dir.path() / "sub/meshes/square.obj"));
    EXPECT_EQ(scene->display_name, path.string());
}

TEST_F(SceneJson, MissingSceneFile) {
    auto scene = load_scene(m_dir.path() / "absent.json");
    ASSERT_FALSE(scene);
    EXPECT_EQ(scene.error().code, ErrorCode::not_found);
    EXPECT_CONTAINS(scene.error().message, "absent.json");
}

TEST_F(SceneJson, UnknownTopLevelKey) {
    const std::string m = error_of(scene_text(k_floor, R"(, "lihgts": [])"));
    EXPECT_CONTAINS(m, "scene.json: lihgts: unknown key \"lihgts\" in the top level");
}

TEST_F(SceneJson, UnknownNestedKeys) {
    std::string m = error_of(
        scene_text(square_object() + R"(, {"quad": {"origin": [0,0,0], "edge_u": [1,0,0],
        "edge_v": [0,0,1]}, "material": "floor", "recever": true})"));
    EXPECT_CONTAINS(m, "scene.json: objects[1].recever: unknown key \"recever\"");
    m = error_of(scene_text(k_floor, R"(, "caustics": {"grid_res": 5})"));
    EXPECT_CONTAINS(m, "scene.json: caustics.grid_res: unknown key");
    m = error_of(scene_text(
        k_floor, "", k_lights,
        R"({"floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5], "roughness": 1}})"));
    EXPECT_CONTAINS(m, "scene.json: materials.floor.roughness: unknown key");
    m = error_of(scene_text(
        k_floor, "",
        R"([{"type": "point", "position": [0,1,0], "intensity": [1,1,1],
              "radius": 1}])"));
    EXPECT_CONTAINS(m, "scene.json: lights[0].radius: unknown key");
    m = error_of(
        scene_text(square_object("gold", R"(, "transform": {"shift": [1,0,0]})")));
    EXPECT_CONTAINS(m, "scene.json: objects[0].transform.shift: unknown key");
    m = error_of(scene_text(R"({"quad": {"origin": [0,0,0], "edge_u": [1,0,0],
        "edge_v": [0,0,1], "edge_w": [1,1,1]}, "material": "floor"})"));
    EXPECT_CONTAINS(m, "scene.json: objects[0].quad.edge_w: unknown key");
}

TEST_F(SceneJson, WrongTypes) {
    std::string m = error_of(
        scene_text(k_floor, "",
                   R"([{"type": "point", "position": "above", "intensity": [1,1,1]}])"));
    EXPECT_CONTAINS(m, "scene.json: lights[0].position: expected an array of 3 numbers, "
                       "got a string");
    m = error_of(scene_text(k_floor, R"(, "caustics": {"grid_resolution": "512"})"));
    EXPECT_CONTAINS(m, "scene.json: caustics.grid_resolution: expected a number, got a "
                       "string");
    m = error_of(scene_text(k_floor, R"(, "caustics": {"grid_resolution": 1.5})"));
    EXPECT_CONTAINS(m, "scene.json: caustics.grid_resolution: expected an integer");
    m = error_of(scene_text(R"({"quad": {"origin": [0,0,0], "edge_u": [1,0,0],
        "edge_v": [0,0,1]}, "material": "floor", "receiver": 1})"));
    EXPECT_CONTAINS(m, "scene.json: objects[0].receiver: expected true or false");
    m = error_of(scene_text(k_floor, "", "{}"));
    EXPECT_CONTAINS(m, "scene.json: lights: expected an array, got an object");
    m = error_of("[1, 2]");
    EXPECT_CONTAINS(m, "scene.json: top level: expected an object, got an array");
    m = error_of(scene_text(
        k_floor, "", R"([{"type": "point", "position": [0, 1], "intensity": [1,1,1]}])"));
    EXPECT_CONTAINS(m, "scene.json: lights[0].position: expected an array of 3 numbers, "
                       "got an array of 2");
}

TEST_F(SceneJson, NonFiniteNumbers) {
    std::string m = error_of(scene_text(
        k_floor, "",
        R"([{"type": "point", "position": [1e999, 1, 0], "intensity": [1,1,1]}])"));
    EXPECT_CONTAINS(m, "scene.json: lights[0].position[0]: non-finite number");
    m = error_of(scene_text(k_floor, R"(, "caustics": {"alpha": -1e999})"));
    EXPECT_CONTAINS(m, "scene.json: caustics.alpha: non-finite number");
    // NaN / Infinity literals are not JSON: reported as malformed with a position.
    m = error_of(scene_text(k_floor, R"(, "caustics": {"alpha": NaN})"));
    EXPECT_TRUE(std::regex_search(
        m, std::regex(R"(^scene\.json:[0-9]+:[0-9]+: malformed JSON at caustics\.alpha)")))
        << m;
}

// Finite but huge coordinates overflow the bounder (a light at 1e300 aborted on a check,
// issue 14): refused with the field, one limit shared with the server's spec checks.
TEST_F(SceneJson, CoordinatesBeyondTheLimit) {
    std::string m = error_of(scene_text(
        k_floor, "", R"([{"type": "point", "position": [1e300, 1, 0], "intensity": [1,1,1]}])"));
    EXPECT_CONTAINS(m, "scene.json: lights[0].position: beyond the coordinate limit");
    m = error_of(scene_text(
        R"({"quad": {"origin": [-3, 0, -2e9], "edge_u": [6, 0, 0], "edge_v": [0, 0, 6]},
            "material": "floor", "receiver": true})"));
    EXPECT_CONTAINS(m, "scene.json: objects[0].quad: origin or edge (after the transform) is "
                       "beyond the coordinate limit");
    m = error_of(scene_text(square_object("gold", R"(, "transform": {"scale": 1e12})") +
                            ", " + k_floor));
    EXPECT_CONTAINS(m, "scene.json: objects[0].mesh: vertex 2 (after the transform) is beyond "
                       "the coordinate limit");
    // At the limit is fine.
    EXPECT_TRUE(parse(scene_text(
                    k_floor, "",
                    R"([{"type": "point", "position": [1e9, 1, 0], "intensity": [1,1,1]}])"))
                    .has_value());
}

TEST_F(SceneJson, NanInMeshVertex) {
    m_dir.write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    const std::string m =
        error_of(scene_text(R"({"mesh": "nan.obj", "material": "gold"})"));
    EXPECT_CONTAINS(m, "scene.json: objects[0].mesh: ");
    EXPECT_CONTAINS(m, "nan.obj:2: vertex: non-finite value \"nan\"");
}

TEST_F(SceneJson, MissingMeshFileShowsResolvedPath) {
    const std::string m = error_of(
        scene_text(R"({"mesh": "meshes/../meshes/missing.obj", "material": "gold"})"));
    EXPECT_CONTAINS(m, "scene.json: objects[0].mesh: cannot open mesh file \"" +
                           (m_dir.path() / "meshes/missing.obj").string() + "\"");
    auto scene = parse(scene_text(R"({"mesh": "missing.obj", "material": "gold"})"));
    ASSERT_FALSE(scene);
    EXPECT_EQ(scene.error().code, ErrorCode::not_found);
}

TEST_F(SceneJson, MalformedJsonReportsLineAndColumn) {
    const std::string m =
        error_of("{\n  \"format\": \"caustics-scene/1\",\n  \"lights\": [,]\n}");
    EXPECT_CONTAINS(m, "scene.json:3:14: malformed JSON at lights[0]");
    const std::string empty = error_of("");
    EXPECT_CONTAINS(empty, "scene.json:");
    EXPECT_CONTAINS(empty, "malformed JSON");
}

TEST_F(SceneJson, DuplicateKey) {
    const std::string m = error_of(scene_text(
        R"({"quad": {"origin": [0,0,0], "edge_u": [1,0,0], "edge_v": [0,0,1]},
            "material": "floor", "material": "gold"})"));
    EXPECT_CONTAINS(m, "scene.json: objects[0].material: duplicate key");
}

TEST_F(SceneJson, BadFaceIndexInMesh) {
    m_dir.write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
    std::string m = error_of(scene_text(R"({"mesh": "bad.obj", "material": "gold"})"));
    EXPECT_CONTAINS(m, "scene.json: objects[0].mesh: ");
    EXPECT_CONTAINS(m, "bad.obj:4: vertex index 4");
    m_dir.write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n# c\nf 0 1 2\n");
    m = error_of(scene_text(R"({"mesh": "zero.obj", "material": "gold"})"));
    EXPECT_CONTAINS(m, "zero.obj:5: bad vertex index 0");
    m_dir.write("text.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 b 2\n");
    m = error_of(scene_text(R"({"mesh": "text.obj", "material": "gold"})"));
    EXPECT_CONTAINS(m, "text.obj:4: bad vertex index \"b\"");
}

TEST_F(SceneJson, DegenerateTrianglesAreCountedWithOneWarning) {
    m_dir.write("degen.obj",
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\n"
                "vn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 2//1 4//1\nf 1//1 1//1 3//1\n");
    auto scene = parse(scene_text(R"({"mesh": "degen.obj", "material": "gold"}, )" +
                                  std::string(k_floor)));
    ASSERT_TRUE(scene) << scene.error().message;
    EXPECT_EQ(scene->counters.degenerate_triangles, 2u);
    EXPECT_EQ(scene->mesh_of(0).triangle_count(), 3u);  // kept: ids are stable
    EXPECT_EQ(scene->mesh_of(0).degenerate, (std::vector<std::uint8_t>{0, 1, 1}));
    int degenerate_warnings = 0;
    for (const std::string& w : scene->warnings)
        if (w.find("degenerate") != std::string::npos) {
            ++degenerate_warnings;
            EXPECT_CONTAINS(w, "scene.json: objects[0].mesh: ");
            EXPECT_CONTAINS(w, "degen.obj: 2 of 3 triangles are degenerate");
        }
    EXPECT_EQ(degenerate_warnings, 1);
}

TEST_F(SceneJson, MissingNormalsWarning) {
    m_dir.write("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n");
    auto scene = parse(scene_text(R"({"mesh": "flat.obj", "material": "gold"}, )" +
                                  std::string(k_floor)));
    ASSERT_TRUE(scene) << scene.error().message;
    EXPECT_EQ(scene->counters.faces_without_normals, 2u);
    bool found = false;
    for (const std::string& w : scene->warnings)
        found = found || w.find("flat.obj: 2 faces have no normals") != std::string::npos;
    EXPECT_TRUE(found);
    EXPECT_EQ(scene->mesh_of(0).normal(1, 2), Vec3(0, 0, 1));
}

TEST_F(SceneJson, UnknownMaterial) {
    const std::string m = error_of(scene_text(
        std::string(k_floor) + ", " + square_object() + R"(, {"quad": {"origin": [0,0,0],
        "edge_u": [1,0,0], "edge_v": [0,0,1]}, "material": "glas"})"));
    EXPECT_CONTAINS(m, "scene.json: objects[2].material: unknown material \"glas\"");
}

TEST_F(SceneJson, EmptyObjects) {
    const std::string m = error_of(scene_text(""));
    EXPECT_CONTAINS(m, "scene.json: objects: scene has no objects");
}

TEST_F(SceneJson, NoLights) {
    std::string m = error_of(scene_text(k_floor, "", "[]"));
    EXPECT_CONTAINS(m, "scene.json: lights: no lights");
    m = error_of(R"({"format": "caustics-scene/1", "materials": {}, "objects": []})");
    EXPECT_CONTAINS(m, "scene.json: lights: missing required field");
}

TEST_F(SceneJson, BadIor) {
    for (const char* ior : {"0", "-1.5"}) {
        const std::string m = error_of(
            scene_text(k_floor, "", k_lights,
                       std::string(R"({"floor": {"type": "diffuse", "albedo": [1, 1, 1]},
                "glass": {"type": "dielectric", "ior": )") +
                           ior + "}}"));
        EXPECT_CONTAINS(m, "scene.json: materials.glass.ior: must be > 0");
    }
}

TEST_F(SceneJson, BadParameterRanges) {
    std::string m =
        error_of(scene_text(k_floor, R"(, "caustics": {"grid_resolution": 0})"));
    EXPECT_CONTAINS(m,
                    "scene.json: caustics.grid_resolution: must be an integer in [1, ");
    m = error_of(scene_text(k_floor, R"(, "caustics": {"alpha": -2})"));
    EXPECT_CONTAINS(m, "scene.json: caustics.alpha: must be > 1 (got -2)");
    m = error_of(scene_text(k_floor, R"(, "caustics": {"sigma": 0})"));
    EXPECT_CONTAINS(m, "scene.json: caustics.sigma: must be > 0");
    m = error_of(scene_text(k_floor, R"(, "caustics": {"tolerance": -0.1})"));
    EXPECT_CONTAINS(m, "scene.json: caustics.tolerance: must be >= 0");
    m = error_of(scene_text(k_floor, R"(, "render": {"spp": 0})"));
    EXPECT_CONTAINS(m, "scene.json: render.spp: must be an integer");
    m = error_of(scene_text(k_floor, R"(, "render": {"seed": -1})"));
    EXPECT_CONTAINS(m, "scene.json: render.seed: must be an integer");
    m = error_of(
        scene_text(k_floor, "",
                   R"([{"type": "point", "position": [0,1,0], "intensity": [1,-1,1]}])"));
    EXPECT_CONTAINS(m, "scene.json: lights[0].intensity[1]: must be >= 0");
    m = error_of(
        scene_text(k_floor, "", k_lights,
                   R"({"floor": {"type": "diffuse", "albedo": [0.5, 1.5, 0]}})"));
    EXPECT_CONTAINS(m, "scene.json: materials.floor.albedo[1]: must be <= 1");
    m = error_of(scene_text(k_floor, R"(, "camera": {"fov_deg": 180})"));
    EXPECT_CONTAINS(m, "scene.json: camera.fov_deg: must be < 180");
}

TEST_F(SceneJson, WrongFormatAndLightType) {
    std::string text = scene_text(k_floor);
    text.replace(text.find("caustics-scene/1"), 16, "caustics-scene/2");
    std::string m = error_of(text);
    EXPECT_CONTAINS(m, "scene.json: format: unsupported format \"caustics-scene/2\"");
    m = error_of(R"({"lights": [], "materials": {}, "objects": []})");
    EXPECT_CONTAINS(m, "scene.json: format: missing required field");
    m = error_of(scene_text(
        k_floor, "", R"([{"type": "spot", "position": [0,1,0], "intensity": [1,1,1]}])"));
    EXPECT_CONTAINS(m, "scene.json: lights[0].type: unsupported light type \"spot\"");
    m = error_of(scene_text(k_floor, "", k_lights,
                            R"({"floor": {"type": "plastic", "albedo": [1, 1, 1]}})"));
    EXPECT_CONTAINS(m, "scene.json: materials.floor.type: unknown material type");
}

TEST_F(SceneJson, AreaLightsParse) {
    auto scene = parse(scene_text(
        k_floor, "",
        R"([{"type": "quad", "origin": [0, 2, 0], "edge_u": [0.5, 0, 0],
              "edge_v": [0, 0, 0.25], "radiance": [1, 2, 3]},
             {"type": "point", "position": [3, 1, 4], "intensity": [5, 5, 5]},
             {"type": "sphere", "center": [1, 3, 1], "radius": 0.1, "radiance": [4, 5, 6]}])"));
    ASSERT_TRUE(scene) << scene.error().message;
    ASSERT_EQ(scene->lights.size(), 1u);  // point lights keep their own indices
    ASSERT_EQ(scene->area_lights.size(), 2u);
    const AreaLight& q = scene->area_lights[0];
    EXPECT_EQ(q.shape, AreaLightShape::quad);
    EXPECT_EQ(q.quad.edge_v, Vec3(0, 0, 0.25));
    EXPECT_DOUBLE_EQ(q.quad.area(), 0.125);
    EXPECT_EQ(q.quad.normal(), Vec3(0, -1, 0));  // (0.5,0,0) x (0,0,0.25): emits down
    EXPECT_EQ(q.radiance, Vec3(1, 2, 3));
    const AreaLight& sp = scene->area_lights[1];
    EXPECT_EQ(sp.shape, AreaLightShape::sphere);
    EXPECT_EQ(sp.center, Vec3(1, 3, 1));
    EXPECT_EQ(sp.radius, 0.1);
    EXPECT_EQ(sp.radiance, Vec3(4, 5, 6));
    // A scene lit by area lights only is valid (and gets auto effects like any other).
    auto only = parse(scene_text(
        k_floor, "",
        R"([{"type": "sphere", "center": [1, 3, 1], "radius": 0.1, "radiance": [1, 1, 1]}])"));
    ASSERT_TRUE(only) << only.error().message;
    EXPECT_TRUE(only->lights.empty());
}

TEST_F(SceneJson, AreaLightValidation) {
    const auto quad = [](const std::string& fields) {
        return R"([{"type": "quad", )" + fields + "}]";
    };
    const std::string good_edges =
        R"("origin": [0, 2, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1])";
    std::string m = error_of(scene_text(
        k_floor, "",
        quad(R"("origin": [0, 2, 0], "edge_u": [1, 0, 0], "edge_v": [2, 0, 0],
                "radiance": [1, 1, 1])")));
    EXPECT_CONTAINS(m, "scene.json: lights[0]: zero-area quad light");
    m = error_of(scene_text(k_floor, "", quad(good_edges + R"(, "radiance": [1, -1, 1])")));
    EXPECT_CONTAINS(m, "scene.json: lights[0].radiance[1]: must be >= 0");
    m = error_of(scene_text(k_floor, "", quad(good_edges + R"(, "radiance": [1, 1e999, 1])")));
    EXPECT_CONTAINS(m, "scene.json: lights[0].radiance[1]: non-finite number");
    m = error_of(scene_text(k_floor, "", quad(good_edges)));
    EXPECT_CONTAINS(m, "scene.json: lights[0].radiance: missing required field");
    m = error_of(scene_text(k_floor, "", quad(good_edges + R"(, "radiance": [1, 1, 1],
                                                   "intensity": [1, 1, 1])")));
    EXPECT_CONTAINS(m, "scene.json: lights[0].intensity: unknown key \"intensity\"");
    m = error_of(scene_text(k_floor, "",
                            quad(R"("origin": [0, 2, 0], "edge_u": [1, 0, 0],
                                    "edge_v": [0, 0, 2e9], "radiance": [1, 1, 1])")));
    EXPECT_CONTAINS(m, "scene.json: lights[0]: origin or edge is ");
    const auto sphere = [](const std::string& radius) {
        return R"([{"type": "sphere", "center": [0, 2, 0], "radius": )" + radius +
               R"(, "radiance": [1, 1, 1]}])";
    };
    for (const char* r : {"-0.5", "0"}) {
        m = error_of(scene_text(k_floor, "", sphere(r)));
        EXPECT_CONTAINS(m, "scene.json: lights[0].radius: must be > 0");
    }
    m = error_of(scene_text(k_floor, "", sphere("1e-300")));
    EXPECT_CONTAINS(m, "scene.json: lights[0].radius: must be > 1e-12 x max(1, |center|)");
    m = error_of(scene_text(k_floor, "", sphere("1e999")));
    EXPECT_CONTAINS(m, "scene.json: lights[0].radius: non-finite number");
    m = error_of(scene_text(k_floor, "", sphere("\"big\"")));
    EXPECT_CONTAINS(m, "scene.json: lights[0].radius: expected a number");
    m = error_of(scene_text(
        k_floor, "",
        R"([{"type": "sphere", "center": [0, 2, 0], "radius": 1, "radiance": [1, 1, 1],
             "edge_u": [1, 0, 0]}])"));
    EXPECT_CONTAINS(m, "scene.json: lights[0].edge_u: unknown key \"edge_u\"");
    auto zero = parse(scene_text(
        k_floor, "",
        R"([{"type": "sphere", "center": [0, 2, 0], "radius": 1, "radiance": [0, 0, 0]}])"));
    ASSERT_TRUE(zero) << zero.error().message;
    bool warned = false;
    for (const std::string& w : zero->warnings)
        warned = warned || w.find("lights[0].radiance: light has zero radiance") !=
                               std::string::npos;
    EXPECT_TRUE(warned);
}

TEST_F(SceneJson, ZeroAreaReceiver) {
    const std::string m = error_of(scene_text(
        R"({"quad": {"origin": [0,0,0], "edge_u": [1,0,0], "edge_v": [2,0,0]},
            "material": "floor", "receiver": true})"));
    EXPECT_CONTAINS(m, "scene.json: objects[0].quad: zero-area quad");
}

TEST_F(SceneJson, ReceiverRules) {
    std::string m = error_of(scene_text(square_object("floor", R"(, "receiver": true)")));
    EXPECT_CONTAINS(m, "scene.json: objects[0].receiver: only quads can be receivers");
    m = error_of(scene_text(
        R"({"quad": {"origin": [0,0,0], "edge_u": [1,0,0], "edge_v": [0,0,1]},
            "material": "gold", "receiver": true})"));
    EXPECT_CONTAINS(m,
                    "scene.json: objects[0].material: receiver material \"gold\" must be "
                    "diffuse");
    m = error_of(scene_text(R"({"material": "floor"})"));
    EXPECT_CONTAINS(m, "scene.json: objects[0]: an object needs exactly one of");
    // A non-receiver quad is geometry only; zero receivers is allowed (no caustics).
    auto scene = parse(
        scene_text(square_object() + R"(, {"quad": {"origin": [0,0,0], "edge_u": [1,0,0],
        "edge_v": [0,0,1]}, "material": "floor"})"));
    ASSERT_TRUE(scene) << scene.error().message;
    EXPECT_TRUE(scene->receivers.empty());
    EXPECT_EQ(scene->objects[1].kind, ObjectKind::quad);
    EXPECT_TRUE(scene->effects.chains.empty());
}

TEST_F(SceneJson, ExplicitEffectsValidation) {
    std::string m =
        error_of(scene_text(k_floor, R"(, "caustics": {"effects": ["R", "RX"]})"));
    EXPECT_CONTAINS(m, "scene.json: caustics.effects[1]: unknown chain \"RX\"");
    m = error_of(scene_text(k_floor, R"(, "caustics": {"effects": ["T", "R", "T"]})"));
    EXPECT_CONTAINS(m, "scene.json: caustics.effects[2]: duplicate chain \"T\"");
    m = error_of(scene_text(k_floor, R"(, "caustics": {"effects": "all"})"));
    EXPECT_CONTAINS(m, "scene.json: caustics.effects: expected \"auto\" or a list");
    // An explicit list overrides the analysis (here: nothing specular at all).
    auto scene = parse(scene_text(k_floor, R"(, "caustics": {"effects": ["TT", "R"]})"));
    ASSERT_TRUE(scene) << scene.error().message;
    EXPECT_EQ(scene->effects.chains, (std::vector<Chain>{Chain::R, Chain::TT}));
    bool warned = false;
    for (const std::string& w : scene->warnings)
        warned =
            warned || w.find("caustics.effects: chain R is listed") != std::string::npos;
    EXPECT_TRUE(warned);
}

TEST_F(SceneJson, TransformIsAppliedToMeshAndQuad) {
    auto scene = parse(scene_text(
        square_object("gold", R"(, "transform": {"scale": [2, 1, 1],
            "rotate_deg": {"axis": [0, 0, 1], "angle": 90}, "translate": [10, 0, 0]})") +
        R"(, {"quad": {"origin": [0,0,0], "edge_u": [1,0,0], "edge_v": [0,0,1]},
              "material": "floor", "receiver": true,
              "transform": {"matrix": [1,0,0,5, 0,1,0,0, 0,0,1,0, 0,0,0,1]}})"));
    ASSERT_TRUE(scene) << scene.error().message;
    const geometry::Mesh& mesh = scene->mesh_of(0);
    // (1,0,0) -> scale (2,0,0) -> rotate (0,2,0) -> translate (10,2,0).
    EXPECT_NEAR(glm::length(mesh.positions[1] - Vec3(10, 2, 0)), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(mesh.normal(0, 0) - Vec3(0, 0, 1)), 0.0, 1e-12);
    EXPECT_EQ(scene->receivers[0].quad.origin, Vec3(5, 0, 0));
    EXPECT_EQ(scene->receivers[0].quad.edge_u, Vec3(1, 0, 0));
}

TEST_F(SceneJson, BadTransforms) {
    std::string m =
        error_of(scene_text(square_object("gold", R"(, "transform": {"scale": 0})")));
    EXPECT_CONTAINS(m, "scene.json: objects[0].transform.scale: scale factors must be");
    m = error_of(scene_text(square_object(
        "gold", R"(, "transform": {"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,1,1]})")));
    EXPECT_CONTAINS(m, "scene.json: objects[0].transform.matrix: not affine");
    m = error_of(scene_text(square_object(
        "gold", R"(, "transform": {"matrix": [1,0,0,0, 1,0,0,0, 0,0,1,0, 0,0,0,1]})")));
    EXPECT_CONTAINS(m, "scene.json: objects[0].transform: singular transform");
    m = error_of(scene_text(square_object(
        "gold", R"(, "transform": {"matrix": [1,0,0,0], "translate": [1,0,0]})")));
    EXPECT_CONTAINS(m, "scene.json: objects[0].transform.matrix: \"matrix\" cannot be");
    m = error_of(scene_text(square_object(
        "gold", R"(, "transform": {"rotate_deg": {"axis": [0,0,0], "angle": 3}})")));
    EXPECT_CONTAINS(m, "scene.json: objects[0].transform.rotate_deg.axis: rotation axis");
}

}  // namespace
}  // namespace caustics::scene
