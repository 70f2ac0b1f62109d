// SPDX-License-Identifier: Apache-2.0
// Small two-bounce scenes for the renderer tests (issue 12): a closed glass slab with a
// wavy top over a floor (TT) and two facing mirrors, a wavy gold sheet and a tilted
// silver quad, lighting a wall (RR). Low resolution, few triangles: every mode runs in
// seconds.
#pragma once

#include <vector>

#include <glm/geometric.hpp>

#include "common/geometry/mesh.h"
#include "tests/support/procedural_meshes.h"

namespace caustics::render::testing {

// A closed box [-h, h] x [bottom, top] x [-h, h] of glass whose top is the wavy sheet
// y = top + a sin(k x) sin(k z) (k = pi / h: the top's border stays at y = top, where the
// flat side walls meet it), smooth normals on the top, flat outward normals elsewhere.
inline geometry::Mesh wavy_slab(int res, double amplitude, double h, double bottom, double top) {
    using caustics::testing::SpecularTriangle;
    std::vector<SpecularTriangle> tris;
    const geometry::Mesh sheet =
        caustics::testing::wavy_sheet(res, amplitude, h, Vec3(0.0, top, 0.0));
    for (std::size_t t = 0; t < sheet.triangle_count(); ++t)
        tris.push_back(SpecularTriangle{{sheet.position(t, 0), sheet.position(t, 1), sheet.position(t, 2)},
                                        {sheet.normal(t, 0), sheet.normal(t, 1), sheet.normal(t, 2)}});
    // A flat quad a, b, c, d (counter-clockwise seen from outside) as two triangles.
    const auto quad = [&](const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
        const Vec3 n = glm::normalize(glm::cross(b - a, c - a));
        tris.push_back(SpecularTriangle{{a, b, c}, {n, n, n}});
        tris.push_back(SpecularTriangle{{a, c, d}, {n, n, n}});
    };
    const double y0 = bottom, y1 = top;
    quad(Vec3(-h, y0, -h), Vec3(h, y0, -h), Vec3(h, y0, h), Vec3(-h, y0, h));      // bottom, -y
    quad(Vec3(h, y0, -h), Vec3(h, y1, -h), Vec3(h, y1, h), Vec3(h, y0, h));        // +x
    quad(Vec3(-h, y0, h), Vec3(-h, y1, h), Vec3(-h, y1, -h), Vec3(-h, y0, -h));    // -x
    quad(Vec3(-h, y0, h), Vec3(h, y0, h), Vec3(h, y1, h), Vec3(-h, y1, h));        // +z
    quad(Vec3(h, y0, -h), Vec3(-h, y0, -h), Vec3(-h, y1, -h), Vec3(h, y1, -h));    // -z
    return caustics::testing::mesh_from_triangles(tris, "wavy_slab");
}

// The slab (slab.obj: wavy_slab(3, 0.05, 0.8, 0.8, 1.0)) under a point light, a floor
// receiver below it; the camera looks down at the floor past the slab (and through it).
inline constexpr const char* k_slab_scene = R"({
  "format": "caustics-scene/1",
  "camera": {"eye": [1.6, 1.4, 1.6], "target": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 60,
             "width": 8, "height": 6},
  "lights": [{"type": "point", "position": [0.2, 2.0, 0.1], "intensity": [10, 20, 30]}],
  "materials": {
    "glass": {"type": "dielectric", "ior": 1.5},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "slab.obj", "material": "glass"},
    {"quad": {"origin": [-1, 0, 1], "edge_u": [2, 0, 0], "edge_v": [0, 0, -2]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": ["TT"], "grid_resolution": 8, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";

// Facing mirrors (RR): a wavy gold sheet (sheet.obj: wavy_sheet(3, 0.03)) at y = 0 facing
// up and a silver quad above it facing down and +x (normal (0.5, -0.866, 0)), which sends
// the light the sheet reflects up onto a wall receiver at x = 2 facing -x, inside the
// RR footprint (no cell holds a thin lit sliver that uniform cell points would rarely hit).
inline constexpr const char* k_mirrors_scene = R"({
  "format": "caustics-scene/1",
  "camera": {"eye": [0.6, 0.6, 0.4], "target": [2, 0.5, 0], "up": [0, 1, 0], "fov_deg": 90,
             "width": 8, "height": 6},
  "lights": [{"type": "point", "position": [0.2, 0.8, 0.1], "intensity": [10, 20, 30]}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "silver": {"type": "conductor", "eta": [0.155, 0.117, 0.138], "k": [4.828, 3.122, 2.147]},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.6, 0.7]}
  },
  "objects": [
    {"mesh": "sheet.obj", "material": "gold"},
    {"quad": {"origin": [-0.5196, 1.2, -0.6], "edge_u": [1.0392, 0.6, 0], "edge_v": [0, 0, 1.2]},
     "material": "silver"},
    {"quad": {"origin": [2, -0.9, 1.0], "edge_u": [0, 2, 0], "edge_v": [0, 0, -2]},
     "material": "wall", "receiver": true}
  ],
  "caustics": {"effects": ["RR"], "grid_resolution": 8, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";

}  // namespace caustics::render::testing
