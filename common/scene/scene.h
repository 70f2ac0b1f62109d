// SPDX-License-Identifier: Apache-2.0
// The scene model (format "caustics-scene/1", DESIGN.md §4) and its JSON loader.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "common/geometry/mesh.h"
#include "common/geometry/receiver.h"
#include "common/geometry/transform.h"
#include "common/geometry/vec.h"
#include "common/scene/effects.h"
#include "common/util/result.h"

namespace caustics::scene {

inline constexpr std::string_view k_scene_format = "caustics-scene/1";

// Most pixels of a rendered image (camera width x height), and of all irradiance maps
// of a render together (receivers x grid_resolution^2). Derived from memory: a render
// keeps per pixel 5 double accumulators x 3 channels (120 bytes), the mean, caustic and
// variance images (36 bytes) and the PNG preview's buffers (~9 bytes), about 165 bytes,
// so 2^25 pixels (8K UHD, 7680 x 4320, fits) peak at about 5.2 GiB.
inline constexpr std::int64_t k_max_image_pixels = std::int64_t{1} << 25;

enum class FovAxis { x, y };

// "camera" (optional as a whole and per field; defaults below).
struct Camera {
    bool specified = false;  // the file had a "camera" section
    Vec3 eye{0.0, 1.0, 5.0};
    Vec3 target{0.0, 0.0, 0.0};
    Vec3 up{0.0, 1.0, 0.0};
    Real fov_deg = 45.0;  // in (0, 180)
    FovAxis fov_axis = FovAxis::x;
    int width = 640;
    int height = 480;
};

// "lights": [{"type": "point", "position": [3], "intensity": [3] (W/sr per channel)}]
struct PointLight {
    Vec3 position{0.0};
    Vec3 intensity{0.0};
};

// "lights": {"type": "quad", "origin": [3], "edge_u": [3], "edge_v": [3], "radiance": [3]}
// (one-sided: emits on the side of edge_u x edge_v) or {"type": "sphere", "center": [3],
// "radius": > 0, "radiance": [3]} (emits outwards from its whole surface). Radiance is
// uniform, W/(m^2 sr) per channel. Area lights are not geometry of the Embree scene: they
// occlude nothing (as point lights); camera paths see them (client/render/area_light.h).
enum class AreaLightShape { quad, sphere };
struct AreaLight {
    AreaLightShape shape = AreaLightShape::quad;
    geometry::Receiver quad;  // shape == quad: origin + s edge_u + t edge_v, s, t in [0, 1]
    Vec3 center{0.0};         // shape == sphere
    Real radius = 0.0;        // shape == sphere, > 0
    Vec3 radiance{0.0};
};

enum class MaterialType { diffuse, conductor, dielectric };

// "materials": {"name": {"type": "diffuse", "albedo": [3] in [0, 1]} |
//   {"type": "conductor", "eta": [3] > 0, "k": [3] >= 0} | {"type": "dielectric", "ior":
//   > 0}}
struct Material {
    std::string name;
    MaterialType type = MaterialType::diffuse;
    Vec3 albedo{0.0};  // diffuse
    Vec3 eta{1.0};     // conductor
    Vec3 k{0.0};       // conductor
    Real ior = 1.5;    // dielectric

    bool is_specular() const { return type != MaterialType::diffuse; }
};

enum class ObjectKind { mesh, quad };

// One entry of "objects". Every object has geometry in Scene::meshes[mesh_index] (a quad
// as two triangles (o, o+u, o+u+v), (o, o+u+v, o+v)); receiver quads are also listed in
// Scene::receivers.
struct Object {
    ObjectKind kind = ObjectKind::mesh;
    std::string mesh_source;          // "mesh" as written (empty for quads)
    std::filesystem::path mesh_path;  // resolved against the scene's directory
    std::size_t mesh_index = 0;       // into Scene::meshes (always valid)
    std::size_t material = 0;         // into Scene::materials
    bool receiver = false;
    bool two_sided = false;
    int receiver_index = -1;        // into Scene::receivers, or -1
    geometry::Transform transform;  // object to world (identity if absent)
    geometry::Receiver quad;        // world-space quad (kind == quad)
};

// A receiver: a world-space quad object flagged "receiver": true (diffuse material).
struct SceneReceiver {
    std::size_t object = 0;  // into Scene::objects
    geometry::Receiver quad;
    std::size_t material = 0;
    bool two_sided = false;
};

// "caustics" (optional; defaults as in DESIGN.md §4).
struct CausticsParams {
    bool effects_auto = true;             // "effects": "auto"
    std::vector<Chain> explicit_effects;  // "effects": [...] when !effects_auto
    int grid_resolution = 512;            // integer in [1, 16384]
    Real alpha = 2.0;                     // > 0
    Real sigma = 1e-4;                    // > 0
    Real min_box = 1e-4;                  // > 0
    Real tolerance = 0.5;                 // >= 0
};

// "render" (optional).
struct RenderParams {
    // caustics-render's default --mode: "auto", "bounded", "enumerate" or "lighttrace".
    std::string mode = "auto";
    int spp = 16;            // integer >= 1
    Real gamma = 100.0;      // > 0
    std::uint64_t seed = 1;  // integer >= 0
};

struct SceneCounters {
    std::size_t degenerate_triangles = 0;   // over all meshes (flagged, skipped)
    std::size_t faces_without_normals = 0;  // over all meshes (geometric normals used)
    std::size_t zero_length_normals = 0;    // over all meshes (geometric normals used)
};

struct Scene {
    std::string display_name;        // names the file in messages
    std::filesystem::path base_dir;  // mesh paths are relative to it
    Camera camera;
    std::vector<PointLight> lights;      // point lights (table light index = this index)
    std::vector<AreaLight> area_lights;  // quad and sphere lights, in file order among
                                         // themselves ("lights" mixes both kinds)
    std::vector<Material> materials;     // in file order
    std::vector<Object> objects;         // object ids = indices (CONTRACT.md)
    std::vector<geometry::Mesh> meshes;  // world space, one per object
    std::vector<SceneReceiver> receivers;
    CausticsParams caustics;
    RenderParams render;
    EffectAnalysis effects;             // the chains to compute (auto or explicit)
    std::vector<std::string> warnings;  // one line each, naming the file
    SceneCounters counters;

    const geometry::Mesh& mesh_of(std::size_t object) const {
        return meshes[objects[object].mesh_index];
    }
    const Material& material_of(std::size_t object) const {
        return materials[objects[object].material];
    }
};

// Parses a scene. Mesh paths resolve against base_dir; messages start with display_name
// and the JSON field path, e.g. `scene.json: objects[2].material: unknown material
// "glas"` or, for meshes, `scene.json: objects[0].mesh: /abs/plane.obj:17: ...`. Fails
// (invalid_argument, or not_found for missing meshes) on malformed JSON (line and
// column), unknown keys, wrong types, non-finite numbers, a wrong "format", unknown
// materials, no objects, no lights, bad parameter ranges, zero-area quads and bad meshes.
// Transforms ("transform": {...} on an object) are either {"matrix": 16 numbers,
// row-major, last row 0 0 0 1} or any of {"scale": s | [3], "rotate_deg": {"axis": [3],
// "angle": degrees}, "translate": [3]} applied as scale, then rotate, then translate.
Result<Scene> parse_scene(std::string_view json_text,
                          const std::filesystem::path& base_dir,
                          std::string_view display_name);

// Reads `path` and parses it with base_dir = its directory and the path as display name.
Result<Scene> load_scene(const std::filesystem::path& path);

}  // namespace caustics::scene
