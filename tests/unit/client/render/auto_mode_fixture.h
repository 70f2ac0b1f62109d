// SPDX-License-Identifier: Apache-2.0
// Scenes and fixture of the auto-mode tests: a wavy gold sheet (R) or glass surface (T)
// with a camera, its tables, the light tracer and integrators of each mode.
#pragma once

#include <algorithm>
#include <memory>
#include <optional>
#include <vector>

#include "client/render/integrator.h"
#include "client/render/light_tracer.h"
#include "client/render/mis_weights.h"
#include "common/bounds/bound_params.h"
#include "tests/unit/client/render/render_fixtures.h"

namespace caustics::render::testing {

// A wavy gold sheet at y = 0 lighting a ceiling receiver at y = 2 (renderer_test.cpp's R
// scene); the camera sees the ceiling directly (upper rows) and in the sheet (lower).
inline constexpr const char* k_auto_reflect_scene = R"({
  "format": "caustics-scene/1",
  "camera": {"eye": [0.3, 1.3, 1.5], "target": [0, 1.0, -0.3], "up": [0, 1, 0], "fov_deg": 90,
             "width": 8, "height": 6},
  "lights": [{"type": "point", "position": [0.2, 1.0, 0.1], "intensity": [10, 20, 30]}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.6, 0.7]}
  },
  "objects": [
    {"mesh": "sheet.obj", "material": "gold"},
    {"quad": {"origin": [-3, 2, -3], "edge_u": [6, 0, 0], "edge_v": [0, 0, 6]},
     "material": "wall", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 8, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";

// A wavy glass surface at y = 1 over a floor receiver; the camera below the glass.
inline constexpr const char* k_auto_refract_scene = R"({
  "format": "caustics-scene/1",
  "camera": {"eye": [0.2, 0.6, 1.2], "target": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 60,
             "width": 8, "height": 6},
  "lights": [{"type": "point", "position": [0.2, 2.0, 0.1], "intensity": [10, 20, 30]}],
  "materials": {
    "glass": {"type": "dielectric", "ior": 1.5},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "sheet.obj", "material": "glass"},
    {"quad": {"origin": [-1, 0, 1], "edge_u": [2, 0, 0], "edge_v": [0, 0, -2]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 8, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";

struct AutoFixture {
    testing::TempDir dir;
    std::unique_ptr<testing::TestScene> s;
    std::optional<Camera> camera;
    std::optional<LightTracer> tracer;

    AutoFixture(const char* json, const geometry::Mesh& sheet) {
        testing::write_obj(sheet, dir.path(), "sheet.obj");
        s = testing::build_scene(json, dir.path());
        auto c = Camera::create(s->scene.camera);
        camera = *c;
        // As caustics-render's auto mode: the tables' chains, then the area lights'.
        std::vector<CoveredChain> covered = covered_chains(s->tables);
        for (CoveredChain& c : area_covered_chains(s->scene))
            covered.push_back(std::move(c));
        auto lt = LightTracer::create(s->scene, *s->embree, std::move(covered));
        tracer = std::move(*lt);
        // gamma = 0.5 / (median finite bound): most tuples have P_T < 1 (renderer_test).
        std::vector<float> finite;
        for (float b : s->tables.at(0).bounds())
            if (b > 0.0f && b < static_cast<float>(bounds::k_unbounded))
                finite.push_back(b);
        std::nth_element(finite.begin(), finite.begin() + finite.size() / 2, finite.end());
        gamma = 0.5 / finite.at(finite.size() / 2);
    }
    double gamma = 1.0;

    Integrator integrator(RenderMode mode, std::uint64_t photons,
                          MisHeuristic h = MisHeuristic::balance) const {
        IntegratorOptions o;
        o.mode = mode;
        o.gamma = {table::GammaChoice::fixed, gamma};
        if (mode == RenderMode::automatic) {
            o.mis.heuristic = h;
            o.mis.camera = &*camera;
            o.mis.photons_per_sr =
                photons_per_steradian(photons, {tracer->cone(0).solid_angle});
            o.mis.area_photons = !s->scene.area_lights.empty();
        }
        auto it = Integrator::create(s->scene, *s->embree, s->tables, o);
        EXPECT_TRUE(it) << it.error().message;
        return std::move(*it);
    }
};

}  // namespace caustics::render::testing
